mwarp_module(retarget SOURCES plan.cc transfer.cc text.cc map.cc report.cc job.cc
                      DEPS mwarp::edit mwarp::contacts mwarp::constraints mwarp::figure
                           mwarp::skeleton mwarp::bvh mwarp::json nlohmann_json::nlohmann_json
                           fmt::fmt)
