# `mwarp retarget` of the largest shared clip onto another rig, in process and as a process (time
# and peak RSS), against a plain `mwarp edit` with one key per contact frame; a batch of the
# library onto one target at --jobs 2.
mwarp_bench(retarget_bench SOURCES retarget_bench.cc DEPS mwarp::retarget mwarp::contacts
            mwarp::edit mwarp::io nlohmann_json::nlohmann_json)
target_compile_definitions(retarget_bench PRIVATE MWARP_BINARY="$<TARGET_FILE:mwarp>")
add_dependencies(retarget_bench mwarp)
