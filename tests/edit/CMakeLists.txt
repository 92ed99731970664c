mwarp_test(edit_test SOURCES edit_test.cc DEPS mwarp::edit mwarp::io)
