mwarp_module(cli SOURCES cli.cc DEPS
                 mwarp::constraints mwarp::roles mwarp::skeleton mwarp::bvh spdlog::spdlog)
