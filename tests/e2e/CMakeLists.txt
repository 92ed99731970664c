# End-to-end tests: the project's own data and the mwarp binary.

# data/walk.bvh is exactly what scripts/make_walk.cc writes.
add_test(NAME data.walk_is_generated
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:mwarp_make_walk>"
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/walk.generated.bvh
                 -DEXPECTED=${PROJECT_SOURCE_DIR}/data/walk.bvh
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_and_compare.cmake)
