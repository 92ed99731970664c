mwarp_module(ik SOURCES arm.cc chain.cc head.cc leg.cc root.cc swivel.cc swivel_model.cc
             two_bone.cc
             DEPS mwarp::skeleton mwarp::figure)
