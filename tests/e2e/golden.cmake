# Golden end-to-end case: runs `mwarp edit` twice on a bundled clip and constraint file and
# compares the edited BVH and the JSON report with the committed golden files, byte for byte.
# cmake -DMWARP=... -DSOURCE_DIR=... -DCLIP=data/walk.bvh -DCONSTRAINTS=examples/constraints/x.json
#       -DGOLDEN=tests/golden/x -DWORK=<build dir> -DEXPECT_RC=0 -P golden.cmake
# Paths are relative to SOURCE_DIR, the working directory of the run (the report records them).
# The outputs carry the golden files' names: the report names its BVH (output.path).
get_filename_component(name ${GOLDEN} NAME)
foreach(run 1 2)
  set(out ${WORK}/run${run})
  file(MAKE_DIRECTORY ${out})
  execute_process(COMMAND ${MWARP} edit ${CLIP} ${CONSTRAINTS} -o ${out}/${name}.bvh
                          --report ${out}/${name}.report.json -q
                  WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL EXPECT_RC)
    message(FATAL_ERROR "mwarp edit exited ${rc}, expected ${EXPECT_RC}: ${err}")
  endif()
  foreach(ext bvh report.json)
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${out}/${name}.${ext}
                            ${SOURCE_DIR}/${GOLDEN}.${ext} RESULT_VARIABLE diff)
    if(NOT diff EQUAL 0)
      message(FATAL_ERROR "run ${run}: ${out}/${name}.${ext} differs from ${GOLDEN}.${ext} "
                          "(scripts/update-golden.sh regenerates after an intended change)")
    endif()
  endforeach()
endforeach()
