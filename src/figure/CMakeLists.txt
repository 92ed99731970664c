mwarp_module(figure SOURCES roles.cc anatomy.cc limits.cc
             DEPS mwarp::skeleton mwarp::json)
