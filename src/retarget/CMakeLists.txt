mwarp_module(retarget SOURCES retarget.cc DEPS
                 mwarp::contacts mwarp::terrain mwarp::roles mwarp::skeleton mwarp::bvh)
