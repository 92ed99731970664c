# Checks the header rule of cmake/MwarpHeaders.cmake on a checkout: no file outside a module
# includes one of the module's internal headers (first line "// Internal to src/<module>: ...").
#   cmake -DROOT=<checkout> -P cmake/check_internal_includes.cmake
# Reads every C++ file (.h .hh .hpp .cc .cpp .cxx .c) under src/, apps/, bench/, tests/ and scripts/
# and resolves each #include "x" or <x> as the compiler would find a project header: first beside
# the including file, then under src/. An internal header may be included by
#   - its own module's sources and other internal headers (src/<module>/), and
#   - its own module's tests (tests/<module>/);
# anything else is a violation: other modules, apps/, bench/, other tests, and the module's own
# public headers (which would hand the internal header on to every includer). A first line that
# begins "// Internal" or "// Private" but is not the marker, or a marker naming another module
# than the header's folder, is a violation too. Prints each internal header with its includers,
# then fails (exit 1) listing every violation.
cmake_minimum_required(VERSION 3.25)
if(NOT DEFINED ROOT)
  message(FATAL_ERROR "usage: cmake -DROOT=<checkout> -P check_internal_includes.cmake")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/MwarpHeaders.cmake)
get_filename_component(ROOT "${ROOT}" ABSOLUTE)
set(violations "")

# The internal headers (paths relative to ROOT) and their modules.
file(GLOB_RECURSE module_headers RELATIVE ${ROOT} ${ROOT}/src/*.h)
list(SORT module_headers)
set(internal "")
set(public "")
foreach(header ${module_headers})
  if(NOT header MATCHES "^src/([^/]+)/")
    continue()  # src/*.h outside a module folder: no module to be internal to
  endif()
  set(folder ${CMAKE_MATCH_1})
  mwarp_internal_module(${ROOT}/${header} module)
  if(module STREQUAL "")
    file(READ ${ROOT}/${header} head LIMIT 200)
    if(head MATCHES "^// (Internal|Private)")
      list(APPEND violations "${header}:1: begins like an internal header but is not marked as \
one (write '// Internal to src/${folder}: ...')")
    endif()
    list(APPEND public ${header})
  elseif(NOT module STREQUAL folder)
    list(APPEND violations
         "${header}:1: marked internal to src/${module}, but it is in src/${folder}")
  else()
    list(APPEND internal ${header})
    set(module_of_${header} ${module})
    set(includers_of_${header} "")
  endif()
endforeach()

# Every #include of every C++ file, resolved.
set(globs "")
foreach(top src apps bench tests scripts)
  foreach(ext h hh hpp cc cpp cxx c)
    list(APPEND globs ${ROOT}/${top}/*.${ext})
  endforeach()
endforeach()
file(GLOB_RECURSE files RELATIVE ${ROOT} ${globs})
list(SORT files)
foreach(file ${files})
  get_filename_component(dir ${ROOT}/${file} DIRECTORY)
  file(STRINGS ${ROOT}/${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<][^\">]+[\">]")
  foreach(line ${lines})
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[\"<]([^\">]+)[\">].*" "\\1" name "${line}")
    set(resolved "")
    foreach(candidate ${dir}/${name} ${ROOT}/src/${name})
      if(EXISTS ${candidate} AND NOT IS_DIRECTORY ${candidate})
        cmake_path(NORMAL_PATH candidate OUTPUT_VARIABLE resolved)
        break()
      endif()
    endforeach()
    if(resolved STREQUAL "")
      continue()  # a system or third-party header
    endif()
    cmake_path(RELATIVE_PATH resolved BASE_DIRECTORY ${ROOT} OUTPUT_VARIABLE header)
    if(NOT DEFINED module_of_${header})
      continue()  # not an internal header
    endif()
    set(module ${module_of_${header}})
    list(APPEND includers_of_${header} ${file})
    list(FIND public ${file} file_is_public)
    if(file MATCHES "^src/${module}/" AND file_is_public EQUAL -1)
      continue()  # the module's own sources and internal headers
    elseif(file MATCHES "^tests/${module}/")
      continue()  # the module's own tests
    elseif(file MATCHES "^src/${module}/")
      list(APPEND violations "${file}: public header includes ${header}, internal to \
src/${module} (every includer of ${file} would get it)")
    else()
      list(APPEND violations "${file}: includes ${header}, internal to src/${module}")
    endif()
  endforeach()
endforeach()

list(LENGTH internal n_internal)
list(LENGTH public n_public)
message("headers: ${n_public} public, ${n_internal} internal")
foreach(header ${internal})
  list(REMOVE_DUPLICATES includers_of_${header})
  list(JOIN includers_of_${header} ", " who)
  if(who STREQUAL "")
    set(who "nothing")
  endif()
  message("internal to src/${module_of_${header}}: ${header}, included by ${who}")
endforeach()
if(violations)
  list(LENGTH violations n)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "header rule broken (${n}; cmake/MwarpHeaders.cmake):\n  ${text}")
endif()
message("headers: no file outside a module includes one of its internal headers")
