mwarp_module(edit SOURCES edit.cc job.cc DEPS mwarp::ik mwarp::warp mwarp::report mwarp::constraints mwarp::hash fmt::fmt
                 mwarp::figure mwarp::skeleton mwarp::bvh)
