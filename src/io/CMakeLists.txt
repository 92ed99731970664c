mwarp_module(io SOURCES io.cc DEPS mwarp::core mwarp::hash)
