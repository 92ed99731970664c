mwarp_module(constraints SOURCES constraints.cc DEPS mwarp::roles mwarp::io mwarp::json fmt::fmt)
