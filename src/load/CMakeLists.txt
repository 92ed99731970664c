mwarp_module(load SOURCES load.cc DEPS
                 mwarp::edit mwarp::terrain mwarp::retarget mwarp::plot mwarp::ground mwarp::constraints mwarp::figure
                 mwarp::bvh mwarp::io mwarp::hash fmt::fmt)
