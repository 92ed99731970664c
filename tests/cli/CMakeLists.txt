# End-to-end tests of the `mwarp` binary's first commands (info, check): exit codes and output.
# Each test runs the binary once through run_expect.cmake (exit code, stdout/stderr regexes, JSON
# fields). Clips come from ../shared/mocap, read where they are; a missing clip fails (exit 5).
set(MOCAP ${MWARP_SHARED_DIR}/mocap)
set(DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

# mwarp_cli_test(<name> RC <exit code> ARGS <arg>... [STDOUT <regex>] [STDERR <regex>]
#                [ERRORS <count of "error:" on stderr>] [JSON <path/key=value>...])
function(mwarp_cli_test name)
  cmake_parse_arguments(T "" "RC;STDOUT;STDERR;ERRORS" "ARGS;JSON" ${ARGN})
  list(JOIN T_ARGS "|" args)
  set(defs -DMWARP=$<TARGET_FILE:mwarp> "-DARGS=${args}" -DEXPECT_RC=${T_RC})
  if(DEFINED T_STDOUT)
    list(APPEND defs "-DSTDOUT_REGEX=${T_STDOUT}")
  endif()
  if(DEFINED T_STDERR)
    list(APPEND defs "-DSTDERR_REGEX=${T_STDERR}")
  endif()
  if(DEFINED T_ERRORS)
    list(APPEND defs "-DSTDERR_ERRORS=${T_ERRORS}")
  endif()
  if(T_JSON)
    list(JOIN T_JSON "|" checks)
    list(APPEND defs "-DJSON_CHECKS=${checks}")
  endif()
  add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} ${defs} -P
                                    ${CMAKE_CURRENT_SOURCE_DIR}/run_expect.cmake)
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 60)
endfunction()

# --- help and command line ---
mwarp_cli_test(help_lists_exit_codes RC 0 ARGS --help
  STDOUT "Exit codes:.*0  success.*1  mwarp diff: the clips differ.*2  bad command line.*3  bad input.*4  some constraints could not be met.*5  a file could not be read or written.*6  mwarp info: some of the 18 roles could not be mapped.*9  internal error")
mwarp_cli_test(help_lists_subcommands RC 0 ARGS --help STDOUT "info.*check")
mwarp_cli_test(no_subcommand_is_usage_error RC 2 ARGS)
mwarp_cli_test(unknown_subcommand_is_usage_error RC 2 ARGS frobnicate
  STDERR "^error: unknown command 'frobnicate'; the commands are info, pose, diff, check, solve, edit, plot, batch, contacts, terrain \\(mwarp --help\\)\n$")
mwarp_cli_test(unknown_subcommand_after_flags RC 2 ARGS -q frobnicate STDERR "unknown command 'frobnicate'")
mwarp_cli_test(mistyped_subcommand_did_you_mean RC 2 ARGS dif a.bvh b.bvh
  STDERR "^error: unknown command 'dif' \\(did you mean 'diff'\\?\\); the commands are ")
mwarp_cli_test(mistyped_option_did_you_mean RC 2 ARGS diff --tolerence 1 a.bvh b.bvh
  STDERR "^error: mwarp diff: unknown option '--tolerence' \\(did you mean '--tolerance'\\?\\)\n$")
mwarp_cli_test(mistyped_option_with_value_did_you_mean RC 2 ARGS pose --joins=Hips a.bvh
  STDERR "^error: mwarp pose: unknown option '--joins' \\(did you mean '--joints'\\?\\)\n$")
mwarp_cli_test(version RC 0 ARGS --version STDOUT "^mwarp [0-9]+\\.[0-9]+\\.[0-9]+\n$")
mwarp_cli_test(info_without_clip_is_usage_error RC 2 ARGS info STDERR "clip is required")
mwarp_cli_test(bad_position_channels_value_is_usage_error RC 2
  ARGS info ${MOCAP}/cmu_02_01_walk.bvh --position-channels double)

# --- info maps every human clip of ../shared/mocap ---
foreach(clip
    assimp_boxing_toes bandai1_kick_normal_001 bandai2_raise_up_right_hand_normal_001
    bandai2_wave_right_hand_normal_001 bvhtoolbox_walk01_root_offset cmu_01_01_jumps
    cmu_01_03_climb_swing cmu_02_01_walk cmu_02_02_walk_daz cmu_05_02_dance_pirouette
    cmu_05_20_dance_daz cmu_05_20_dance_mb cmu_06_14_basketball_dribble_shoot
    cmu_10_01_soccer_kick_cs cmu_131_01_walk_3dsmax cmu_60_12_salsa_daz_meters
    lafan1_resolved_geno_stance makehuman_face_poseunits_zup makehuman_tpose_zup
    mixamorig_test_freebvh mocapbank_test_crlf opencollar_sl_kneel pybvh_test1_zup_mixed_orders
    pybvh_test2_yxz_crlf threejs_pirouette_2016)
  mwarp_cli_test(info_maps_all_roles.${clip} RC 0 ARGS info -q ${MOCAP}/${clip}.bvh
    STDOUT "roles:.*right_ankle +[^ -]")
