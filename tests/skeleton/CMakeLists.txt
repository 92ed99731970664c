mwarp_test(skeleton_test SOURCES skeleton_test.cc real_clips_test.cc DEPS mwarp::skeleton mwarp::bvh)
