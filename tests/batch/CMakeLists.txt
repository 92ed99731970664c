mwarp_test(batch_test SOURCES batch_test.cc DEPS mwarp::batch)

# End-to-end tests of `mwarp batch` through the binary (e2e_test.sh: one case each).
foreach(case same_as_edit csv_and_folder bad_jobs manifest_errors shards dry_run_and_progress)
  add_test(NAME batch.e2e.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e_test.sh $<TARGET_FILE:mwarp>
                   ${PROJECT_SOURCE_DIR} ${MWARP_SHARED_DIR}/mocap
                   ${CMAKE_CURRENT_BINARY_DIR}/e2e_${case} ${case})
  set_tests_properties(batch.e2e.${case} PROPERTIES TIMEOUT 300)
endforeach()
# SIGKILL at random moments, then --resume: the outputs of an uninterrupted run, no temporary
# file; resume reruns exactly what changed.
add_test(NAME batch.kill_resume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume_test.sh $<TARGET_FILE:mwarp>
                 ${PROJECT_SOURCE_DIR} ${MWARP_SHARED_DIR}/mocap
                 ${CMAKE_CURRENT_BINARY_DIR}/kill_resume)
set_tests_properties(batch.kill_resume PROPERTIES TIMEOUT 120)
# Issue 22's reproducers through the binary (hostile_test.sh: one case each; /etc cases in a
# private mount namespace, never the real /etc).
foreach(case png_huge fifo_inputs results_names_an_input results_in_system_folders
             folders_in_system_folders same_file_other_spelling control_characters contain
             results_atomic merge_other_batch plot_batch options_in_range thread_limit csv_formulas
             terrain_sha256 path_spelling)
  add_test(NAME batch.hostile.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_test.sh $<TARGET_FILE:mwarp>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/hostile_${case} ${case})
  set_tests_properties(batch.hostile.${case} PROPERTIES TIMEOUT 60)
endforeach()
