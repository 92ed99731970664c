mwarp_test(figure_test SOURCES roles_test.cc position_policy_test.cc DEPS mwarp::figure mwarp::bvh
               mwarp::skeleton)
