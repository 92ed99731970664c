mwarp_bench(terrain_bench SOURCES terrain_bench.cc DEPS mwarp::terrain mwarp::io)