endforeach()

mwarp_cli_test(info_text_lists_joints_channels_and_measures RC 0 ARGS info ${MOCAP}/cmu_02_01_walk.bvh
  STDOUT "frames: 343 \\(declared 343\\), frame time 0.008333 s.*position channels: root add, others add: .*joints: 31, channels: 96.*  Hips +parent - +Xposition Yposition Zposition Zrotation Yrotation Xrotation.*  right_wrist +RightHand.*left_arm +upper [0-9.]+  lower [0-9.]+  reach [0-9.]+.*height +[0-9.]+ along \\+Y")
# The JSON numbers are checked against SOURCES.md (frames, frame time) and the role map. The frame
# time is matched in the text: CMake's JSON reader re-prints numbers with 17 digits.
mwarp_cli_test(info_json RC 0 ARGS info --json ${MOCAP}/cmu_02_01_walk.bvh
  STDOUT "\"frame_time\": 0.008333,\n"
  JSON frames=343 declared_frames=343 roles/right_wrist=RightHand
       roles/chest=Spine1 roles/hips=Hips joints/0/name=Hips joints/0/channels/0=Xposition
       joints/1/parent=Hips measures/up_axis=+Y position_channels/root=add)
mwarp_cli_test(info_json_zup RC 0 ARGS info --json ${MOCAP}/makehuman_tpose_zup.bvh
  JSON measures/up_axis=+Z roles/left_wrist=wrist.L frames=1)
mwarp_cli_test(info_json_mixamo_prefix RC 0 ARGS info --json ${MOCAP}/mixamorig_test_freebvh.bvh
  JSON roles/right_wrist=mixamorig:RightHand roles/chest=mixamorig:Spine2)
mwarp_cli_test(info_prints_parse_warnings RC 0 ARGS info ${MOCAP}/assimp_boxing_toes.bvh
  STDERR "assimp_boxing_toes.bvh: warning: .*3069.*3070")
mwarp_cli_test(info_quiet_hides_warnings RC 0 ARGS -q info ${MOCAP}/assimp_boxing_toes.bvh
  STDERR "^$")
mwarp_cli_test(info_json_lists_warnings RC 0 ARGS info --json -q ${MOCAP}/assimp_boxing_toes.bvh
  JSON frames=3070 declared_frames=3069)
mwarp_cli_test(info_position_channels_forced RC 0
  ARGS info --json ${MOCAP}/bandai1_kick_normal_001.bvh --position-channels add
  JSON position_channels/root=add position_channels/others=add)
mwarp_cli_test(info_position_channels_detected_bandai RC 0
  ARGS info --json ${MOCAP}/bandai1_kick_normal_001.bvh JSON position_channels/others=replace)

# --- incomplete role maps: exit 6, naming every missing role ---
mwarp_cli_test(info_incomplete_roles_exit_6 RC 6 ARGS info ${MOCAP}/pybvh_full_precision_frame_time.bvh
  STDERR "could not map 16 of 18 roles: chest, neck, left_collar, left_shoulder, left_elbow, left_wrist, right_collar, right_shoulder, right_elbow, right_wrist, left_hip, left_knee, left_ankle, right_hip, right_knee, right_ankle"
  ERRORS 1)
mwarp_cli_test(info_incomplete_roles_json RC 6 ARGS info --json ${MOCAP}/pybvh_rotation_first_root.bvh
  JSON roles/hips=Hips roles/chest=Spine roles/head=Head roles/left_knee=LeftLeg missing_roles/0=neck
       missing_roles/13=right_ankle)
mwarp_cli_test(info_roles_file_overrides RC 0
  ARGS info --json --roles ${DATA}/roles_chest_spine.json ${MOCAP}/cmu_02_01_walk.bvh
  JSON roles/chest=Spine overridden_roles/0=chest roles/neck=Neck)
mwarp_cli_test(info_roles_file_completes_nothing_else RC 6
  ARGS info --roles ${DATA}/roles_complete_pybvh_full_precision.json
       ${MOCAP}/pybvh_full_precision_frame_time.bvh
  STDERR "could not map 14 of 18 roles: left_collar,")
mwarp_cli_test(info_roles_file_unknown_role RC 3
  ARGS info --roles ${DATA}/roles_unknown_key.json ${MOCAP}/cmu_02_01_walk.bvh
  STDERR "roles_unknown_key.json: error: roles.torso: unknown role" ERRORS 1)
