mwarp_bench(warp_bench SOURCES warp_bench.cc DEPS mwarp::warp)
