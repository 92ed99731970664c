# `mwarp plot` and `mwarp edit --plot` through the binary. One scenario per CASE.
# cmake -DMWARP=... -DSOURCE_DIR=... -DWORK=<empty dir> -DCASE=<name> [-DNAME=<example>]
#       [-DCLIP=<shared clip>] -P plot_cli.cmake
# Golden pages are made by `mwarp plot` in SOURCE_DIR with relative paths (the page names them):
# scripts/update-golden.sh rewrites them after an intended change.
cmake_policy(VERSION 3.25)  # CMP0054: a quoted CASE value is a string, never a variable
set(examples ${SOURCE_DIR}/examples/constraints)
set(golden ${SOURCE_DIR}/tests/golden)
set(data ${SOURCE_DIR}/tests/plot/data)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run expect_rc dir)
  execute_process(COMMAND ${MWARP} ${ARGN} RESULT_VARIABLE rc ERROR_VARIABLE err
                  WORKING_DIRECTORY ${dir})
  if(NOT rc EQUAL expect_rc)
    message(FATAL_ERROR "mwarp ${ARGN}: exit ${rc}, expected ${expect_rc}\n${err}")
  endif()
  set(stderr "${err}" PARENT_SCOPE)
endfunction()

function(expect_same a b)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${a} ${b} RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "${a} differs from ${b} (scripts/update-golden.sh after an intended "
                        "change)")
  endif()
endfunction()

# count(<var> <file> <literal>): how often the literal text occurs in the file.
function(count var file text)
  file(READ ${file} page)
  string(REPLACE "${text}" "" stripped "${page}")
  string(LENGTH "${page}" a)
  string(LENGTH "${stripped}" b)
  string(LENGTH "${text}" n)
  math(EXPR c "(${a} - ${b}) / ${n}")
  set(${var} ${c} PARENT_SCOPE)
endfunction()

if(CASE STREQUAL "golden")
  # The page of each example's golden edit, twice: the committed bytes both times.
  foreach(run 1 2)
    run(0 ${SOURCE_DIR} plot data/walk.bvh tests/golden/walk_${NAME}.bvh
        --constraints examples/constraints/${NAME}.json
        --report tests/golden/walk_${NAME}.report.json -o ${WORK}/walk_${NAME}.html)
    expect_same(${WORK}/walk_${NAME}.html ${golden}/plot/walk_${NAME}.html)
  endforeach()
elseif(CASE STREQUAL "edit_plot_is_plot_of_its_outputs")
  # edit --plot draws what plot draws from the edit's BVH and report (same names, same bytes).
  foreach(name several_effectors root_step_up)
    run(0 ${SOURCE_DIR} edit data/walk.bvh examples/constraints/${name}.json -o ${WORK}/${name}.bvh
        --report ${WORK}/${name}.json --plot ${WORK}/${name}.edit.html -q)
    run(0 ${SOURCE_DIR} plot data/walk.bvh ${WORK}/${name}.bvh
        --constraints examples/constraints/${name}.json --report ${WORK}/${name}.json
        -o ${WORK}/${name}.plot.html)
    expect_same(${WORK}/${name}.edit.html ${WORK}/${name}.plot.html)
  endforeach()
