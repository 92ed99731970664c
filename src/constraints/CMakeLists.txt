mwarp_module(constraints SOURCES constraints.cc DEPS mwarp::figure mwarp::io mwarp::json fmt::fmt)
