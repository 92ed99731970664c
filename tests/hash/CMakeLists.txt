mwarp_test(hash_test SOURCES sha256_test.cc DEPS mwarp::hash)
