#The terrain retargeting plan(src / retarget) : contact targets, swing clearance, hips reach.
mwarp_test(retarget_test SOURCES retarget_test.cc DEPS mwarp::retarget mwarp::contacts
               mwarp::terrain mwarp::bvh mwarp::skeleton mwarp::roles)
#The job on the shared walks over slope, steps and bumps : the issue's measures on FK of the
#written bytes.
    mwarp_test(terrain_job_test SOURCES terrain_job_test.cc DEPS mwarp::retarget mwarp::ik)
