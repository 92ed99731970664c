# The jobs from files (src/load): one figure per clip per job, and Validate()'s messages.
mwarp_test(load_test SOURCES load_test.cc
           DEPS mwarp::load mwarp::contacts mwarp::terrain mwarp::plot mwarp::edit)