mwarp_cli_test(info_roles_file_missing RC 5
  ARGS info --roles ${DATA}/no_such_roles.json ${MOCAP}/cmu_02_01_walk.bvh
  STDERR "no_such_roles.json")
# The command line reads the limits file (ik parses text): a missing one is an I/O error.
mwarp_cli_test(edit_limits_file_missing RC 5
  ARGS edit ${PROJECT_SOURCE_DIR}/data/walk.bvh ${PROJECT_SOURCE_DIR}/examples/constraints/reach_and_wave.json
       -o ${CMAKE_CURRENT_BINARY_DIR}/edit_limits_file_missing.bvh --limits ${DATA}/no_such_limits.json
  STDERR "no_such_limits.json" ERRORS 1)
mwarp_cli_test(info_missing_clip_is_io_error RC 5 ARGS info ${DATA}/no_such_clip.bvh
  STDERR "no_such_clip.bvh" ERRORS 1)
mwarp_cli_test(info_malformed_clip_is_bad_input RC 3 ARGS info ${DATA}/roles_chest_spine.json
  STDERR "roles_chest_spine.json:1:[0-9]+: error: " ERRORS 1)

# --- check ---
mwarp_cli_test(check_ok RC 0 ARGS check ${MOCAP}/cmu_02_01_walk.bvh ${DATA}/cmu_02_01_ok.json
  STDOUT "cmu_02_01_ok.json: ok: 5 constraints on .*cmu_02_01_walk.bvh \\(343 frames\\), frames 50..300, effectors: left_hand 1, right_hand 1, left_foot 1, head 1, root 1\nresolved on .*cmu_02_01_walk.bvh: lengths in file units \\(figure height [0-9.]+ file units\\), axes world \\(the clip's own\\), frame time 0.008333 s \\(120.005 fps\\)\n  constraints\\[0\\]: right_hand at frame 120, k 30, offset 0 1.5 0\n")
# --numbers: input (default, the line's decimals) or shortest (the exact doubles).
mwarp_cli_test(edit_numbers_must_be_input_or_shortest RC 2
  ARGS edit ${PROJECT_SOURCE_DIR}/data/walk.bvh ${PROJECT_SOURCE_DIR}/examples/constraints/reach_and_wave.json
       -o ${CMAKE_CURRENT_BINARY_DIR}/numbers_bad.bvh --numbers exact
  STDERR "--numbers: exact not in {input,shortest}")
# Ranges are edit::Options::Validate()'s, the same words a library caller and a manifest get, with
# the flag's name; nothing is written.
mwarp_cli_test(edit_soft_reach_out_of_range_names_the_flag RC 2
  ARGS edit ${PROJECT_SOURCE_DIR}/data/walk.bvh ${PROJECT_SOURCE_DIR}/examples/constraints/reach_and_wave.json
       -o ${CMAKE_CURRENT_BINARY_DIR}/soft_reach_bad.bvh --soft-reach 2
  STDERR "^error: --soft-reach: expected a number from 0 to 0.5, found 2\n$")
mwarp_cli_test(solve_soft_reach_out_of_range_names_the_flag RC 2
  ARGS solve ${PROJECT_SOURCE_DIR}/data/walk.bvh --frame 40 --effector right_hand --offset 0,1,0
       --soft-reach -0.1
  STDERR "^error: --soft-reach: expected a number from 0 to 0.5, found -0.1\n$")
mwarp_cli_test(edit_numbers_shortest_writes_the_exact_doubles RC 0
  ARGS edit ${PROJECT_SOURCE_DIR}/data/walk.bvh ${PROJECT_SOURCE_DIR}/examples/constraints/reach_and_wave.json
       -o - --numbers shortest -q
  STDOUT " -8.7215982090318[0-9]* ")
mwarp_cli_test(edit_numbers_input_by_default RC 0
  ARGS edit ${PROJECT_SOURCE_DIR}/data/walk.bvh ${PROJECT_SOURCE_DIR}/examples/constraints/reach_and_wave.json
       -o - -q
  STDOUT " 1.832906 -8.721598 ")
# plot --paths: trajectories of effectors without constraint rows (terrain edits), in order.
mwarp_cli_test(plot_paths_draws_unconstrained_effectors RC 0
  ARGS plot ${PROJECT_SOURCE_DIR}/data/walk.bvh ${PROJECT_SOURCE_DIR}/tests/golden/walk_step_on_box.bvh
       --paths left_foot,root -o -
  STDOUT "no constraint rows.*left_foot \\(lAnkle\\), top view.*left_foot \\(lAnkle\\), side view.*root \\(Hip\\), top view.*root \\(Hip\\), side view")
