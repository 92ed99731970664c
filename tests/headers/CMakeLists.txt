# The header rule (cmake/MwarpHeaders.cmake): no file outside a module includes one of the
# module's internal headers, checked on this checkout, and the checker itself on trees it writes.
# (That each public header compiles alone is checked by the build: target mwarp_header_check.)
set(checker ${PROJECT_SOURCE_DIR}/cmake/check_internal_includes.cmake)
add_test(NAME headers.internal_includes
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${checker})
add_test(NAME headers.internal_includes_selftest
         COMMAND ${CMAKE_COMMAND} -DCHECKER=${checker} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/selftest
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/selftest.cmake)
set_tests_properties(headers.internal_includes headers.internal_includes_selftest
                     PROPERTIES TIMEOUT 120)
# The file rule (src/load/load.h): no room below load opens a file; and its checker on trees it
# writes.
set(paths_checker ${PROJECT_SOURCE_DIR}/cmake/check_no_paths.cmake)
add_test(NAME headers.no_paths_below_load
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${paths_checker})
add_test(NAME headers.no_paths_below_load_selftest
         COMMAND ${CMAKE_COMMAND} -DCHECKER=${paths_checker}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/no_paths_selftest
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/no_paths_selftest.cmake)
set_tests_properties(headers.no_paths_below_load headers.no_paths_below_load_selftest
                     PROPERTIES TIMEOUT 120)
