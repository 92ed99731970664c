mwarp_bench(ik_bench SOURCES arm_bench.cc body_bench.cc DEPS mwarp::ik mwarp::bvh mwarp::edit)
# The numerical reference lives with the tests (tests/ik/numerical_reference.h).
target_include_directories(ik_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/ik)