mwarp_cli_test(plot_paths_unknown_effector RC 2
  ARGS plot ${PROJECT_SOURCE_DIR}/data/walk.bvh ${PROJECT_SOURCE_DIR}/tests/golden/walk_step_on_box.bvh
       --paths hand -o ${CMAKE_CURRENT_BINARY_DIR}/plot_paths_unknown.html
  STDERR "--paths: unknown effector 'hand'; expected left_hand, right_hand, left_foot, right_foot, head and root\n$")
# A library-wide file (height units, seconds) resolved on clips of other units and frame rates.
set(LIBRARY ${PROJECT_SOURCE_DIR}/examples/constraints/library_reach.json)
mwarp_cli_test(check_library_file_on_metres_at_120_fps RC 0
  ARGS check ${PROJECT_SOURCE_DIR}/data/walk_m120.bvh ${LIBRARY}
  STDOUT "library_reach.json: ok: 3 constraints on .*walk_m120.bvh \\(600 frames\\), frames 96..288, effectors: right_hand 1, left_foot 1, head 1\nresolved on .*walk_m120.bvh: lengths in heights, x the figure's height \\(figure height 1.71363 file units\\), axes figure \\(file \\+X = the figure's left, \\+Y = the clip's up axis \\+Y, \\+Z = its forward, at each key's frame\\), frame time 0.008333 s \\(120.005 fps\\)\n  constraints\\[0\\]: right_hand at frame 96 \\(0.8 s\\), k 48, offset 0 0.13709 0, orientation keep\n  constraints\\[1\\]: head at frame 192 \\(1.6 s\\), k 72 \\(0.6 s\\), offset 0 0 0, orientation turned 0 25 0 deg \\(world\\)\n  constraints\\[2\\]: left_foot at frame 288 \\(2.4 s\\), k 48, offset 0 0.0342725 0\n$")
mwarp_cli_test(check_json_prints_the_resolved_file RC 0
  ARGS check ${PROJECT_SOURCE_DIR}/data/walk.bvh ${LIBRARY} --json --k 5
  STDOUT "^{\"version\": 1,\n \"defaults\": {\"k\": 5},\n \"constraints\": \\[\n  {\"frame\":24,\"effector\":\"right_hand\",\"offset\":\\[0.0,13.709[0-9]+,0.0\\],\"orientation\":\"keep\"},\n  {\"frame\":48,\"effector\":\"head\",\"orientation\":{\"rotate_deg\":\\[0.0,25.0,0.0\\],\"frame\":\"world\"},\"k\":18},\n  {\"frame\":72,\"effector\":\"left_foot\",\"offset\":\\[0.0,3.427[0-9]+,0.0\\]}\n \\]}\n$")
foreach(clip cmu_02_01_walk cmu_60_12_salsa_daz_meters bandai1_kick_normal_001)
  mwarp_cli_test(edit_library_file_on_${clip} RC 0
    ARGS edit ${MOCAP}/${clip}.bvh ${LIBRARY} -o ${CMAKE_CURRENT_BINARY_DIR}/library_${clip}.bvh
    STDERR "library_${clip}.bvh: 3 of 3 constraints met, 0 unreachable, worst error [^,]+, [0-9]+ of [0-9]+ frames changed, [0-9.]+ ms\n$")
endforeach()
# Positions relative to another joint, in height units.
mwarp_cli_test(check_relative_to_another_joint RC 0
  ARGS check ${MOCAP}/cmu_02_01_walk.bvh ${DATA}/relative_to_head.json
  STDOUT "\n  constraints\\[0\\]: right_hand at frame 100, k 20, position 1.25635 2.5127 2.5127 from head\n  constraints\\[1\\]: left_hand at frame 200, k 20, position 0 0 2.5127 from chest, orientation keep\n$")
mwarp_cli_test(edit_relative_to_another_joint RC 0
  ARGS edit ${MOCAP}/cmu_02_01_walk.bvh ${DATA}/relative_to_head.json -o ${CMAKE_CURRENT_BINARY_DIR}/relative_to_head.bvh
  STDERR "relative_to_head.bvh: 2 of 2 constraints met")
mwarp_cli_test(check_time_beyond_the_clip RC 3
  ARGS check ${MOCAP}/cmu_02_01_walk.bvh ${DATA}/time_beyond_clip.json
  STDERR "time_beyond_clip.json: error: constraints\\[0\\].time = 3 s is frame 360, outside \\[0, 342\\] \\(the clip has 343 frames, 2.858 s\\)\n$")
mwarp_cli_test(check_frame_out_of_range RC 3
  ARGS check ${MOCAP}/cmu_02_01_walk.bvh ${DATA}/cmu_02_01_frame_out_of_range.json
  STDERR "cmu_02_01_frame_out_of_range.json: error: constraints\\[1\\].frame = 900 is outside \\[0, 342\\]"
  ERRORS 1)
