# Foot contacts (src/contacts): against the planted walk's own ground truth (scripts/make_walk.cc
# --planted --contacts) and for sanity on the shared walks and dances.
mwarp_test(contacts_test SOURCES contacts_test.cc DEPS mwarp::contacts mwarp::bvh mwarp::skeleton
           mwarp::figure mwarp::io nlohmann_json::nlohmann_json)
