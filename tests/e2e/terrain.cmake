# `mwarp terrain` through the binary (tests/e2e/CMakeLists.txt):
#   MODE=identity: a flat terrain at the clip's own ground (read from `mwarp contacts --json`)
#                  writes the input's bytes.
#   MODE=example:  examples/terrain on data/walk_planted.bvh: exit 0, a report with every contact.
#   MODE=pipeline: mwarp contacts --json | examples/terrain/contacts_to_holds.py | mwarp edit - :
#                  exit 0, every constraint met.
#   MODE=refused:  a bad terrain file: exit EXPECT_RC, message matching MESSAGE, no output file.
# -DMWARP=<binary> -DCLIP=<bvh> -DWORK=<folder> [-DTERRAIN=<json>] [-DSOURCE_DIR=<checkout>]
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(rc ${rc} PARENT_SCOPE)
  set(out "${out}" PARENT_SCOPE)
  set(err "${err}" PARENT_SCOPE)
endfunction()

if(MODE STREQUAL "identity")
  run(${MWARP} contacts ${CLIP} --json)
  string(JSON ground GET "${out}" ground height)
  string(JSON up GET "${out}" ground up_axis)
  # A box that covers nothing, at the ground's height everywhere: flat.
  file(WRITE ${WORK}/flat.json
       "{\"version\": 1, \"box\": {\"min\": [0, 0], \"max\": [0, 0], \"top\": ${ground}, \"height\": ${ground}}}\n")
  run(${MWARP} terrain ${CLIP} --terrain ${WORK}/flat.json -o ${WORK}/out.bvh)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "exit ${rc}: ${err}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/out.bvh ${CLIP} RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "flat terrain at ${ground} (${up}): ${WORK}/out.bvh differs from ${CLIP}")
  endif()
elseif(MODE STREQUAL "example")
  run(${MWARP} terrain ${CLIP} --terrain ${TERRAIN} -o ${WORK}/out.bvh --report ${WORK}/report.json)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "exit ${rc}: ${err}")
  endif()
  file(READ ${WORK}/report.json report)
  string(JSON n LENGTH "${report}" contacts)
  string(JSON unmet GET "${report}" summary unmet_keys)
  string(JSON top GET "${report}" contacts 5 new_ground)
  if(n LESS 8 OR NOT unmet EQUAL 0)
    message(FATAL_ERROR "report: ${n} contacts, ${unmet} unmet keys\n${report}")
  endif()
  message(STATUS "${n} contacts, the sixth on ground ${top}")
elseif(MODE STREQUAL "pipeline")
  execute_process(COMMAND ${MWARP} contacts ${CLIP} --json
                  COMMAND python3 ${SOURCE_DIR}/examples/terrain/contacts_to_holds.py
                  COMMAND ${MWARP} edit ${CLIP} - -o ${WORK}/out.bvh
                  RESULTS_VARIABLE rcs ERROR_VARIABLE err)
  if(NOT rcs STREQUAL "0;0;0")
    message(FATAL_ERROR "exit codes ${rcs}: ${err}")
  endif()
  if(NOT err MATCHES "([0-9]+) of ([0-9]+) constraints met, 0 unreachable")
    message(FATAL_ERROR "summary: ${err}")
  endif()
elseif(MODE STREQUAL "refused")
  run(${MWARP} terrain ${CLIP} --terrain ${TERRAIN} -o ${WORK}/out.bvh --report ${WORK}/r.json)
  if(NOT rc EQUAL EXPECT_RC OR NOT err MATCHES "${MESSAGE}")
    message(FATAL_ERROR "expected exit ${EXPECT_RC} and '${MESSAGE}', found ${rc}: ${err}")
  endif()
  if(EXISTS ${WORK}/out.bvh OR EXISTS ${WORK}/r.json)
    message(FATAL_ERROR "an output was written for a refused terrain")
  endif()
endif()
