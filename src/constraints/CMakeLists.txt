mwarp_module(constraints SOURCES constraints.cc
             DEPS mwarp::roles mwarp::io nlohmann_json::nlohmann_json)
