# PNG height maps are decoded by libpng (simplified API): Debian libpng-dev, installed by
# scripts/setup.sh.
find_package(PNG REQUIRED)
mwarp_module(ground SOURCES ground.cc DEPS mwarp::core mwarp::json PNG::PNG fmt::fmt)
