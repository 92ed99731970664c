# PNG height maps need zlib (inflate, crc32): Debian zlib1g-dev, installed by scripts/setup.sh.
find_package(ZLIB REQUIRED)
mwarp_module(ground SOURCES ground.cc DEPS mwarp::core mwarp::json ZLIB::ZLIB fmt::fmt)
