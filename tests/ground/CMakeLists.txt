# Terrain maps and forms (src/ground): hand-worked heights, gradients and normals; PGM and PNG
# decoding; the errors of the JSON and the images.
find_package(ZLIB REQUIRED)
mwarp_test(ground_test SOURCES ground_test.cc DEPS mwarp::ground ZLIB::ZLIB)