mwarp_cli_test(check_trailing_comma_line_column RC 3
  ARGS check ${MOCAP}/cmu_02_01_walk.bvh ${DATA}/trailing_comma.json
  STDERR "trailing_comma.json:4:3: error: invalid JSON: " ERRORS 1)
mwarp_cli_test(check_skeleton_roles_bad_joint RC 3
  ARGS check ${MOCAP}/cmu_02_01_walk.bvh ${DATA}/bad_role_joint.json
  STDERR "bad_role_joint.json: error: skeleton.roles.right_wrist: the clip has no joint named \"RightWrist\"")
mwarp_cli_test(check_frame_beyond_short_clip RC 3
  ARGS check ${MOCAP}/pybvh_rotation_first_root.bvh ${DATA}/cmu_02_01_ok.json
  STDERR "constraints\\[0\\].frame = 120 is outside \\[0, 3\\]")
mwarp_cli_test(check_roles_needed_by_effector RC 3
  ARGS check ${MOCAP}/pybvh_rotation_first_root.bvh ${DATA}/right_hand_frame1.json
  STDERR "constraints\\[0\\].effector: right_hand needs roles that are not mapped in this clip: right_collar, right_shoulder, right_elbow, right_wrist")
mwarp_cli_test(check_roles_file_completes_the_map RC 0
  ARGS check ${MOCAP}/cmu_02_01_walk.bvh ${DATA}/right_hand_frame1.json
       --roles ${DATA}/roles_chest_spine.json
  STDOUT "ok: 1 constraint on ")
mwarp_cli_test(check_missing_constraints_file RC 5
  ARGS check ${MOCAP}/cmu_02_01_walk.bvh ${DATA}/no_such.json STDERR "no_such.json")

# --- pose (tests/pose/ checks its numbers against an independent FK) ---
mwarp_cli_test(pose_text RC 0 ARGS pose ${MOCAP}/cmu_02_01_walk.bvh --frame 5 --joints Hips,RightHand
  STDOUT "^  joint +x +y +z   q +w +x +y +z   order euler_deg\nframe 5 \\(0.041665 s\\)\n  Hips +[-0-9.e]+ +[-0-9.e]+ +[-0-9.e]+   q [-0-9. ]+   ZYX [-0-9.e ]+\n  RightHand ")
mwarp_cli_test(pose_json RC 0 ARGS pose --json ${MOCAP}/cmu_02_01_walk.bvh --frames 1:2 --effectors
  JSON units=file frames/0/frame=1 frames/1/frame=2 frames/0/joints/0/effector=left_hand
       frames/0/joints/0/joint=LeftHand frames/0/joints/5/effector=root
       frames/0/joints/0/order=ZYX)
mwarp_cli_test(pose_frame_out_of_range RC 2 ARGS pose ${MOCAP}/cmu_02_01_walk.bvh --frame 343
  STDERR "--frame 343: the clip has 343 frames \\(0..342, 2.84[0-9]* s\\)" ERRORS 1)
mwarp_cli_test(pose_time_out_of_range RC 2 ARGS pose ${MOCAP}/cmu_02_01_walk.bvh --time 10
  STDERR "--time 10 \\(frame 1200 at 0.008333 s per frame\\): the clip has 343 frames" ERRORS 1)
mwarp_cli_test(pose_bad_range RC 2 ARGS pose ${MOCAP}/cmu_02_01_walk.bvh --frames 9:3
  STDERR "--frames 9:3: expected A:B, A: or A:B:S, frame numbers with A <= B and a step S >= 1" ERRORS 1)
mwarp_cli_test(pose_open_range RC 0 ARGS pose --json ${MOCAP}/cmu_02_01_walk.bvh --frames 340: --joints Hips
  JSON frames/0/frame=340 frames/2/frame=342)
mwarp_cli_test(pose_stepped_range RC 0 ARGS pose --json ${MOCAP}/cmu_02_01_walk.bvh --frames 10:30:10 --joints Hips
  JSON frames/0/frame=10 frames/1/frame=20 frames/2/frame=30)
mwarp_cli_test(pose_zero_step RC 2 ARGS pose ${MOCAP}/cmu_02_01_walk.bvh --frames 0:9:0
  STDERR "--frames 0:9:0: expected A:B, A: or A:B:S" ERRORS 1)
mwarp_cli_test(pose_range_past_end RC 2 ARGS pose ${MOCAP}/cmu_02_01_walk.bvh --frames 343:
  STDERR "--frames 343:: the clip has 343 frames \\(0..342\\)" ERRORS 1)
mwarp_cli_test(pose_joints_by_role RC 0 ARGS pose --json ${MOCAP}/cmu_02_01_walk.bvh --joints right_wrist,left_foot,Hips
  JSON frames/0/joints/0/role=right_wrist frames/0/joints/0/joint=RightHand
       frames/0/joints/1/effector=left_foot frames/0/joints/1/joint=LeftFoot frames/0/joints/2/joint=Hips)
