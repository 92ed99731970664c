# The file rule's checker (cmake/check_no_paths.cmake) on two small trees it writes under WORK:
# one where only io, load, batch and cli touch files (it must pass), and one that breaks the rule
# in each way the checker knows (it must fail, naming exactly those lines).
#   cmake -DCHECKER=<cmake/check_no_paths.cmake> -DWORK=<folder> -P no_paths_selftest.cmake
file(REMOVE_RECURSE ${WORK})
foreach(tree good bad)
  file(WRITE ${WORK}/${tree}/src/io/io.cc "#include <fcntl.h>\nint f() { return ::open(\"a\", 0); }\n")
  file(WRITE ${WORK}/${tree}/src/load/load.cc "#include \"io/io.h\"\n#include <filesystem>\n")
  file(WRITE ${WORK}/${tree}/src/cli/cli.cc "#include <fstream>\nstd::ifstream in;\n")
  file(WRITE ${WORK}/${tree}/src/edit/edit.cc
       "// fopen( in a comment, \"fopen(\" in a string\nauto open = [] {};\nvoid g() { open(); }\n")
endforeach()
file(WRITE ${WORK}/bad/src/edit/io.cc "#include \"io/io.h\"\n#include <sys/stat.h>\n")
file(WRITE ${WORK}/bad/src/plot/plot.cc
     "void h() {\n  FILE* f = fopen(\"x\", \"r\");\n  std::ofstream o;\n  ::open(\"y\", 0);\n}\n")

function(run tree out_rc out_text)
  execute_process(COMMAND ${CMAKE_COMMAND} -DROOT=${WORK}/${tree} -P ${CHECKER}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${out_rc} ${rc} PARENT_SCOPE)
  set(${out_text} "${out}${err}" PARENT_SCOPE)
endfunction()

run(good rc text)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the good tree failed:\n${text}")
endif()
run(bad rc text)
if(rc EQUAL 0)
  message(FATAL_ERROR "the bad tree passed:\n${text}")
endif()
foreach(piece "src/edit/io.cc:1: includes io/io.h" "src/edit/io.cc:2: includes sys/stat.h"
        "src/plot/plot.cc:2: calls fopen()" "src/plot/plot.cc:3: names std::ofstream"
        "src/plot/plot.cc:4: calls ::open()")
  string(FIND "${text}" "${piece}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the bad tree's report lacks '${piece}':\n${text}")
  endif()
endforeach()
foreach(allowed "src/io/" "src/load/" "src/cli/" "src/edit/edit.cc")
  string(FIND "${text}" "${allowed}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "the bad tree's report names '${allowed}', which keeps the rule:\n${text}")
  endif()
endforeach()
