mwarp_test(core_test SOURCES euler_test.cc DEPS mwarp::core)
