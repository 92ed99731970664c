mwarp_module(skeleton SOURCES skeleton.cc DEPS mwarp::bvh mwarp::core)
