mwarp_module(terrain SOURCES plan.cc job.cc DEPS mwarp::edit mwarp::contacts mwarp::ground
                 mwarp::figure mwarp::skeleton mwarp::bvh mwarp::hash nlohmann_json::nlohmann_json fmt::fmt)
