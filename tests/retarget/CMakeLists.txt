# The terrain retargeting plan (src/retarget): contact targets, swing clearance, hips reach.
mwarp_test(retarget_test SOURCES retarget_test.cc DEPS mwarp::retarget mwarp::contacts
           mwarp::terrain mwarp::bvh mwarp::skeleton mwarp::roles)
