mwarp_test(json_test SOURCES json_test.cc DEPS mwarp::json)
