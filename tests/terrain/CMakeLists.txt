# The terrain walk's plan (src/terrain): contact targets, swing clearance, hips reach.
mwarp_test(terrain_plan_test SOURCES plan_test.cc DEPS mwarp::terrain mwarp::contacts
               mwarp::ground mwarp::bvh mwarp::skeleton mwarp::figure)
# The job on the shared walks over slope, steps and bumps: the measures on FK of the
# written bytes.
    mwarp_test(terrain_job_test SOURCES terrain_job_test.cc DEPS mwarp::terrain mwarp::ik)
