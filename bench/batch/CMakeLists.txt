# mwarp batch against a shell loop of mwarp edit processes (issue 13): jobs per second at --jobs 1
# and 2, and the peak RSS of a 1,000-job batch against --jobs x the largest clip's single edit.
mwarp_bench(batch_bench SOURCES batch_bench.cc DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(batch_bench PRIVATE MWARP_BINARY="$<TARGET_FILE:mwarp>"
                                               MWARP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(batch_bench mwarp)
