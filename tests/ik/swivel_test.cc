// Table 1, the swivel frame, the hand roll beta and the carried pole (swivel.h).
#include "ik/swivel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/tolerances.h"

namespace mwarp::ik {
namespace {

// A chest facing +Z with up +Y; the figure's right is fwd x up = -X (right-handed world, as in
// every shared Y-up clip), so the right arm's forward-lateral reference is (-1, 0, 1) / sqrt 2.
SwivelBasis RightBasis() { return SwivelBasis{Vec3::UnitY(), Vec3(-1, 0, 1).normalized(), 1.0}; }
SwivelBasis LeftBasis() { return SwivelBasis{Vec3::UnitY(), Vec3(1, 0, 1).normalized(), -1.0}; }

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

TEST(Swivel, ZeroIsTheLowestPointForHorizontalArmsAndPositiveLiftsOutwards) {
  for (const Vec3& axis : {Vec3(0, 0, 1), Vec3(-1, 0, 0), Vec3(-1, 0, 1).normalized(),
                           Vec3(-0.3, 0, 1).normalized()}) {
    const SwivelFrame f = MakeSwivelFrame(axis, RightBasis());
    EXPECT_NEAR(f.zero.dot(-Vec3::UnitY()), 1.0, testing::kGeometry) << axis.transpose();
    EXPECT_NEAR(f.quarter.dot(axis), 0.0, testing::kGeometry);
    EXPECT_NEAR(f.quarter.norm(), 1.0, testing::kGeometry);
  }
  // Arm reaching forward: +90 deg points outwards (the figure's right is -X).
  EXPECT_LT(MakeSwivelFrame(Vec3::UnitZ(), RightBasis()).quarter.x(), 0.0);
  // Also for an arm in the vertical plane through the reference (lowered 60 degrees).
  const Vec3 lowered = (Vec3(-1, 0, 1).normalized() - std::sqrt(3.0) * Vec3::UnitY()).normalized();
  const SwivelFrame f = MakeSwivelFrame(lowered, RightBasis());
  const Vec3 down_perp = (-Vec3::UnitY() + Vec3::UnitY().dot(lowered) * lowered).normalized();
  EXPECT_NEAR(f.zero.dot(down_perp), 1.0, testing::kGeometry);
  EXPECT_NEAR(SwivelAngle(f, SwivelDirection(f, 1.1)), 1.1, testing::kGeometry);
}

TEST(Swivel, LeftIsTheMirrorImageOfRight) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
    const Vec3 axis_l(-axis.x(), axis.y(), axis.z());
    const SwivelFrame r = MakeSwivelFrame(axis, RightBasis());
    const SwivelFrame l = MakeSwivelFrame(axis_l, LeftBasis());
    EXPECT_NEAR(l.zero.x(), -r.zero.x(), 1e-9);
    EXPECT_NEAR(l.zero.y(), r.zero.y(), 1e-9);
    EXPECT_NEAR(l.quarter.x(), -r.quarter.x(), 1e-9);
    EXPECT_NEAR(l.quarter.y(), r.quarter.y(), 1e-9);
  }
}

// The frame is continuous in the axis everywhere but opposite the reference: near a hanging
// arm (the old projection of -up was undefined there) a 0.1 degree move of the axis turns the
// frame by about that much, never by tens of degrees.
TEST(Swivel, FrameIsContinuousNearAHangingArm) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  const double step = 0.1 * kDegToRad;
  for (int i = 0; i < 2000; ++i) {
    // Axes within 5 degrees of straight down.
    Vec3 axis = (-Vec3::UnitY() + 0.08 * Vec3(n(rng), 0.0, n(rng))).normalized();
    const Vec3 dir = Vec3(n(rng), n(rng), n(rng)).normalized();
    const Vec3 moved = (axis + step * (dir - dir.dot(axis) * axis)).normalized();
    const SwivelFrame a = MakeSwivelFrame(axis, RightBasis());
    const SwivelFrame b = MakeSwivelFrame(moved, RightBasis());
    EXPECT_LT(std::acos(std::clamp(a.zero.dot(b.zero), -1.0, 1.0)), 3.0 * step) << i;
  }
}

TEST(Swivel, HandRollZeroIsPalmDownAndGrowsAsTheThumbTurnsUp) {
  const Vec3 up = Vec3::UnitY();
  const Vec3 fwd = Vec3::UnitZ();
  const Vec3 right = fwd.cross(up);  // -X
  const Vec3 h = fwd;                // hand pointing forward
  // Right hand palm down: thumb medial (towards the left = -right).
  EXPECT_NEAR(HandRoll(h, -right, RightBasis()), 0.0, testing::kGeometry);
  // Thumb turned up by 30 degrees (supination): beta = 30.
  const Vec3 s = Eigen::AngleAxisd(30 * kDegToRad, h) * -right;
  EXPECT_GT(s.y(), 0.0);
  EXPECT_NEAR(HandRoll(h, s, RightBasis()) * kRadToDeg, 30.0, 1e-9);
  // Thumb straight up (a handshake) is 90; palm up 180.
  EXPECT_NEAR(HandRoll(h, up, RightBasis()) * kRadToDeg, 90.0, 1e-9);
  EXPECT_NEAR(HandRoll(h, right, RightBasis()) * kRadToDeg, 180.0, 1e-9);
  // The mirrored left hand gives the same beta.
  const Vec3 s_left(-s.x(), s.y(), s.z());
  EXPECT_NEAR(HandRoll(h, s_left, LeftBasis()) * kRadToDeg, 30.0, 1e-9);
}

// beta is continuous for a hanging hand too (the old neutral axis, up x h, vanished there).
TEST(Swivel, HandRollIsContinuousForAHangingHand) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 h = (-Vec3::UnitY() + 0.05 * Vec3(n(rng), 0.0, n(rng))).normalized();
    Vec3 s = Vec3(n(rng), n(rng), n(rng));
    s = (s - s.dot(h) * h).normalized();
    const Mat3 nudge = Eigen::AngleAxisd(0.1 * kDegToRad, Vec3(n(rng), n(rng), n(rng)).normalized())
                           .toRotationMatrix();
    const double a = HandRoll(h, s, RightBasis());
    const double b = HandRoll(nudge * h, nudge * s, RightBasis());
    EXPECT_LT(std::abs(std::remainder(a - b, 2 * kPi)) * kRadToDeg, 0.5) << i;
  }
}

TEST(Swivel, CarryPoleKeepsAPerpendicularAndIsTheIdentityForAnUnmovedAxis) {
  std::mt19937 rng(6);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const Vec3 from = Vec3(n(rng), n(rng), n(rng)).normalized();
    const Vec3 to = Vec3(n(rng), n(rng), n(rng)).normalized();
    Vec3 v = Vec3(n(rng), n(rng), n(rng));
    v = (v - v.dot(from) * from).normalized();
    const Vec3 c = CarryPole(from, to, v);
    if (from.dot(to) < -0.999) continue;
    EXPECT_NEAR(c.norm(), 1.0, 1e-12);
    EXPECT_NEAR(c.dot(to), 0.0, 1e-12);
    EXPECT_LT((CarryPole(from, from, v) - v).norm(), 1e-14);
    // The least rotation: the carried vector keeps its angle to the rotation's axis.
    const Vec3 k = from.cross(to).normalized();
    EXPECT_NEAR(c.dot(k), v.dot(k), 1e-12);
  }
}

}  // namespace
}  // namespace mwarp::ik
