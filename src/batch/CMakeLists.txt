mwarp_module(batch SOURCES manifest.cc run.cc DEPS
                 mwarp::load mwarp::retarget mwarp::edit mwarp::io mwarp::hash mwarp::json mwarp::constraints mwarp::figure
                 mwarp::ik mwarp::skeleton mwarp::bvh fmt::fmt nlohmann_json::nlohmann_json)
