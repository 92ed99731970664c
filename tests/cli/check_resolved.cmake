# `mwarp check --json` prints a file `mwarp edit` takes and gives the same bytes with: holds and
# positions relative_to another joint resolved (neither key is left), the edit of the resolved
# file byte-identical to the edit of the original.
#   -DMWARP=<binary> -DCLIP=<bvh> -DCONSTRAINTS=<json> -DWORK=<folder>
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${MWARP} -q check ${CLIP} ${CONSTRAINTS} --json RESULT_VARIABLE rc
                OUTPUT_FILE ${WORK}/resolved.json ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check --json: exit ${rc}\n${err}")
endif()
file(READ ${WORK}/resolved.json resolved)
if(resolved MATCHES "\"hold\"|\"relative_to\"")
  message(FATAL_ERROR "check --json left a hold or a relative_to unresolved:\n${resolved}")
endif()
if(NOT resolved MATCHES "\"position\":")
  message(FATAL_ERROR "check --json wrote no absolute position:\n${resolved}")
endif()
foreach(run original resolved)
  if(run STREQUAL "original")
    set(file ${CONSTRAINTS})
  else()
    set(file ${WORK}/resolved.json)
  endif()
  execute_process(COMMAND ${MWARP} -q edit ${CLIP} ${file} -o ${WORK}/${run}.bvh
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "edit with the ${run} file: exit ${rc}\n${err}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/original.bvh ${WORK}/resolved.bvh
                RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "edit with the resolved file differs from edit with ${CONSTRAINTS}")
endif()
