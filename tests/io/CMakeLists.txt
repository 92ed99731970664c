mwarp_test(io_test SOURCES io_test.cc DEPS mwarp::io mwarp::hash)
# Defines renameat()/unlinkat() to stop a forked child at an exact place in a commit.
mwarp_test(io_kill_test SOURCES io_kill_test.cc DEPS mwarp::io)
