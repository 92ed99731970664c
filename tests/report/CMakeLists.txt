mwarp_test(report_test SOURCES report_test.cc DEPS mwarp::report)
