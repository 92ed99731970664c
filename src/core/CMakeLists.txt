mwarp_module(core SOURCES euler.cc DEPS Eigen3::Eigen)
