mwarp_module(ik SOURCES arm.cc chain.cc head.cc leg.cc root.cc swivel.cc
             two_bone.cc
             DEPS mwarp::skeleton mwarp::figure)
