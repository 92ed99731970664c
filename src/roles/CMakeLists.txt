mwarp_module(roles SOURCES roles.cc json_text.cc
             DEPS mwarp::skeleton mwarp::io nlohmann_json::nlohmann_json)
