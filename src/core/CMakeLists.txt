mwarp_module(core SOURCES euler.cc DEPS Eigen3::Eigen)
target_compile_definitions(mwarp_core PUBLIC MWARP_VERSION="${PROJECT_VERSION}")
