mwarp_module(report SOURCES report.cc DEPS mwarp::core nlohmann_json::nlohmann_json)
