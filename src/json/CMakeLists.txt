mwarp_module(json SOURCES json.cc DEPS mwarp::core nlohmann_json::nlohmann_json)
