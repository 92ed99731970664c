# Runs `mwarp` on one bad-input case and checks what happened. Used by tests/bad/CMakeLists.txt.
#   -DMWARP=<binary> -DWORK=<fresh folder for this case> -DARGS=<arguments separated by |>
#   -DEXPECT_RC=<exit code> -DEXPECT=<text that must appear in stderr, verbatim (not a regex)>
#   [-DGENERATE=deep_joints|long_line|long_number|long_name]: writes WORK/generated.bvh first;
#   [-DGENERATE=deep_json|empty_objects_json]: writes WORK/generated.json first;
#   [-DGENERATE=symlink:<file>]: makes WORK/link.bvh, a symbolic link to <file>
# In ARGS, @OUT@ is WORK/out/edited.bvh, @REPORT@ is WORK/out/report.json, @WORK@ is WORK.
# Every run: the exit code, the stderr text, and "error:" at most once on stderr.
# A failed run (exit code other than 0 and 4): WORK/out holds exactly its previous content (a file
# "edited.bvh" with the text "previous output\n", written before the run), so nothing was written,
# replaced or left behind as a temporary file.
# A successful run (0 or 4): the output exists and no NaN or Inf appears in its MOTION section or
# in the report.
cmake_minimum_required(VERSION 3.25)

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/out")
set(out "${WORK}/out/edited.bvh")
set(report "${WORK}/out/report.json")
set(previous "previous output\n")
file(WRITE "${out}" "${previous}")

# Inputs too big to commit are generated here.
if(DEFINED GENERATE)
  set(gen "${WORK}/generated.bvh")
  set(motion "MOTION\nFrames: 1\nFrame Time: 0.033333\n")
  if(GENERATE STREQUAL "deep_joints")
    # 100,000 nested joints, each with a unique name: the parser must stop at its depth limit.
    # Built as 100 blocks of 1000 joints (a CMake loop of 100,000 appends takes a minute).
    set(block "")
    foreach(i RANGE 1 1000)
      string(APPEND block "JOINT j@_${i}\n{\nOFFSET 0 1 0\n")
    endforeach()
    set(text "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n")
    foreach(o RANGE 1 100)
      string(REPLACE "@" "${o}" named "${block}")
      string(APPEND text "${named}")
    endforeach()
    string(REPEAT "}\n" 100000 closing)
    string(APPEND text "${closing}}\n${motion}0 0 0\n")
  elseif(GENERATE STREQUAL "long_line")
    # A frame line of 300,000 values where 3 are expected (about 600 kB on one line).
    string(REPEAT " 0" 300000 values)
    string(CONCAT text "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
             "End Site\n{\nOFFSET 0 1 0\n}\n}\n${motion}${values}\n")
  elseif(GENERATE STREQUAL "long_number")
    # A 1,000,000-digit channel value ("1.000...0"): accepted, it is the number 1.
    string(REPEAT "0" 1000000 zeros)
    string(CONCAT text "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
             "End Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.033333\n"
             "1.${zeros} 90 0\n0 90 0\n")
  elseif(GENERATE STREQUAL "long_name")
    # A joint name of 200,000 characters: refused (bvh::kMaxNameBytes), quoted shortened.
    string(REPEAT "x" 200000 name)
    string(CONCAT text "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
             "JOINT ${name}\n{\nOFFSET 0 1 0\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n}\n"
             "MOTION\nFrames: 2\nFrame Time: 0.033333\n0 90 0\n1 90 0\n")
  elseif(GENERATE STREQUAL "deep_json")
    # 100,000 nested arrays as a constraint file (WORK/generated.json).
    set(gen "${WORK}/generated.json")
    string(REPEAT "[" 100000 text)
  elseif(GENERATE STREQUAL "empty_objects_json")
    # 400,000 empty objects in the constraints array, 1.2 MB (WORK/generated.json).
    set(gen "${WORK}/generated.json")
    string(REPEAT "{}," 400000 objects)
    set(text "{\"version\": 1, \"constraints\": [${objects}{}]}")
  elseif(GENERATE MATCHES "^symlink:(.*)$")
    # WORK/link.bvh, a symbolic link to the given file (no generated.bvh).
    file(CREATE_LINK "${CMAKE_MATCH_1}" "${WORK}/link.bvh" SYMBOLIC)
    set(text "")
  else()
    message(FATAL_ERROR "unknown GENERATE value '${GENERATE}'")
  endif()
  if(NOT GENERATE MATCHES "^symlink:")
    file(WRITE "${gen}" "${text}")
  endif()
endif()

string(REPLACE "|" ";" args "${ARGS}")
string(REPLACE "@OUT@" "${out}" args "${args}")
string(REPLACE "@REPORT@" "${report}" args "${args}")
string(REPLACE "@WORK@" "${WORK}" args "${args}")
execute_process(COMMAND ${MWARP} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE stdout
                ERROR_VARIABLE stderr TIMEOUT 60)
string(SUBSTRING "${stderr}" 0 4000 shown)
set(context "command: mwarp ${args}\nexit code: ${rc}\n--- stderr (first 4000 bytes):\n${shown}")

if(NOT rc STREQUAL EXPECT_RC)
  message(FATAL_ERROR "expected exit code ${EXPECT_RC}, found ${rc}\n${context}")
endif()
string(FIND "${stderr}" "${EXPECT}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "stderr does not contain: ${EXPECT}\n${context}")
endif()
string(REGEX MATCHALL "error:" errors "${stderr}")
list(LENGTH errors n_errors)
if(n_errors GREATER 1)
  message(FATAL_ERROR "expected at most one 'error:' on stderr, found ${n_errors}\n${context}")
endif()
if(stderr MATCHES "assertion failed|runtime error|Sanitizer|internal error")
  message(FATAL_ERROR "mwarp reported a bug\n${context}")
endif()

file(GLOB left RELATIVE "${WORK}/out" "${WORK}/out/*" "${WORK}/out/.*")
if(rc EQUAL 0 OR rc EQUAL 4)
  file(READ "${out}" edited)
  if(edited STREQUAL previous)
    message(FATAL_ERROR "the run succeeded but did not replace ${out}\n${context}")
  endif()
  string(FIND "${edited}" "\nMOTION" motion_at)
  string(SUBSTRING "${edited}" ${motion_at} -1 motion_text)
  if(motion_text MATCHES "([Nn][Aa][Nn]|[Ii][Nn][Ff])")  # the MOTION section holds only numbers
    message(FATAL_ERROR "the edited clip's MOTION section contains '${CMAKE_MATCH_1}'\n${context}")
  endif()
  if(EXISTS "${report}")
    file(READ "${report}" report_text)
    # NaN/Inf as a word, or null where a number belongs (nlohmann::json writes NaN as null).
    if(report_text MATCHES "([^A-Za-z_\"]-?([Nn]a[Nn]|[Ii]nf(inity)?)[^A-Za-z_\"]|\"error[a-z_]*\": null)")
      message(FATAL_ERROR "the report contains '${CMAKE_MATCH_1}'\n${context}")
    endif()
  endif()
  foreach(f IN LISTS left)
    if(f MATCHES "mwarp-")
      message(FATAL_ERROR "temporary file left behind: ${f}\n${context}")
    endif()
  endforeach()
else()
  if(NOT left STREQUAL "edited.bvh")
    message(FATAL_ERROR "a failed run changed the output folder: it holds '${left}'\n${context}")
  endif()
  file(READ "${out}" edited)
  if(NOT edited STREQUAL previous)
    message(FATAL_ERROR "a failed run changed the previous output ${out}\n${context}")
  endif()
endif()
