// The solver's fast Euler output equals core's nearest-branch decomposition.
#include "ik/euler_fast.h"

#include <gtest/gtest.h>

#include <random>

namespace mwarp::ik {
namespace {

TEST(EulerFast, AgreesWithMatrixToEulerNearestOnEveryOrder) {
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> ref(-7.0, 7.0);
  const char* orders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  for (const char* name : orders) {
    const EulerOrder order = *EulerOrder::FromString(name);
    for (int t = 0; t < 5000; ++t) {
      const Mat3 r = Quat(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
      const Vec3 reference(ref(rng), ref(rng), ref(rng));
      const Vec3 fast = internal::FastEulerNearest(order, r, reference);
      const Vec3 core = MatrixToEulerNearest(order, r, reference);
      // Both are exact decompositions of r; away from gimbal lock the branch choice is the
      // same, so the angles agree to rounding of atan2 (~1e-15 rad).
      ASSERT_LT((fast - core).norm(), 1e-9) << name << " t " << t;
      ASSERT_LT((EulerToMatrix(order, fast) - r).norm(), 1e-12) << name;
    }
    // Near and at gimbal lock (middle angle +-90 deg) the fallback keeps it exact.
    for (double a1 : {kPi / 2, -kPi / 2, kPi / 2 - 1e-8}) {
      const Mat3 r = EulerToMatrix(order, Vec3(0.3, a1, -0.2));
      const Vec3 fast = internal::FastEulerNearest(order, r, Vec3(0.3, a1, -0.2));
      ASSERT_LT((EulerToMatrix(order, fast) - r).norm(), 1e-9) << name;
    }
  }
}

}  // namespace
}  // namespace mwarp::ik
