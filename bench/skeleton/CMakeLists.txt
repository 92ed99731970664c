mwarp_bench(skeleton_fk_bench SOURCES fk_bench.cc DEPS mwarp::skeleton mwarp::bvh)
