# End-to-end tests: the project's own data and the mwarp binary.

# data/walk.bvh is exactly what scripts/make_walk.cc writes.
add_test(NAME data.walk_is_generated
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:mwarp_make_walk>"
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/walk.generated.bvh
                 -DEXPECTED=${PROJECT_SOURCE_DIR}/data/walk.bvh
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
