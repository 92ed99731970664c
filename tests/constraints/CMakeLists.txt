mwarp_test(constraints_test SOURCES constraints_test.cc
           DEPS mwarp::constraints mwarp::roles mwarp::bvh mwarp::skeleton)