mwarp_cli_test(pose_joint_did_you_mean RC 2 ARGS pose ${MOCAP}/cmu_02_01_walk.bvh --joints RightHnad
  STDERR "--joints: no joint 'RightHnad' in .*cmu_02_01_walk.bvh \\(did you mean 'RightHand'\\?\\)" ERRORS 1)
mwarp_cli_test(pose_one_selector RC 2 ARGS pose ${MOCAP}/cmu_02_01_walk.bvh --frame 1 --time 0
  STDERR "give at most one of --frame, --frames and --time" ERRORS 1)
mwarp_cli_test(pose_unknown_joint RC 2 ARGS pose ${MOCAP}/cmu_02_01_walk.bvh --joints Hips,Tail
  STDERR "--joints: no joint 'Tail' in .*cmu_02_01_walk.bvh" ERRORS 1)

# --- diff: 0 the same, 1 different (positions, End Sites, orientations, structure), else its own code ---
set(GOLDEN ${PROJECT_SOURCE_DIR}/tests/golden)
mwarp_cli_test(diff_same RC 0 ARGS diff ${GOLDEN}/walk_reach_and_wave.bvh ${GOLDEN}/walk_reach_and_wave.bvh
  STDOUT "^positions: 0 of 150 frames differ, 0 beyond the tolerance 1.71e-07 \\(1e-09 of the height 171.363\\); largest distance 0 \\(0 of the height\\)\nangles: 0 of 150 frames differ, 0 beyond the tolerance 1e-06 degrees; largest angle 0 degrees\nsame within tolerance\n$")
mwarp_cli_test(diff_moved_wrist RC 1 ARGS diff ${PROJECT_SOURCE_DIR}/data/walk.bvh ${GOLDEN}/walk_reach_and_wave.bvh
  STDOUT "^positions: 83 of 150 frames differ, 83 beyond the tolerance .*largest distance 122 \\(0.711 of the height\\)\n  frame 66: rWrist End Site off by 122\n.*angles: 83 of 150 frames differ, 83 beyond the tolerance 1e-06 degrees; largest angle [0-9.]+ degrees\n  frame [0-9]+: [A-Za-z]+ turned by [0-9.]+ degrees\n.*different\n$")
mwarp_cli_test(diff_tolerance RC 0 ARGS diff ${PROJECT_SOURCE_DIR}/data/walk.bvh ${GOLDEN}/walk_reach_and_wave.bvh --tolerance 200 --angle-tolerance 180
  STDOUT "positions: 83 of 150 frames differ, 0 beyond the tolerance 200.*angles: 83 of 150 frames differ, 0 beyond the tolerance 180 degrees")
mwarp_cli_test(diff_position_tolerance_alone_is_not_enough RC 1 ARGS diff ${PROJECT_SOURCE_DIR}/data/walk.bvh ${GOLDEN}/walk_reach_and_wave.bvh --tolerance 200
  STDOUT "positions: 83 of 150 frames differ, 0 beyond the tolerance 200.*angles: 83 of 150 frames differ, 83 beyond.*different\n$")
mwarp_cli_test(diff_structure RC 1 ARGS diff ${PROJECT_SOURCE_DIR}/data/walk.bvh ${MOCAP}/cmu_02_01_walk.bvh
  STDOUT "^structure: joints: 19 against 31\nstructure: joint 0: 'Hip' against 'Hips'\n")
mwarp_cli_test(diff_json RC 1 ARGS diff --json ${PROJECT_SOURCE_DIR}/data/walk.bvh ${GOLDEN}/walk_reach_and_wave.bvh
  JSON frames=150 positions/frames_differing=83 positions/frames_beyond_tolerance=83
       positions/worst_frames/0/frame=66 "positions/worst_frames/0/joint=rWrist End Site"
       angles/frames_beyond_tolerance=83 same=OFF)  # CMake prints a JSON false as OFF
mwarp_cli_test(diff_missing_file RC 5 ARGS diff ${PROJECT_SOURCE_DIR}/data/walk.bvh ${DATA}/no_such.bvh
  STDERR "no_such.bvh" ERRORS 1)
mwarp_cli_test(diff_malformed_clip RC 3 ARGS diff ${PROJECT_SOURCE_DIR}/data/walk.bvh ${DATA}/trailing_comma.json
  ERRORS 1)
