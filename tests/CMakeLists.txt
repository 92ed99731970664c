find_package(GTest REQUIRED)
include(GoogleTest)

# Test support: tolerances and the path to ../shared/mocap (tests that need it fail, never skip).
add_library(mwarp_test_support INTERFACE)
target_include_directories(mwarp_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(mwarp_test_support INTERFACE
  MWARP_SHARED_MOCAP_DIR="${MWARP_SHARED_DIR}/mocap"
  MWARP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# mwarp_test(<name> SOURCES ... DEPS ...): one GoogleTest executable, discovered by CTest.
function(mwarp_test name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} mwarp_test_support GTest::gtest_main mwarp_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(dir core hash io json bvh skeleton roles constraints ik warp report edit cli e2e bad regress fuzz/replay
            headers)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
