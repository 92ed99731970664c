find_package(Eigen3 3.3 REQUIRED NO_MODULE)
mwarp_test(warp_test SOURCES mlbspline_test.cc windows_test.cc DEPS mwarp::warp Eigen3::Eigen)
