mwarp_test(edit_test SOURCES edit_test.cc DEPS mwarp::edit mwarp::io)
mwarp_test(whole_body_test SOURCES whole_body_test.cc DEPS mwarp::edit mwarp::io)
mwarp_test(motion_test SOURCES motion_test.cc DEPS mwarp::edit mwarp::io)
mwarp_test(job_test SOURCES job_test.cc DEPS mwarp::edit mwarp::io mwarp::hash)
