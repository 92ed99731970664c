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

# `mwarp terrain` (tests/e2e/terrain.cmake; the measures themselves: tests/retarget).
add_test(NAME data.terrain_example_map_is_generated
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:mwarp_make_terrain>"
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/stairs_slope.generated.pgm
                 -DEXPECTED=${PROJECT_SOURCE_DIR}/examples/terrain/stairs_slope.pgm
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_and_compare.cmake)
function(mwarp_terrain_test name)
  add_test(NAME terrain.${name}
           COMMAND ${CMAKE_COMMAND} -DMWARP=$<TARGET_FILE:mwarp> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/terrain/${name} ${ARGN}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/terrain.cmake)
endfunction()
foreach(clip ${PROJECT_SOURCE_DIR}/data/walk_planted.bvh ${MWARP_SHARED_DIR}/mocap/cmu_02_01_walk.bvh
             ${MWARP_SHARED_DIR}/mocap/cmu_131_01_walk_3dsmax.bvh
             ${MWARP_SHARED_DIR}/mocap/pybvh_test1_zup_mixed_orders.bvh)
  get_filename_component(name ${clip} NAME_WE)
  mwarp_terrain_test(flat_at_own_ground_is_identity.${name} -DMODE=identity -DCLIP=${clip})
endforeach()
mwarp_terrain_test(example_stairs_slope -DMODE=example -DCLIP=${PROJECT_SOURCE_DIR}/data/walk_planted.bvh
                   -DTERRAIN=${PROJECT_SOURCE_DIR}/examples/terrain/stairs_slope.json)
mwarp_terrain_test(pipeline_contacts_holds_edit -DMODE=pipeline
                   -DCLIP=${PROJECT_SOURCE_DIR}/data/walk_planted.bvh)
set(terrain_data ${PROJECT_SOURCE_DIR}/tests/cli/data)
mwarp_terrain_test(bad_angle_is_bad_input -DMODE=refused -DEXPECT_RC=3
                   -DCLIP=${PROJECT_SOURCE_DIR}/data/walk_planted.bvh -DTERRAIN=${terrain_data}/terrain_bad_angle.json
                   "-DMESSAGE=terrain_bad_angle.json: error: slope.angle_deg: expected an angle in \\(-90, 90\\) degrees, found 95")
mwarp_terrain_test(missing_map_is_io_error -DMODE=refused -DEXPECT_RC=5
                   -DCLIP=${PROJECT_SOURCE_DIR}/data/walk_planted.bvh -DTERRAIN=${terrain_data}/terrain_missing_map.json
                   "-DMESSAGE=no_such_map.pgm")
mwarp_terrain_test(map_not_an_image_is_bad_input -DMODE=refused -DEXPECT_RC=3
                   -DCLIP=${PROJECT_SOURCE_DIR}/data/walk_planted.bvh -DTERRAIN=${terrain_data}/terrain_map_not_an_image.json
                   "-DMESSAGE=terrain_bad_angle.json: error: expected a height map image: binary PGM \\(P5\\) or PNG")
