# libFuzzer harnesses (MWARP_FUZZ=ON; clang only). The top CMakeLists.txt compiles the whole project
# with -fsanitize=fuzzer-no-link,address,undefined under MWARP_FUZZ; each harness links
# -fsanitize=fuzzer. scripts/fuzz.sh builds them in build-fuzz and runs each for a bounded time.
# The targets themselves (targets.cc) are also replayed over corpus/ and regressions/ by
# replay/replay_test.cc in the normal suite.
add_library(mwarp_fuzz_targets STATIC targets.cc)
target_include_directories(mwarp_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(mwarp_fuzz_targets PRIVATE MWARP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(mwarp_fuzz_targets
  PUBLIC mwarp::batch mwarp::ground mwarp::load mwarp::bvh mwarp::constraints mwarp::edit mwarp::report mwarp::figure mwarp::skeleton
  PRIVATE mwarp_warnings)
foreach(harness bvh constraints edit json json_large heightmap manifest)
  add_executable(fuzz_${harness} fuzz_${harness}.cc)
  target_link_libraries(fuzz_${harness} PRIVATE mwarp_fuzz_targets mwarp_warnings)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
endforeach()

# ctest in the fuzz build (ctest --preset fuzz): each harness runs once over its committed seeds
# and crashers, with libFuzzer's own sanitizers and scripts/fuzz.sh's limits (-runs=0: the inputs
# themselves, no mutation; new inputs would go to the first folder, in the build tree).
foreach(harness bvh constraints edit json json_large heightmap manifest)
  set(timeout 10)
  if(harness STREQUAL "json_large")
    set(timeout 5)
  endif()
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/replay/${harness})
  file(MAKE_DIRECTORY ${scratch})
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${harness})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${harness})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${harness})
  endif()
  add_test(NAME fuzz.${harness}.replay
           COMMAND fuzz_${harness} -runs=0 -timeout=${timeout} -rss_limit_mb=2048 ${scratch}
                   ${inputs})
  set_tests_properties(fuzz.${harness}.replay PROPERTIES TIMEOUT 300)
endforeach()
