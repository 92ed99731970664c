mwarp_module(cli SOURCES cli.cc contacts.cc diff.cc pose.cc DEPS
                 mwarp::edit mwarp::contacts mwarp::report mwarp::io mwarp::hash mwarp::constraints mwarp::roles
                 mwarp::skeleton mwarp::bvh spdlog::spdlog)
