mwarp_module(roles SOURCES roles.cc
             DEPS mwarp::skeleton mwarp::json)
