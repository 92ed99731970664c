mwarp_module(compare SOURCES compare.cc DEPS
                     mwarp::figure mwarp::skeleton mwarp::bvh nlohmann_json::nlohmann_json
                     spdlog::spdlog)