elseif(CASE STREQUAL "terrain_plot_is_plot_of_its_report")
  # terrain --plot draws what plot draws from the walk's BVH and its terrain report (rows: one per
  # planted contact, feet on their ankles); -o naming an input is refused, nothing written.
  run(0 ${SOURCE_DIR} terrain data/walk_planted.bvh --terrain examples/terrain/stairs_slope.json
      -o ${WORK}/t.bvh --report ${WORK}/t.json --plot ${WORK}/t.terrain.html -q)
  run(0 ${SOURCE_DIR} plot data/walk_planted.bvh ${WORK}/t.bvh --report ${WORK}/t.json
      -o ${WORK}/t.plot.html)
  expect_same(${WORK}/t.terrain.html ${WORK}/t.plot.html)
  file(READ ${WORK}/t.json report)
  string(JSON contacts LENGTH "${report}" contacts)
  count(rows ${WORK}/t.plot.html "<a href=\"#pose-")
  if(NOT rows EQUAL contacts OR contacts LESS 2)
    message(FATAL_ERROR "expected one row per contact (${contacts}), found ${rows}")
  endif()
  run(2 ${SOURCE_DIR} terrain data/walk_planted.bvh --terrain examples/terrain/stairs_slope.json
      -o ${WORK}/u.bvh --plot data/walk_planted.bvh -q)
  if(EXISTS ${WORK}/u.bvh)
    message(FATAL_ERROR "terrain --plot over its input wrote the BVH")
  endif()
elseif(CASE STREQUAL "constraints_without_report")
  # Rows from the constraint file alone: no status column values, targets still drawn.
  run(0 ${SOURCE_DIR} plot data/walk.bvh tests/golden/walk_step_on_box.bvh
      --constraints examples/constraints/step_on_box.json -o ${WORK}/p.html)
  count(rows ${WORK}/p.html "<a href=\"#pose-")
  count(poses ${WORK}/p.html "<svg class=\"pose\"")
  if(NOT rows EQUAL 5 OR NOT poses EQUAL 4)
    message(FATAL_ERROR "expected 5 rows and 4 poses (2 key frames), found ${rows} and ${poses}")
  endif()
  file(READ ${WORK}/p.html page)
  if(NOT page MATCHES "no report: targets resolved from the constraint file")
    message(FATAL_ERROR "the summary does not say the rows come from the constraint file")
  endif()
elseif(CASE STREQUAL "unmet_rows_and_strict")
  # A shared human clip, 2,752 frames, 50 constraints (the head's 10, two heights off, out of
  # reach even with the body): the page is
  # written with exit 4, its unmet rows marked; with --strict nothing is written.
  run(4 ${WORK} edit ${CLIP} ${data}/cmu_01_01_jumps_50.json -o j.bvh --report j.json
      --plot j.html -q)
  count(unmet ${WORK}/j.html "<tr class=\"unmet\">")
  count(poses ${WORK}/j.html "<svg class=\"pose\"")
  if(NOT unmet EQUAL 10 OR NOT poses EQUAL 100)
    message(FATAL_ERROR "expected 10 unmet rows and 100 poses, found ${unmet} and ${poses}")
  endif()
  run(4 ${WORK} edit ${CLIP} ${data}/cmu_01_01_jumps_50.json -o s.bvh --plot s.html --strict -q)
  if(EXISTS ${WORK}/s.html OR EXISTS ${WORK}/s.bvh)
    message(FATAL_ERROR "--strict with unmet constraints wrote an output")
  endif()
elseif(CASE STREQUAL "shared_clip")
  # Any rig: an orientation-only edit (no lengths, so it fits every clip's units) drawn.
  run(0 ${WORK} edit ${CLIP} ${data}/turn_right_hand.json -o e.bvh --report e.json --plot e.html
      -q)
  count(poses ${WORK}/e.html "<svg class=\"pose\"")
  count(traj ${WORK}/e.html "<svg class=\"trajectory\"")
  if(NOT poses EQUAL 4 OR NOT traj EQUAL 4)
    message(FATAL_ERROR "expected 4 poses and 4 trajectories, found ${poses} and ${traj}")
  endif()
