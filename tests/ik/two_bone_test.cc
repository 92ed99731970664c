// The generic two-bone core on synthetic chains: FK(IK(goal)) == goal, reach, degenerate cases.
#include "ik/two_bone.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/tolerances.h"

namespace mwarp::ik {
namespace {

Mat3 RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  // Drawn in sequence, z first (the order g++ evaluated the constructor's arguments in): arguments
  // are unsequenced, and clang, which goes left to right, drew other chains.
  const double z = n(rng), y = n(rng), x = n(rng), w = n(rng);
  Quat q(w, x, y, z);
  return q.normalized().toRotationMatrix();
}

Vec3 RandomVec(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

// FK of the solution, computed independently from the chain's definition.
Vec3 EndOf(const TwoBoneChain& c, const TwoBoneSolution& s) {
  const Mat3 root_R_mid = c.root_R_mid * s.mid_R_bend;
  return c.p_world_root + s.world_R_root * (c.root_p_mid + root_R_mid * c.mid_p_end);
}

TwoBoneChain RandomChain(std::mt19937& rng) {
  TwoBoneChain c;
  c.p_world_root = RandomVec(rng, 2.0);
  c.world_R_root = RandomRotation(rng);
  c.root_p_mid = RandomVec(rng, 1.0) + Vec3(0.5, 0, 0);
  c.root_R_mid = RandomRotation(rng);
  c.mid_p_end = RandomVec(rng, 1.0) + Vec3(0, 0.5, 0);
  return c;
}

TEST(TwoBone, RandomGoalsInReachAreMetExactly) {
  const unsigned seed = 12345;
  std::mt19937 rng(seed);
  for (int i = 0; i < 2000; ++i) {
    const TwoBoneChain c = RandomChain(rng);
    const double lu = c.root_p_mid.norm();
    const double ll = c.mid_p_end.norm();
    std::uniform_real_distribution<double> ud(std::abs(lu - ll) + 1e-3, lu + ll - 1e-3);
    const Vec3 dir = RandomVec(rng, 1.0).normalized();
    const Vec3 goal = c.p_world_root + ud(rng) * dir;
    const Vec3 pole = RandomVec(rng, 1.0);
    const TwoBoneSolution s = SolveTwoBone(c, goal, pole, 0.0);
    ASSERT_TRUE(s.in_reach) << "seed " << seed << " i " << i;
    EXPECT_LT((EndOf(c, s) - goal).norm(), testing::kGeometry) << "seed " << seed << " i " << i;
    EXPECT_LT((s.p_world_end - goal).norm(), testing::kGeometry);
    // Bone lengths kept, rotation orthonormal, elbow on the pole's side of the axis.
    EXPECT_NEAR((s.p_world_mid - c.p_world_root).norm(), lu, testing::kGeometry);
    EXPECT_NEAR((s.world_R_root.transpose() * s.world_R_root - Mat3::Identity()).norm(), 0,
                testing::kGeometry);
    EXPECT_NEAR(s.world_R_root.determinant(), 1.0, testing::kGeometry);
    const Vec3 u = (goal - c.p_world_root).normalized();
    const Vec3 pole_perp = (pole - pole.dot(u) * u).normalized();
    const Vec3 mid_perp =
        s.p_world_mid - c.p_world_root - (s.p_world_mid - c.p_world_root).dot(u) * u;
    EXPECT_GT(mid_perp.dot(pole_perp), 0.0) << "elbow opposite the pole, i " << i;
    EXPECT_LT((mid_perp.normalized() - pole_perp).norm(), 1e-8);
  }
}

TEST(TwoBone, CapturedGoalAndPoleChangeNothing) {
  std::mt19937 rng(7);
  for (int i = 0; i < 500; ++i) {
    const TwoBoneChain c = RandomChain(rng);
    const Vec3 end = c.p_world_root + c.world_R_root * (c.root_p_mid + c.root_R_mid * c.mid_p_end);
    const TwoBoneSolution s = SolveTwoBone(c, end, CapturedPole(c), 0.0);
    EXPECT_LT((s.world_R_root - c.world_R_root).norm(), testing::kGeometry) << i;
    EXPECT_LT((s.mid_R_bend - Mat3::Identity()).norm(), testing::kGeometry) << i;
  }
}

TEST(TwoBone, TargetBeyondReachStraightensChain) {
  std::mt19937 rng(3);
  const TwoBoneChain c = RandomChain(rng);
  const double lu = c.root_p_mid.norm();
  const double ll = c.mid_p_end.norm();
  const Vec3 dir = Vec3(1, 2, 3).normalized();
  const Vec3 goal = c.p_world_root + 3.0 * (lu + ll) * dir;
  const TwoBoneSolution s = SolveTwoBone(c, goal, Vec3::UnitY(), 0.0);
  EXPECT_FALSE(s.in_reach);
  EXPECT_NEAR(s.interior_angle, kPi, 1e-12);
  EXPECT_LT((EndOf(c, s) - (c.p_world_root + (lu + ll) * dir)).norm(), testing::kGeometry);
}

TEST(TwoBone, TargetTooCloseStopsAtMinimumInterior) {
  std::mt19937 rng(4);
  const TwoBoneChain c = RandomChain(rng);
  const double lu = c.root_p_mid.norm();
  const double ll = c.mid_p_end.norm();
  const double min_interior = 30.25 * kDegToRad;
  const Vec3 goal = c.p_world_root + 1e-3 * Vec3(0, 0, 1);
  const TwoBoneSolution s = SolveTwoBone(c, goal, Vec3::UnitX(), min_interior);
  EXPECT_FALSE(s.in_reach);
  EXPECT_NEAR(s.interior_angle, min_interior, 1e-12);
  const double d_min = std::sqrt(lu * lu + ll * ll - 2 * lu * ll * std::cos(min_interior));
  EXPECT_NEAR((EndOf(c, s) - c.p_world_root).norm(), d_min, testing::kGeometry);
}

TEST(TwoBone, GoalOnTheRootGivesFiniteOutput) {
  std::mt19937 rng(5);
  const TwoBoneChain c = RandomChain(rng);
  const TwoBoneSolution s = SolveTwoBone(c, c.p_world_root, Vec3::UnitX(), 0.0);
  EXPECT_TRUE(s.world_R_root.allFinite());
  EXPECT_TRUE(s.mid_R_bend.allFinite());
  EXPECT_TRUE(s.p_world_end.allFinite());
  // Equal bones can fold onto the root exactly; unequal ones cannot.
  EXPECT_EQ(s.in_reach, std::abs(c.root_p_mid.norm() - c.mid_p_end.norm()) < 1e-12);
}

TEST(TwoBone, StraightCapturedLimbBendsTowardsThePole) {
  TwoBoneChain c;
  c.root_p_mid = Vec3(1, 0, 0);
  c.mid_p_end = Vec3(1, 0, 0);  // collinear with the upper bone
  const Vec3 goal(1.2, 0.3, 0.1);
  const Vec3 pole(0, 0, -1);
  const TwoBoneSolution s = SolveTwoBone(c, goal, pole, 0.0);
  ASSERT_TRUE(s.in_reach);
  EXPECT_LT((EndOf(c, s) - goal).norm(), testing::kGeometry);
  const Vec3 u = goal.normalized();
  const Vec3 mid_perp = s.p_world_mid - s.p_world_mid.dot(u) * u;
  EXPECT_GT(mid_perp.dot(pole), 0.0);
  // Hinge perpendicular to the upper bone, i.e. a pure bend.
  EXPECT_NEAR(s.hinge_root.dot(c.root_p_mid.normalized()), 0.0, testing::kGeometry);
}

TEST(TwoBone, PoleAlongTheAxisStillSolves) {
  std::mt19937 rng(6);
  const TwoBoneChain c = RandomChain(rng);
  const double lu = c.root_p_mid.norm();
  const double ll = c.mid_p_end.norm();
  const Vec3 dir(0, 1, 0);
  const Vec3 goal = c.p_world_root + 0.5 * (lu + ll + std::abs(lu - ll)) * dir;
  const TwoBoneSolution s = SolveTwoBone(c, goal, dir, 0.0);  // pole collinear with the axis
  EXPECT_LT((EndOf(c, s) - goal).norm(), testing::kGeometry);
}

}  // namespace
}  // namespace mwarp::ik
