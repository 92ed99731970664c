# End-to-end tests: the project's own data and the mwarp binary.

# data/walk.bvh is exactly what scripts/make_walk.cc writes.
add_test(NAME data.walk_is_generated
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:mwarp_make_walk>"
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/walk.generated.bvh
                 -DEXPECTED=${PROJECT_SOURCE_DIR}/data/walk.bvh
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_and_compare.cmake)
# data/walk_planted.bvh and its contacts (the ground truth of tests/contacts) likewise.
add_test(NAME data.walk_planted_is_generated
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:mwarp_make_walk>" "-DARGS=--planted"
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/walk_planted.generated.bvh
                 -DEXPECTED=${PROJECT_SOURCE_DIR}/data/walk_planted.bvh
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_and_compare.cmake)
add_test(NAME data.walk_planted_contacts_are_generated
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:mwarp_make_walk>" "-DARGS=--planted|--contacts"
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/walk_planted.contacts.generated.json
                 -DEXPECTED=${PROJECT_SOURCE_DIR}/data/walk_planted.contacts.json
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_and_compare.cmake)

# data/walk_m120.bvh is the same walk in metres at 120 fps (scripts/make_walk.cc --metres --fps 120).
add_test(NAME data.walk_m120_is_generated
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:mwarp_make_walk>" "-DARGS=--metres|--fps|120"
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/walk_m120.generated.bvh
                 -DEXPECTED=${PROJECT_SOURCE_DIR}/data/walk_m120.bvh
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_and_compare.cmake)

# Every example constraint file is a golden case on data/walk.bvh (tests/golden/<name>.*).
# scripts/update-golden.sh rewrites the goldens after an intended change of behaviour.
file(GLOB example_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/constraints/*.json)
foreach(example ${example_files})
  get_filename_component(name ${example} NAME_WE)
  add_test(NAME golden.${name}
           COMMAND ${CMAKE_COMMAND} -DMWARP=$<TARGET_FILE:mwarp> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DCLIP=data/walk.bvh -DCONSTRAINTS=examples/constraints/${name}.json
                   -DGOLDEN=tests/golden/walk_${name} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/golden/${name}
                   -DEXPECT_RC=0 -P ${CMAKE_CURRENT_SOURCE_DIR}/golden.cmake)
endforeach()

# mwarp edit as a pipeline stage (edit_cli.cmake has one scenario per case).
foreach(case stdin_to_stdout constraints_from_stdin unreachable_is_written_with_exit_4
             strict_writes_nothing csv_report failed_run_keeps_previous_output
             output_into_missing_folder refuses_to_overwrite_input outputs_must_differ
             roles_and_limits_files_are_inputs solve_usage_errors)
  add_test(NAME edit_cli.${case}
           COMMAND ${CMAKE_COMMAND} -DMWARP=$<TARGET_FILE:mwarp> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/edit_cli/${case}/work -DCASE=${case}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/edit_cli.cmake)
endforeach()
