# plot/plot.h: unit tests against the golden edits (plot_test.cc); the pages through the binary
# against committed goldens and edit --plot against plot of its outputs (plot_cli.cmake). The
# headless-browser checks are tests/infra/plot_selftest.sh (tests/infra/run.sh plot).
mwarp_test(plot_test SOURCES plot_test.cc DEPS mwarp::plot mwarp::io)
target_link_libraries(plot_test PRIVATE mwarp::edit mwarp::constraints mwarp::figure mwarp::skeleton
                                        mwarp::bvh nlohmann_json::nlohmann_json)

set(shared ${MWARP_SHARED_DIR}/mocap)
function(plot_cli name case)
  add_test(NAME plot_cli.${name}
           COMMAND ${CMAKE_COMMAND} -DMWARP=$<TARGET_FILE:mwarp> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/plot_cli/${name} -DCASE=${case} ${ARGN}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/plot_cli.cmake)
endfunction()
file(GLOB example_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/constraints/*.json)
foreach(example ${example_files})
  get_filename_component(name ${example} NAME_WE)
  plot_cli(golden.${name} golden -DNAME=${name})
endforeach()
plot_cli(edit_plot_is_plot_of_its_outputs edit_plot_is_plot_of_its_outputs)
plot_cli(terrain_plot_is_plot_of_its_report terrain_plot_is_plot_of_its_report)
plot_cli(constraints_without_report constraints_without_report)
plot_cli(batch_overview batch_overview)
plot_cli(unmet_rows_and_strict unmet_rows_and_strict -DCLIP=${shared}/cmu_01_01_jumps.bvh)
plot_cli(bad_inputs bad_inputs -DCLIP=${shared}/cmu_02_01_walk.bvh)
# Rigs of several conventions: CMU (Y up), Bandai Namco, MakeHuman (Z up), Mixamo, Daz in metres.
foreach(clip cmu_02_01_walk bandai2_wave_right_hand_normal_001 makehuman_face_poseunits_zup
             mixamorig_test_freebvh cmu_60_12_salsa_daz_meters)
  plot_cli(shared_clip.${clip} shared_clip -DCLIP=${shared}/${clip}.bvh)
endforeach()