mwarp_cli_test(diff_negative_angle_tolerance RC 2 ARGS diff ${DATA}/diff_arm.bvh ${DATA}/diff_arm.bvh --angle-tolerance -1)
# A wrist turned 40 degrees about its own bone moves no joint and no End Site: only its world
# orientation tells (frame 2, RightWrist, 40 degrees).
mwarp_cli_test(diff_wrist_twist_is_different RC 1 ARGS diff ${DATA}/diff_arm.bvh ${DATA}/diff_arm_wrist_twist.bvh
  STDOUT "^positions: 0 of 3 frames differ, 0 beyond .*\nangles: 1 of 3 frames differ, 1 beyond the tolerance 1e-06 degrees; largest angle 40 degrees\n  frame 2: RightWrist turned by 40 degrees\ndifferent\n$")
mwarp_cli_test(diff_wrist_twist_json RC 1 ARGS diff --json ${DATA}/diff_arm.bvh ${DATA}/diff_arm_wrist_twist.bvh
  JSON positions/frames_differing=0 angles/frames_beyond_tolerance=1 angles/worst_frames/0/frame=2
       angles/worst_frames/0/joint=RightWrist same=OFF)
mwarp_cli_test(diff_wrist_twist_within_angle_tolerance RC 0 ARGS diff ${DATA}/diff_arm.bvh ${DATA}/diff_arm_wrist_twist.bvh --angle-tolerance 40.001
  STDOUT "same within tolerance\n$")
# A head nodded 30 degrees moves only its End Site (20 units from the joint: 2 x 20 x sin 15 = 10.4).
mwarp_cli_test(diff_head_end_site_is_different RC 1 ARGS diff ${DATA}/diff_arm.bvh ${DATA}/diff_arm_head_nod.bvh
  STDOUT "^positions: 1 of 3 frames differ, 1 beyond .*largest distance 10.4 .*\n  frame 2: Head End Site off by 10.4\nangles: 1 of 3 frames differ, 1 beyond .*largest angle 30 degrees\n  frame 2: Head turned by 30 degrees\ndifferent\n$")
mwarp_cli_test(diff_channels RC 1 ARGS diff --channels ${DATA}/diff_arm.bvh ${DATA}/diff_arm_head_nod.bvh
  STDOUT "rotation channels: 1 of 3 frames differ, 1 beyond the tolerance 1e-06 degrees; largest difference 30 degrees\n  frame 2: Head Xrotation off by 30 degrees\nposition channels: 0 of 3 frames differ, 0 beyond .*\ndifferent\n$")

# --- solve prints only channels that really changed ---
mwarp_cli_test(solve_zero_offset_changes_nothing RC 0
  ARGS solve -q ${MOCAP}/cmu_02_01_walk.bvh --frame 120 --effector right_hand --offset 0 0 0
  STDOUT "\"changed_channels\": {}\n}\n$")
mwarp_cli_test(solve_lists_changed_channels RC 0
  ARGS solve -q ${MOCAP}/cmu_02_01_walk.bvh --frame 120 --effector right_hand --offset 0,3,0
  STDOUT "\"changed_channels\": {\n    \"RightArm\": {")

# --- contacts (src/contacts; the detection itself: tests/contacts) ---
mwarp_cli_test(contacts_json RC 0 ARGS contacts --json ${PROJECT_SOURCE_DIR}/data/walk_planted.bvh
  STDOUT "\"ground\": \\{.*\"model\": \"plane\",.*\"up_axis\": \"\\+Y\".*\"contacts\": \\[.*\"effector\": \"left_foot\",.*\"start\": 0,.*\"end\": 20,")
mwarp_cli_test(contacts_csv RC 0 ARGS contacts --csv ${PROJECT_SOURCE_DIR}/data/walk_planted.bvh
  STDOUT "^effector,joint,start,end,calm_frame,x,y,z,qw,qx,qy,qz,ground_height,height_above_ground\nleft_foot,\"lAnkle\",0,20,")
mwarp_cli_test(contacts_text_toes RC 0 ARGS contacts ${MOCAP}/cmu_02_01_walk.bvh
  STDOUT "contacts; ground: plane at .* along \\+Y.*left_toe")
mwarp_cli_test(contacts_bad_threshold_is_usage_error RC 2
  ARGS contacts --speed-share 0 ${PROJECT_SOURCE_DIR}/data/walk_planted.bvh STDERR "--speed-share: expected a number > 0 and at most 1000, found 0")
mwarp_cli_test(contacts_unmapped_ankles_is_bad_input RC 3
  ARGS contacts ${MOCAP}/pybvh_full_precision_frame_time.bvh STDERR "the ankles are not mapped")
mwarp_cli_test(terrain_output_over_clip_is_usage_error RC 2
  ARGS terrain ${PROJECT_SOURCE_DIR}/data/walk_planted.bvh --terrain ${DATA}/terrain_bad_angle.json
       -o ${PROJECT_SOURCE_DIR}/data/walk_planted.bvh
  STDERR "-o would overwrite the input")
