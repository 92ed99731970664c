# skeleton and roles: for tests/support/clips.h (LoadMocap), which also holds the loaded-clip fixture.
mwarp_test(bvh_test SOURCES bvh_test.cc bvh_errors_test.cc bvh_property_test.cc lazy_test.cc
           DEPS mwarp::bvh mwarp::io mwarp::skeleton mwarp::figure)
