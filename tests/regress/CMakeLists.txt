# Byte-for-byte regression of mwarp edit on the shared clips (regress_test.cc); runs the binary.
mwarp_test(regress_test SOURCES regress_test.cc DEPS mwarp::bvh mwarp::skeleton mwarp::figure
           mwarp::hash mwarp::io nlohmann_json::nlohmann_json)
target_compile_definitions(regress_test PRIVATE MWARP_BIN="$<TARGET_FILE:mwarp>")
add_dependencies(regress_test mwarp)
