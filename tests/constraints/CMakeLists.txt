mwarp_test(constraints_test SOURCES constraints_test.cc
           DEPS mwarp::constraints mwarp::figure mwarp::bvh mwarp::skeleton)
# Timing: reading JSON files is linear in their size (a ratio to reading the bytes, measured in
# the same process). Run alone, so that the rest of the suite does not share its cores.
add_executable(constraints_linear_time_test linear_time_test.cc)
target_link_libraries(constraints_linear_time_test PRIVATE mwarp::constraints mwarp::ik mwarp::io
                      mwarp::figure mwarp_test_support GTest::gtest_main mwarp_warnings)
gtest_discover_tests(constraints_linear_time_test DISCOVERY_TIMEOUT 60
                     PROPERTIES RUN_SERIAL TRUE TIMEOUT 600)
mwarp_test(constraints_track_test SOURCES track_test.cc
           DEPS mwarp::constraints mwarp::figure mwarp::bvh mwarp::skeleton)
# Constraint files through the binary on the shared clips (figure axes, far targets, keys past
# the end).
mwarp_test(constraints_e2e_test SOURCES e2e_test.cc
           DEPS mwarp::bvh mwarp::skeleton mwarp::figure mwarp::io mwarp::load
                nlohmann_json::nlohmann_json)
target_compile_definitions(constraints_e2e_test PRIVATE MWARP_BIN="$<TARGET_FILE:mwarp>")
add_dependencies(constraints_e2e_test mwarp)
