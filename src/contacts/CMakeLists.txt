mwarp_module(contacts SOURCES contacts.cc DEPS
                 mwarp::roles mwarp::skeleton mwarp::bvh nlohmann_json::nlohmann_json fmt::fmt)
