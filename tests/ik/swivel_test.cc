// Table 1, the swivel frame and the hand roll beta.
#include "ik/swivel.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ik_tolerances.h"

namespace mwarp::ik {
namespace {

TEST(Swivel, TableMatchesThePaperAtItsKnots) {
  const double beta[] = {0, 45, 90, 135, 180, 225, 270, 315};
  const double phi[] = {25, 35, 42, 53, 65, 76, 86, 115};
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(TablePhi(beta[i] * kDegToRad) * kRadToDeg, phi[i], 1e-12) << beta[i];
  }
  // Linear in between; periodic; 315..360 closes back to 25.
  EXPECT_NEAR(TablePhi(22.5 * kDegToRad) * kRadToDeg, 30.0, 1e-12);
  EXPECT_NEAR(TablePhi(337.5 * kDegToRad) * kRadToDeg, 70.0, 1e-12);
  EXPECT_NEAR(TablePhi(360.0 * kDegToRad) * kRadToDeg, 25.0, 1e-9);
  EXPECT_NEAR(TablePhi(-45.0 * kDegToRad) * kRadToDeg, 115.0, 1e-9);
}

TEST(Swivel, FrameIsOrthonormalAndMirrored) {
  const Vec3 up = Vec3::UnitY();
  const Vec3 fwd = Vec3::UnitZ();                      // right = fwd x up = -X
  const Vec3 axis = Vec3(-0.2, -0.3, 1).normalized();  // right arm reaching forward
  const SwivelFrame r = MakeSwivelFrame(axis, up, fwd, 1.0);
  EXPECT_NEAR(r.zero.norm(), 1.0, test::kGeometry);
  EXPECT_NEAR(r.zero.dot(axis), 0.0, test::kGeometry);
  EXPECT_NEAR(r.quarter.dot(r.zero), 0.0, test::kGeometry);
  EXPECT_LT(r.zero.y(), 0.0);     // phi = 0 is the lowest point
  EXPECT_LT(r.quarter.x(), 0.0);  // +90 deg is outwards: the figure's right is -X
  // Mirror the arm through the sagittal plane (x -> -x): the frame mirrors with it.
  const Vec3 axis_l(-axis.x(), axis.y(), axis.z());
  const SwivelFrame l = MakeSwivelFrame(axis_l, up, fwd, -1.0);
  EXPECT_NEAR(l.zero.x(), -r.zero.x(), test::kGeometry);
  EXPECT_NEAR(l.quarter.x(), -r.quarter.x(), test::kGeometry);
  EXPECT_NEAR(l.quarter.y(), r.quarter.y(), test::kGeometry);
  EXPECT_NEAR(SwivelAngle(r, SwivelDirection(r, 1.1)), 1.1, test::kGeometry);
  // Axis along up: falls back to "behind" (-forward), still finite.
  const SwivelFrame v = MakeSwivelFrame(-up, up, fwd, 1.0);
  EXPECT_NEAR(v.zero.dot(-fwd), 1.0, test::kGeometry);
}

TEST(Swivel, HandRollIsZeroForTheNeutralHandAndGrowsWithPronation) {
  const Vec3 up = Vec3::UnitY();
  const Vec3 fwd = Vec3::UnitZ();
  const Vec3 right = fwd.cross(up);
  const Vec3 h = fwd;  // hand pointing forward
  // Right hand palm down: thumb medial (towards the left = -right).
  EXPECT_NEAR(HandRoll(h, -right, up, fwd, 1.0), 0.0, test::kGeometry);
  // Thumb turned down by 30 degrees: beta = 30.
  const Vec3 s = Eigen::AngleAxisd(-30 * kDegToRad, h) * -right;
  EXPECT_LT(s.y(), 0.0);
  EXPECT_NEAR(HandRoll(h, s, up, fwd, 1.0) * kRadToDeg, 30.0, 1e-9);
  // The mirrored left hand gives the same beta.
  const Vec3 s_left(-s.x(), s.y(), s.z());
  EXPECT_NEAR(HandRoll(h, s_left, up, fwd, -1.0) * kRadToDeg, 30.0, 1e-9);
  // Hand pointing straight up: finite.
  EXPECT_TRUE(std::isfinite(HandRoll(up, fwd, up, fwd, 1.0)));
}

}  // namespace
}  // namespace mwarp::ik
