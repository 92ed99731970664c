mwarp_test(ik_test
  SOURCES two_bone_test.cc swivel_test.cc swivel_model_test.cc limits_test.cc arm_test.cc
          reference_test.cc
          leg_test.cc head_test.cc
  DEPS mwarp::ik mwarp::bvh)
