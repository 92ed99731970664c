mwarp_module(contacts SOURCES contacts.cc DEPS
                 mwarp::figure mwarp::skeleton mwarp::bvh nlohmann_json::nlohmann_json fmt::fmt)
