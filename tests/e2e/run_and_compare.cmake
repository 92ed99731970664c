# Runs a command, writing its standard output to OUT, then compares OUT with EXPECTED byte for byte.
# cmake -DCOMMAND="prog;arg;..." [-DARGS="arg|arg|..."] -DOUT=file -DEXPECTED=file -P run_and_compare.cmake
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${COMMAND} ${args} OUTPUT_FILE ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "command failed (${rc}): ${COMMAND}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${EXPECTED} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "${OUT} differs from ${EXPECTED}")
endif()
