mwarp_module(ik SOURCES arm.cc head.cc leg.cc limits.cc swivel.cc two_bone.cc
             DEPS mwarp::skeleton mwarp::roles mwarp::json)
