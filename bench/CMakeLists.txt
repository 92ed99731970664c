find_package(benchmark REQUIRED)

# mwarp_bench(<name> SOURCES ... DEPS ...): one Google Benchmark executable; "support/<name>.h"
# are the benchmarks' shared helpers (support/spawn.h: run a process, its time and peak RSS).
set(MWARP_BENCH_DIR ${CMAKE_CURRENT_SOURCE_DIR})
function(mwarp_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_DEPS} mwarp::load benchmark::benchmark mwarp_warnings)
  target_include_directories(${name} PRIVATE ${MWARP_BENCH_DIR})
  target_compile_definitions(${name} PRIVATE MWARP_SHARED_MOCAP_DIR="${MWARP_SHARED_DIR}/mocap")
endfunction()

foreach(dir bvh skeleton ik warp edit quality cost hash io json batch ground terrain retarget)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
