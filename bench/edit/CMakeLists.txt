mwarp_bench(edit_bench SOURCES edit_bench.cc DEPS mwarp::edit mwarp::io)
