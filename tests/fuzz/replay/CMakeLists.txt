# Replays every seed (tests/fuzz/corpus/<harness>/) and every minimised crasher
# (tests/fuzz/regressions/<harness>/) through the fuzz targets, in the normal (and sanitizer) suite.
mwarp_test(fuzz_replay_test SOURCES replay_test.cc ${PROJECT_SOURCE_DIR}/tests/fuzz/targets.cc
           DEPS mwarp::batch mwarp::ground mwarp::load mwarp::bvh mwarp::constraints mwarp::edit mwarp::report mwarp::figure
                mwarp::skeleton)
target_compile_definitions(fuzz_replay_test PRIVATE
  MWARP_FUZZ_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz")
