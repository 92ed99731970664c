# The header rule's checker on two small trees it writes under WORK: one that keeps the rule
# (it must pass and list the includers) and one that breaks it in every way the checker knows
# (it must fail, naming exactly those files, and none of the allowed includes).
#   cmake -DCHECKER=<cmake/check_internal_includes.cmake> -DWORK=<folder> -P selftest.cmake
file(REMOVE_RECURSE ${WORK})

# write(<tree> <path> <first line> [include]...): a file whose includes are the given names.
function(write tree path first)
  set(text "${first}\n")
  foreach(name ${ARGN})
    string(APPEND text "#include \"${name}\"\n")
  endforeach()
  file(WRITE ${WORK}/${tree}/${path} "${text}")
endfunction()

foreach(tree good bad)
  write(${tree} src/alpha/alpha.h "// Alpha: public." "alpha/missing.h")
  write(${tree} src/alpha/detail.h "// Internal to src/alpha: helpers.")
  write(${tree} src/alpha/more.h "// Internal to src/alpha: more helpers." "alpha/detail.h")
  write(${tree} src/alpha/alpha.cc "// Alpha." "alpha/alpha.h" "alpha/detail.h" "more.h")
  write(${tree} tests/alpha/alpha_test.cc "// Alpha's test." "alpha/detail.h")
  write(${tree} src/beta/beta.cc "// Beta." "alpha/alpha.h" "vector")
endforeach()
# Allowed above; broken below, one line per way.
write(bad src/alpha/leaky.h "// Alpha: public, but hands on an internal header." "alpha/detail.h")
write(bad src/beta/uses.cc "// Beta, reaching in." "alpha/detail.h")
write(bad apps/tool/main.cc "// An app, by a relative path." "../../src/alpha/more.h")
write(bad bench/alpha/alpha_bench.cc "// The module's bench is not its tests." "alpha/detail.h")
write(bad tests/beta/beta_test.cc "// Another module's test." "alpha/detail.h")
write(bad src/beta/misplaced.h "// Internal to src/alpha: but in src/beta.")
write(bad src/beta/old.h "// Private to src/beta: the old wording.")

function(run tree out_rc out_text)
  execute_process(COMMAND ${CMAKE_COMMAND} -DROOT=${WORK}/${tree} -P ${CHECKER}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${out_rc} ${rc} PARENT_SCOPE)
  set(${out_text} "${out}${err}" PARENT_SCOPE)
endfunction()

function(expect text piece)
  string(FIND "${text}" "${piece}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "expected the checker to print '${piece}'; it printed:\n${text}")
  endif()
endfunction()

run(good rc text)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the checker failed a tree that keeps the rule (exit ${rc}):\n${text}")
endif()
expect("${text}" "headers: 1 public, 2 internal")
expect("${text}" "internal to src/alpha: src/alpha/detail.h, included by src/alpha/alpha.cc, \
src/alpha/more.h, tests/alpha/alpha_test.cc")
expect("${text}" "internal to src/alpha: src/alpha/more.h, included by src/alpha/alpha.cc\n")

run(bad rc text)
if(rc EQUAL 0)
  message(FATAL_ERROR "the checker passed a tree that breaks the rule:\n${text}")
endif()
expect("${text}" "header rule broken (7;")
expect("${text}" "src/alpha/leaky.h: public header includes src/alpha/detail.h, internal to \
src/alpha (every includer of src/alpha/leaky.h would get it)")
expect("${text}" "src/beta/uses.cc: includes src/alpha/detail.h, internal to src/alpha")
expect("${text}" "apps/tool/main.cc: includes src/alpha/more.h, internal to src/alpha")
expect("${text}" "bench/alpha/alpha_bench.cc: includes src/alpha/detail.h, internal to src/alpha")
expect("${text}" "tests/beta/beta_test.cc: includes src/alpha/detail.h, internal to src/alpha")
expect("${text}" "src/beta/misplaced.h:1: marked internal to src/alpha, but it is in src/beta")
expect("${text}" "src/beta/old.h:1: begins like an internal header but is not marked as one \
(write '// Internal to src/beta: ...')")
foreach(allowed src/alpha/alpha.cc src/alpha/more.h tests/alpha/alpha_test.cc)
  string(FIND "${text}" "${allowed}: " at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "the checker refused an allowed include in ${allowed}:\n${text}")
  endif()
endforeach()
message("checker self-test passed")
