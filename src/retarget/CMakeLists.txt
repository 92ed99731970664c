mwarp_module(retarget SOURCES retarget.cc job.cc DEPS mwarp::edit mwarp::contacts mwarp::terrain
                 mwarp::roles mwarp::skeleton mwarp::bvh nlohmann_json::nlohmann_json fmt::fmt)
