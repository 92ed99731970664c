mwarp_module(edit SOURCES edit.cc DEPS mwarp::ik mwarp::warp mwarp::report mwarp::constraints fmt::fmt
                 mwarp::roles mwarp::skeleton mwarp::bvh)
