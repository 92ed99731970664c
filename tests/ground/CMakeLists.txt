# Terrain maps and forms (src/ground): hand-worked heights, gradients and normals; PGM and PNG
# decoding; the errors of the JSON and the images. The test writes its PNG files chunk by chunk
# with zlib (compress, crc32), independently of the libpng that decodes them.
find_package(ZLIB REQUIRED)
mwarp_test(ground_test SOURCES ground_test.cc DEPS mwarp::ground ZLIB::ZLIB)
