# `mwarp retarget` (src / retarget), measured by an FK of its own(retarget_support.h) : the issue's
#ground truth on the cmu_05_20 pair, and every shared human clip onto other rigs.
mwarp_test(retarget_ground_truth_test SOURCES ground_truth_test.cc DEPS mwarp::retarget mwarp::bvh
               nlohmann_json::nlohmann_json mwarp::skeleton mwarp::figure)
    mwarp_test(retarget_rigs_test SOURCES rigs_test.cc DEPS mwarp::retarget mwarp::contacts
                   mwarp::ik mwarp::bvh mwarp::skeleton mwarp::figure nlohmann_json::nlohmann_json)
mwarp_test(retarget_report_test SOURCES report_test.cc DEPS mwarp::retarget mwarp::bvh
               nlohmann_json::nlohmann_json mwarp::skeleton mwarp::figure)
# Retarget jobs in `mwarp batch` through the binary (batch_test.sh: one case each).
foreach(case manifest folder errors)
  add_test(NAME retarget.batch.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_test.sh $<TARGET_FILE:mwarp>
                   ${MWARP_SHARED_DIR}/mocap ${CMAKE_CURRENT_BINARY_DIR}/batch_${case} ${case})
  set_tests_properties(retarget.batch.${case} PROPERTIES TIMEOUT 120)
endforeach()
