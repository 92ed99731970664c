mwarp_test(io_test SOURCES io_test.cc DEPS mwarp::io)
