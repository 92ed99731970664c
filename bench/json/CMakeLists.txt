mwarp_bench(json_bench SOURCES json_bench.cc DEPS mwarp::constraints mwarp::json)
# The input generator is shared with the linear-time test (tests/json/generated_json.h).
target_include_directories(json_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
