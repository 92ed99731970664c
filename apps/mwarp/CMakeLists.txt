add_executable(mwarp main.cc)
target_link_libraries(mwarp PRIVATE mwarp::cli CLI11::CLI11 spdlog::spdlog mwarp_warnings)
