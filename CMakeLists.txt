cmake_minimum_required(VERSION 3.25)
project(mwarp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MWARP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MWARP_BUILD_BENCH "Build the Google Benchmark executables in bench/" ON)
option(MWARP_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MWARP_TSAN "Build everything with ThreadSanitizer (not with MWARP_SANITIZE or MWARP_FUZZ)" OFF)
option(MWARP_WARNINGS_AS_ERRORS "Turn warnings into errors" OFF)
option(MWARP_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang; adds ASan + UBSan)" OFF)
option(MWARP_HEADER_CHECK "Compile each public header of src/ alone (cmake/MwarpHeaders.cmake)" ON)
set(MWARP_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "The shared folder beside the checkout (mocap clips for tests and benchmarks)")
message(STATUS "mwarp: MWARP_BUILD_TESTS=${MWARP_BUILD_TESTS} MWARP_BUILD_BENCH=${MWARP_BUILD_BENCH} "
               "MWARP_SANITIZE=${MWARP_SANITIZE} MWARP_TSAN=${MWARP_TSAN} "
               "MWARP_WARNINGS_AS_ERRORS=${MWARP_WARNINGS_AS_ERRORS} "
               "MWARP_FUZZ=${MWARP_FUZZ} MWARP_HEADER_CHECK=${MWARP_HEADER_CHECK}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)  # formatting in the library (spdlog uses the same)

# Warnings: a non-exported INTERFACE target, linked PRIVATE by every mwarp target.
add_library(mwarp_warnings INTERFACE)
target_compile_options(mwarp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                -Wsign-conversion
                                                $<$<BOOL:${MWARP_WARNINGS_AS_ERRORS}>:-Werror>)

if(MWARP_TSAN AND (MWARP_SANITIZE OR MWARP_FUZZ))
  message(FATAL_ERROR "MWARP_TSAN cannot be combined with MWARP_SANITIZE or MWARP_FUZZ "
                      "(ThreadSanitizer and AddressSanitizer exclude each other)")
endif()
if(MWARP_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(MWARP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MWARP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MWARP_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Public and internal headers; each public header compiled alone (target mwarp_header_check).
include(cmake/MwarpHeaders.cmake)
if(MWARP_HEADER_CHECK)
  add_custom_target(mwarp_header_check ALL)
endif()

# mwarp_module(<name> SOURCES ... DEPS ...): library mwarp_<name>, alias mwarp::<name>, include
# root src/ so that headers are included as "bvh/bvh.h".
function(mwarp_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(mwarp_${name} STATIC ${M_SOURCES})
  add_library(mwarp::${name} ALIAS mwarp_${name})
  target_include_directories(mwarp_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(mwarp_${name} PUBLIC ${M_DEPS} PRIVATE mwarp_warnings)
  if(MWARP_HEADER_CHECK)
    mwarp_header_check(${name})
  endif()
endfunction()

add_subdirectory(src)
add_subdirectory(apps/mwarp)

if(MWARP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MWARP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MWARP_FUZZ)
  enable_testing()  # the harnesses' replay tests (tests/fuzz/CMakeLists.txt)
  add_subdirectory(tests/fuzz)
endif()
# The generator of data/walk.bvh (the project's own example clip); a test checks the file is its output.
add_executable(mwarp_make_walk scripts/make_walk.cc)
target_link_libraries(mwarp_make_walk PRIVATE mwarp::core mwarp_warnings)
# The generator of examples/terrain/stairs_slope.pgm (the terrain example's height map).
add_executable(mwarp_make_terrain scripts/make_terrain.cc)
target_link_libraries(mwarp_make_terrain PRIVATE mwarp_warnings)
install(TARGETS mwarp RUNTIME DESTINATION bin)
