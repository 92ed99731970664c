mwarp_module(cli SOURCES cli.cc batch.cc contacts.cc diff.cc plot.cc pose.cc terrain.cc DEPS
                 mwarp::batch mwarp::edit mwarp::contacts mwarp::terrain mwarp::ground mwarp::plot
                 mwarp::report mwarp::io mwarp::hash mwarp::constraints mwarp::figure
                 mwarp::skeleton mwarp::bvh spdlog::spdlog)
