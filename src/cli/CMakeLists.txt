mwarp_module(cli SOURCES common.cc info.cc pose.cc diff.cc check.cc solve.cc edit.cc plot.cc
                         batch.cc contacts.cc terrain.cc retarget.cc
             DEPS mwarp::load mwarp::batch mwarp::compare mwarp::edit mwarp::contacts mwarp::terrain mwarp::retarget mwarp::plot
                  mwarp::report mwarp::io mwarp::constraints mwarp::figure mwarp::skeleton
                  mwarp::bvh CLI11::CLI11 spdlog::spdlog)
