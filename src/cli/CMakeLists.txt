mwarp_module(cli SOURCES cli.cc batch.cc diff.cc plot.cc pose.cc DEPS
                 mwarp::batch mwarp::edit mwarp::plot mwarp::report mwarp::io mwarp::hash
                 mwarp::constraints mwarp::roles
                 mwarp::skeleton mwarp::bvh spdlog::spdlog)
