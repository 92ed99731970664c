mwarp_module(plot SOURCES plot.cc player.cc input.cc svg.cc DEPS
                  mwarp::ik mwarp::report mwarp::constraints mwarp::figure mwarp::skeleton
                  mwarp::bvh mwarp::json spdlog::spdlog)
