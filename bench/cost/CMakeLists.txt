# What an edit costs against cp + sync (issue 11): mwarp edit as a process on 100 and 400 MB
# clips, the cost of a k = 0 goal, peak RSS. This build's binary by default, --mwarp PATH another.
mwarp_bench(cost_bench SOURCES cost_bench.cc DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(cost_bench PRIVATE MWARP_BINARY="$<TARGET_FILE:mwarp>")
add_dependencies(cost_bench mwarp)
