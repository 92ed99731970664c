mwarp_module(edit SOURCES edit.cc pipeline.cc root.cc hips.cc reach.cc chains.cc limits.cc numbers.cc
                          measure.cc job.cc
                  DEPS mwarp::ik mwarp::warp mwarp::report mwarp::constraints mwarp::hash fmt::fmt
                       mwarp::figure mwarp::skeleton mwarp::bvh mwarp::contacts)
