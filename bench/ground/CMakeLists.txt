# The benchmark writes its PNG maps with libpng (Debian libpng-dev, installed by scripts/setup.sh).
find_package(PNG REQUIRED)
mwarp_bench(ground_bench SOURCES ground_bench.cc DEPS mwarp::ground PNG::PNG)
