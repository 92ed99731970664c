mwarp_test(io_test SOURCES io_test.cc DEPS mwarp::io mwarp::hash)
# Defines renameat()/unlinkat() to stop a forked child at an exact place in a commit.
mwarp_test(io_kill_test SOURCES io_kill_test.cc DEPS mwarp::io)
# Tools for the scripts below: io::Recover on the command line, and an LD_PRELOAD library that
# SIGKILLs a process at an exact place of its commit.
add_executable(mwarp_io_recover recover_main.cc)
target_link_libraries(mwarp_io_recover PRIVATE mwarp::io mwarp_warnings)
add_library(mwarp_test_kill_at MODULE kill_at.cc)
target_link_libraries(mwarp_test_kill_at PRIVATE ${CMAKE_DL_LIBS} mwarp_warnings)

# SIGKILL at random moments (24 kills of a ~12 MB edit): the next run leaves no temporary.
add_test(NAME io.kill_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_test.sh $<TARGET_FILE:mwarp>
                 ${PROJECT_SOURCE_DIR}/data/walk.bvh
                 ${PROJECT_SOURCE_DIR}/examples/constraints/reach_and_wave.json
                 ${CMAKE_CURRENT_BINARY_DIR}/kill_test)
# 20 rounds x 8 concurrent runs on one -o/--report pair, with kills around the renames.
add_test(NAME io.pair_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_test.sh $<TARGET_FILE:mwarp>
                 $<TARGET_FILE:mwarp_io_recover> $<TARGET_FILE:mwarp_test_kill_at>
                 ${PROJECT_SOURCE_DIR}/data/walk.bvh ${PROJECT_SOURCE_DIR}/examples/constraints
                 ${CMAKE_CURRENT_BINARY_DIR}/pair_test)
set_tests_properties(io.kill_test io.pair_test PROPERTIES TIMEOUT 90)
