mwarp_bench(bvh_bench SOURCES bvh_bench.cc DEPS mwarp::bvh)