elseif(CASE STREQUAL "batch_overview")
  # A results file of `mwarp batch` (src/batch/batch.h "Results"; made by that command, its paths
  # pointed at the golden edits): two jobs drawn, one failed, a line cut by a kill skipped. Its
  # lines name their files from the source folder ("base": "../../.."), farther than a batch's own
  # folders reach: --read-from allows it.
  run(0 ${SOURCE_DIR} plot --batch tests/plot/data/batch_results.jsonl -o ${WORK}/site/index.html
      --read-from ${SOURCE_DIR})
  if(NOT stderr MATCHES "batch_results.jsonl:4: warning: not a result line, skipped")
    message(FATAL_ERROR "the cut line is not named: ${stderr}")
  endif()
  set(index ${WORK}/site/index.html)
  count(jobs ${index} "<tr class=\"job")
  count(failed ${index} "<tr class=\"job unmet\"")
  count(thumbs ${index} "<svg class=\"thumbnail\"")
  count(links ${index} "<a href=\"index_jobs/")
  if(NOT jobs EQUAL 3 OR NOT failed EQUAL 1 OR NOT thumbs EQUAL 2 OR NOT links EQUAL 2)
    message(FATAL_ERROR "expected 3 jobs (1 failed), 2 thumbnails, 2 links; found ${jobs} "
                        "(${failed}), ${thumbs}, ${links}")
  endif()
  # Without --read-from no job is drawn: the overview still lists them, in folders it creates.
  run(0 ${SOURCE_DIR} plot --batch tests/plot/data/batch_results.jsonl
      -o ${WORK}/bare/site/index.html)
  count(bare_jobs ${WORK}/bare/site/index.html "<tr class=\"job")
  if(NOT bare_jobs EQUAL 3 OR NOT stderr MATCHES "is not drawn: ")
    message(FATAL_ERROR "expected 3 jobs listed, none drawn; found ${bare_jobs}: ${stderr}")
  endif()
  # Each job's page is the page of its edit: the golden page of that example.
  foreach(name kick_higher reach_and_wave)
    file(GLOB page ${WORK}/site/index_jobs/*_tests_golden_walk_${name}.bvh.html)
    expect_same(${page} ${golden}/plot/walk_${name}.html)
  endforeach()
elseif(CASE STREQUAL "bad_inputs")
  # Clips of two skeletons: exit 3, named, nothing written.
  run(3 ${SOURCE_DIR} plot data/walk.bvh ${CLIP} -o ${WORK}/x.html)
  if(NOT stderr MATCHES "error: not an edit of data/walk.bvh: joints: ")
    message(FATAL_ERROR "unexpected message: ${stderr}")
  endif()
  # A report of another clip: its frame is outside this one.
  file(READ ${golden}/walk_kick_higher.report.json report)
  string(REPLACE "\"frame\": 45" "\"frame\": 450" report "${report}")
  file(WRITE ${WORK}/r.json "${report}")
  run(3 ${SOURCE_DIR} plot data/walk.bvh tests/golden/walk_kick_higher.bvh --report ${WORK}/r.json
      -o ${WORK}/x.html)
  if(NOT stderr MATCHES "r.json: error: constraints\\[0\\].frame: 450 is outside the clip")
    message(FATAL_ERROR "unexpected message: ${stderr}")
  endif()
  # -o naming an input: exit 2, the input untouched.
  file(COPY ${SOURCE_DIR}/data/walk.bvh DESTINATION ${WORK})
  run(2 ${WORK} plot walk.bvh ${golden}/walk_kick_higher.bvh -o ./walk.bvh)
  expect_same(${WORK}/walk.bvh ${SOURCE_DIR}/data/walk.bvh)
  run(2 ${WORK} edit walk.bvh ${examples}/kick_higher.json -o k.bvh --plot walk.bvh)
  run(2 ${WORK} edit walk.bvh ${examples}/kick_higher.json -o k.bvh --plot k.bvh)
  expect_same(${WORK}/walk.bvh ${SOURCE_DIR}/data/walk.bvh)
  file(GLOB left ${WORK}/*.html ${WORK}/k.bvh)
  if(left)
    message(FATAL_ERROR "a refused run wrote ${left}")
  endif()
else()
  message(FATAL_ERROR "unknown CASE ${CASE}")
endif()
