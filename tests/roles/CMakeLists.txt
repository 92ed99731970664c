mwarp_test(roles_test SOURCES roles_test.cc DEPS mwarp::roles mwarp::bvh mwarp::skeleton)
