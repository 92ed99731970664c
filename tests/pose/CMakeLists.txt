# mwarp pose through the binary against an independent FK on every shared clip (pose_test.cc).
mwarp_test(pose_test SOURCES pose_test.cc DEPS mwarp::bvh mwarp::skeleton mwarp::figure mwarp::io
           nlohmann_json::nlohmann_json)
target_compile_definitions(pose_test PRIVATE MWARP_BIN="$<TARGET_FILE:mwarp>")
add_dependencies(pose_test mwarp)
