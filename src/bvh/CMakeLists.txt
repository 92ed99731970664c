mwarp_module(bvh SOURCES bvh.cc parse.cc write.cc DEPS mwarp::core fmt::fmt)
