mwarp_module(constraints SOURCES constraints.cc DEPS mwarp::figure mwarp::json fmt::fmt)
