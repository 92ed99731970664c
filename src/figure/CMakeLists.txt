mwarp_module(figure SOURCES roles.cc anatomy.cc limits.cc figure.cc
             DEPS mwarp::skeleton mwarp::bvh mwarp::json)
