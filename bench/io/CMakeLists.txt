mwarp_bench(io_bench SOURCES io_bench.cc DEPS mwarp::io)
