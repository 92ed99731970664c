mwarp_bench(hash_bench SOURCES sha256_bench.cc DEPS mwarp::hash)
