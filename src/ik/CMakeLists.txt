mwarp_module(ik SOURCES anatomy.cc arm.cc chain.cc head.cc leg.cc limits.cc root.cc swivel.cc
             two_bone.cc
             DEPS mwarp::skeleton mwarp::roles mwarp::json)