mwarp_cli_test(terrain_without_terrain_is_usage_error RC 2
  ARGS terrain ${PROJECT_SOURCE_DIR}/data/walk_planted.bvh -o x.bvh STDERR "--terrain is required")
mwarp_cli_test(check_names_track_keys_and_holds RC 0
  ARGS check ${PROJECT_SOURCE_DIR}/data/walk_planted.bvh ${DATA}/hold_track.json
  STDOUT "constraints\\[0\\] \\(frame 3\\): left_foot at frame 3, k 20, hold \\(its captured position\\)\n  constraints\\[0\\] \\(frame 4\\): left_foot at frame 4.*constraints\\[1\\]: right_hand at frame 9, k 20, hold")

# --- "Frames:": a wrong count is a warning on input and the right one on output ---
mwarp_cli_test(edit_output_counts_frame_lines RC 0
  ARGS edit ${MOCAP}/assimp_boxing_toes.bvh ${DATA}/right_hand_frame1.json -o -
  STDOUT "\nFrames: +3070\r?\nFrame Time:"
  STDERR "assimp_boxing_toes.bvh: warning: 'Frames:' declares 3069 frames, but 3070 frame lines follow; all 3070 are kept \\(an output says 'Frames: 3070'\\)")

# --- check --json resolves holds and relative_to: edit gives the same bytes with either file ---
foreach(case "hold_track|${PROJECT_SOURCE_DIR}/data/walk_planted.bvh"
             "relative_to_head|${MOCAP}/cmu_02_01_walk.bvh")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 clip)
  add_test(NAME cli.check_json_resolves_${name}
           COMMAND ${CMAKE_COMMAND} -DMWARP=$<TARGET_FILE:mwarp> -DCLIP=${clip}
                   -DCONSTRAINTS=${DATA}/${name}.json
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/check_resolved/${name}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_resolved.cmake)
  set_tests_properties(cli.check_json_resolves_${name} PROPERTIES TIMEOUT 60)
endforeach()

# --- an edit's error in another file names the clip too (one of many edits run at once) ---
mwarp_cli_test(edit_error_names_the_clip RC 3
  ARGS edit ${MOCAP}/cmu_02_01_walk.bvh ${DATA}/time_beyond_clip.json -o ${CMAKE_CURRENT_BINARY_DIR}/never.bvh
  STDERR "^[^\n]*time_beyond_clip.json: error: constraints\\[0\\].time = 3 s is frame 360, outside \\[0, 342\\] \\(the clip has 343 frames, 2.858 s\\) \\(clip .*cmu_02_01_walk.bvh\\)\n$")
mwarp_cli_test(edit_error_in_the_clip_names_it_once RC 3
  ARGS edit ${DATA}/trailing_comma.json ${DATA}/right_hand_frame1.json -o ${CMAKE_CURRENT_BINARY_DIR}/never.bvh
  ERRORS 1)

# --- info: how Blender, Assimp and three.js read the clip's position channels ---
mwarp_cli_test(info_client_readings_same RC 0 ARGS info ${MOCAP}/cmu_02_01_walk.bvh
  STDOUT "position channels in other clients \\(they differ on OFFSET plus position channels\\):\n  root: OFFSETs zero on the position channels' axes: every client reads the same\n  others: no position channels: every client reads the same\n")
mwarp_cli_test(info_client_readings_differ_and_agree RC 0 ARGS info ${MOCAP}/bvhtoolbox_walk01_root_offset.bvh
  STDOUT "\n  root: Blender replace, Assimp replace, three.js add; mwarp replace \\(Hips has OFFSET 0 103.511 0\\)\n"
  STDERR "^$")
# MakeHuman's T-pose: zero position channels under non-zero OFFSETs, which mwarp adds (replacing
# would collapse the rig) and Blender replaces: said, as a warning.
mwarp_cli_test(info_warns_when_blender_reads_otherwise RC 0 ARGS info ${MOCAP}/makehuman_tpose_zup.bvh
  STDOUT "\n  others: Blender replace, Assimp replace, three.js add; mwarp add "
  STDERR "makehuman_tpose_zup.bvh: warning: mwarp reads the others position channels as add, Blender \\(and Assimp\\) as replace: joint positions differ from Blender's import by the OFFSET of [^ ]+ \\(--position-channels replace reads them as Blender does\\)\n")
mwarp_cli_test(info_forced_reading_does_not_warn RC 0 ARGS info ${MOCAP}/makehuman_tpose_zup.bvh --position-channels add
  STDERR "^$")
mwarp_cli_test(info_json_client_readings RC 0 ARGS info --json ${MOCAP}/makehuman_tpose_zup.bvh
  JSON client_readings/others/blender=replace client_readings/others/threejs=add
       client_readings/others/mwarp=add client_readings/others/readings_differ=ON)
