# Terrain maps and forms (src/terrain): hand-worked heights, gradients and normals; PGM and PNG
# decoding; the errors of the JSON and the images.
find_package(ZLIB REQUIRED)
mwarp_test(terrain_test SOURCES terrain_test.cc DEPS mwarp::terrain ZLIB::ZLIB)
