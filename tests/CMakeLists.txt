find_package(GTest REQUIRED)
include(GoogleTest)

# Test support: tests/support/, the header-only helpers shared by the test modules, included as
# "support/<name>.h": paths.h (../shared/mocap and the checkout), clips.h and human_clips.h (loaded
# clips), constraints.h, tolerances.h (each with its reason). A test that includes clips.h links
# mwarp::bvh, skeleton and roles; human_clips.h, mwarp::ik; constraints.h, mwarp::constraints.
# A missing shared clip fails the test, never skips it.
add_library(mwarp_test_support INTERFACE)
# Tests read their clips and files through src/load (load::ReadClip ...), as the commands do.
target_link_libraries(mwarp_test_support INTERFACE mwarp::load)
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

foreach(dir core hash io json ground bvh skeleton figure contacts constraints ik warp report edit batch terrain retarget plot load cli e2e bad regress pose fuzz/replay
            headers)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
