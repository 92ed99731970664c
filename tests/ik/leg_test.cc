// Issue 5: the analytic leg solver on every human clip of ../shared/mocap (round trips from other
// frames' poses, beyond reach, too close, limits, no Euler flip on the captured goal) and the root
// adjustment that brings leg goals into reach.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "arm_support.h"
#include "clips.h"
#include "ik/ik.h"
#include "ik_tolerances.h"
#include "io/io.h"

namespace mwarp::ik {
namespace {

using test::HumanClips;

constexpr std::array<Side, 2> kSides = {Side::kLeft, Side::kRight};

struct LegFk {
  Vec3 p[3];
  Mat3 r[3];
  Mat3 hips;
};

LegFk Fk(const skeleton::Skeleton& s, const LegSolver& solver, std::span<const double> frame) {
  skeleton::Pose pose;
  skeleton::ComputePose(s, frame, &pose);
  LegFk c;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto j = static_cast<std::size_t>(solver.chain()[k]);
    c.p[k] = pose.p_world[j];
    c.r[k] = pose.world_R_joint[j];
  }
  c.hips = pose.world_R_joint[static_cast<std::size_t>(solver.hips_joint())];
  return c;
}

// Every leg limit, widened by the captured value (ik.h), checked on an independent FK.
std::string LegLimitViolations(const skeleton::Skeleton& s, const LegSolver& solver,
                               std::span<const double> captured, std::span<const double> output) {
  const JointLimits& l = solver.limits();
  const LegFk a = Fk(s, solver, captured);
  const LegFk b = Fk(s, solver, output);
  std::ostringstream out;
  auto knee = [](const LegFk& c) { return test::Angle(c.p[0] - c.p[1], c.p[2] - c.p[1]); };
  if (knee(b) < std::min(l.knee_interior_min, knee(a)) - test::kLimitRad) {
    out << "knee " << knee(b) << "; ";
  }
  auto cone = [&](const LegFk& c) {
    return test::Angle(c.hips.transpose() * (c.p[1] - c.p[0]),
                       solver.AnatomicalToPelvis(l.hip.axis));
  };
  if (cone(b) > std::max(l.hip.swing_max, cone(a)) + test::kLimitRad) out << "hip cone; ";
  auto ankle = [&](const LegFk& c) {
    return test::Angle(c.r[2] * solver.foot_axis(), c.p[2] - c.p[1]);
  };
  if (ankle(b) < std::min(l.ankle_min, ankle(a)) - test::kLimitRad ||
      ankle(b) > std::max(l.ankle_max, ankle(a)) + test::kLimitRad) {
    out << "ankle " << ankle(b) << "; ";
  }
  auto twist = [&](const LegFk& c) { return solver.HipTwistOf(c.hips.transpose() * c.r[0]); };
  if (twist(b) < std::min(l.hip_twist_min, twist(a)) - test::kLimitRad ||
      twist(b) > std::max(l.hip_twist_max, twist(a)) + test::kLimitRad) {
    out << "hip twist " << twist(b) << "; ";
  }
  return out.str();
}

bool HasLegs(const test::LoadedClip& c) {
  using roles::Role;
  for (Role r : {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle, Role::kRightHip,
                 Role::kRightKnee, Role::kRightAnkle}) {
    if (c.roles[r] < 0) return false;
  }
  return true;
}

TEST(LegClips, EveryHumanClipHasLegs) {
  ASSERT_EQ(HumanClips().size(), test::kExpectedHumanClips);
  for (const auto& c : HumanClips()) EXPECT_TRUE(HasLegs(c)) << c.name;
}

// Round trip: frame j's foot relative to its pelvis, carried onto frame i's pelvis, is the goal.
TEST(LegClips, RoundTripBetweenFramesMeetsTheBounds) {
  constexpr int kPairsPerSide = 300;
  std::map<std::string, int> totals;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (Side side : kSides) {
      const LegSolver solver(s, c.roles, side, DefaultJointLimits(), c.clip.Frame(0));
      std::mt19937 rng(7);
      std::uniform_int_distribution<int> pick(0, c.clip.num_frames - 1);
      int reached = 0;
      for (int n = 0; n < kPairsPerSide; ++n) {
        const int i = pick(rng);
        const int j = pick(rng);
        const LegFk pi = Fk(s, solver, c.clip.Frame(i));
        const LegFk pj = Fk(s, solver, c.clip.Frame(j));
        const Mat3 carry = pi.hips * pj.hips.transpose();
        LegGoal goal;
        goal.p_world_ankle = pi.p[0] + carry * (pj.p[2] - pj.p[0]);
        const Mat3 want = carry * pj.r[2];
        goal.world_R_ankle = Quat(want);
        const LegResult r = solver.Solve(c.clip.Frame(i), goal);
        const std::string where = c.name + " " + std::string(SideName(side)) +
                                  " i=" + std::to_string(i) + " j=" + std::to_string(j) + " " +
                                  std::string(StatusName(r.status));
        for (double v : r.frame) ASSERT_TRUE(std::isfinite(v)) << where;
        const LegFk out = Fk(s, solver, r.frame);
        ASSERT_LT((out.p[2] - r.p_world_ankle).norm(), test::kPositionRel * r.leg_length) << where;
        ASSERT_EQ(test::ChangedOutsideChain(s, solver, c.clip.Frame(i), r.frame), "") << where;
        ASSERT_EQ(LegLimitViolations(s, solver, c.clip.Frame(i), r.frame), "") << where;
        // The hip-to-ankle distance is the same bones' own: always within the straight leg.
        if (r.status == ChainStatus::kReached) {
          ++reached;
          ASSERT_LE((out.p[2] - goal.p_world_ankle).norm(), test::kPositionRel * r.leg_length)
              << where;
          ASSERT_LE(test::RotAngle(out.r[2].transpose() * want) * kRadToDeg, test::kOrientationDeg)
              << where;
        } else {
          ASSERT_FALSE(r.clamped.empty()) << where;  // not reached must name a limit
        }
        ++totals[std::string(StatusName(r.status))];
        for (roles::Role role : r.clamped) ++totals["clamped " + std::string(roles::RoleKey(role))];
      }
      // The captured knee swivel of frame i is kept (issue 5), so frame j's foot seen from frame
      // i's knee plane can need an ankle angle or hip twist outside the anatomical ranges (the
      // kick clips most: 63 of 300 reached on bandai1's left leg); each of those names its clamp
      // above. Fewer than one in five reached would mean a broken solver.
      EXPECT_GE(reached, kPairsPerSide / 5) << c.name << " " << SideName(side);
    }
  }
  for (const auto& [k, v] : totals) std::printf("  leg round trip %s: %d\n", k.c_str(), v);
}

// Beyond reach: `unreachable`, straight leg on the hip -> goal line. Too close: the knee is held
// at its limit. Both within every limit.
TEST(LegClips, BeyondReachAndTooCloseAreReportedWithinLimits) {
  int straight = 0;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (Side side : kSides) {
      const LegSolver solver(s, c.roles, side, DefaultJointLimits(), c.clip.Frame(0));
      const int i = c.clip.num_frames / 2;
      const LegFk cap = Fk(s, solver, c.clip.Frame(i));
      const double len = (cap.p[1] - cap.p[0]).norm() + (cap.p[2] - cap.p[1]).norm();
      const Vec3 dir = (cap.p[2] - cap.p[0]).normalized();
      const std::string where = c.name + " " + std::string(SideName(side));
      LegGoal far;
      far.p_world_ankle = cap.p[0] + 1.5 * len * dir;
      const LegResult r = solver.Solve(c.clip.Frame(i), far);
      ASSERT_EQ(r.status, ChainStatus::kUnreachable) << where;
      EXPECT_EQ(LegLimitViolations(s, solver, c.clip.Frame(i), r.frame), "") << where;
      const LegFk out = Fk(s, solver, r.frame);
      if (r.clamped.empty()) {
        ++straight;
        EXPECT_NEAR(test::Angle(out.p[0] - out.p[1], out.p[2] - out.p[1]), kPi, 1e-6) << where;
        EXPECT_LT(test::Angle(out.p[2] - out.p[0], dir), 1e-6) << where;
        EXPECT_NEAR(r.position_error, 0.5 * len, test::kPositionRel * len) << where;
      }
      LegGoal near;
      near.p_world_ankle = cap.p[0] + 0.05 * len * dir;
      const LegResult n = solver.Solve(c.clip.Frame(i), near);
      EXPECT_NE(n.status, ChainStatus::kReached) << where;
      EXPECT_EQ(LegLimitViolations(s, solver, c.clip.Frame(i), n.frame), "") << where;
      for (double v : n.frame) ASSERT_TRUE(std::isfinite(v)) << where;
    }
  }
  EXPECT_GT(straight, 0);
}

// The captured goal changes nothing: without orientation bit for bit; with the captured
// orientation given, no channel moves by more than kNoFlipDeg.
TEST(LegClips, IdentityGoalDoesNotFlipEuler) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (Side side : kSides) {
      const LegSolver solver(s, c.roles, side, DefaultJointLimits(), c.clip.Frame(0));
      ASSERT_NO_FATAL_FAILURE(
          test::CheckCapturedGoalKeepsFrame(c.clip, c.name, [&](int i, bool with_orientation) {
            const LegFk cap = Fk(s, solver, c.clip.Frame(i));
            LegGoal goal;
            goal.p_world_ankle = cap.p[2];
            if (with_orientation) goal.world_R_ankle = Quat(cap.r[2]);
            return solver.Solve(c.clip.Frame(i), goal);
          }));
    }
  }
}

// Without an orientation goal the foot keeps its captured world orientation (a planted foot
// stays flat) wherever the ankle is moved within reach.
TEST(LegClips, FootKeepsCapturedWorldOrientation) {
  int checked = 0;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const LegSolver solver(s, c.roles, Side::kRight, DefaultJointLimits(), c.clip.Frame(0));
    const int i = c.clip.num_frames / 3;
    const LegFk cap = Fk(s, solver, c.clip.Frame(i));
    const double len = (cap.p[1] - cap.p[0]).norm() + (cap.p[2] - cap.p[1]).norm();
    LegGoal goal;
    goal.p_world_ankle = cap.p[2] + 0.05 * len * (cap.p[0] - cap.p[2]).normalized();  // lift
    const LegResult r = solver.Solve(c.clip.Frame(i), goal);
    if (r.status != ChainStatus::kReached || !r.clamped.empty()) continue;
    ++checked;
    const LegFk out = Fk(s, solver, r.frame);
    EXPECT_LE(test::RotAngle(out.r[2].transpose() * cap.r[2]) * kRadToDeg, test::kOrientationDeg)
        << c.name;
    EXPECT_LE((out.p[2] - goal.p_world_ankle).norm(), test::kPositionRel * len) << c.name;
  }
  EXPECT_GE(checked, 20);
}

// Root adjustment: the smallest translation, checked against the geometry of the shells.
TEST(RootAdjustment, OneLegMovesTheRootByTheExcessTowardsTheGoal) {
  LegReach leg;
  leg.p_world_hip = Vec3(0, 100, 0);
  leg.p_world_goal = Vec3(0, 0, 0);
  leg.d_min = 30;
  leg.d_max = 90;
  const RootAdjustment a = SolveRootAdjustment(std::span(&leg, 1), Vec3(0, 105, 0));
  ASSERT_TRUE(a.needed);
  ASSERT_TRUE(a.feasible);
  // 10 units too far: the hips come down 10 (to rounding: the 1e-13 inward margin).
  EXPECT_NEAR((a.translation - Vec3(0, -10, 0)).norm(), 0.0, 1e-9);
  const Vec3 hip = a.pivot + a.world_R_turn * (leg.p_world_hip - a.pivot) + a.translation;
  EXPECT_LE((leg.p_world_goal - hip).norm(), leg.d_max * (1 + 1e-12));
}

TEST(RootAdjustment, TwoLegsTakeTheNearestCommonPoint) {
  // Hips 20 apart at height 100, goals straight below at height 0 and 5: the lower goal decides.
  std::array<LegReach, 2> legs;
  legs[0] = {Vec3(-10, 100, 0), Vec3(-10, 0, 0), 30, 90};
  legs[1] = {Vec3(10, 100, 0), Vec3(10, 5, 0), 30, 90};
  const RootAdjustment a = SolveRootAdjustment(legs, Vec3(0, 100, 0));
  ASSERT_TRUE(a.feasible);
  EXPECT_NEAR((a.translation - Vec3(0, -10, 0)).norm(), 0.0, 1e-9);
  // Goals farther apart than the hips allow with a translation alone: the pelvis turns.
  legs[0] = {Vec3(0, 100, -10), Vec3(-95, 40, 0), 1, 90};
  legs[1] = {Vec3(0, 100, 10), Vec3(95, 40, 0), 1, 90};
  const RootAdjustment b = SolveRootAdjustment(legs, Vec3(0, 100, 0));
  ASSERT_TRUE(b.needed);
  ASSERT_TRUE(b.feasible);
  for (const LegReach& l : legs) {
    const Vec3 hip = b.pivot + b.world_R_turn * (l.p_world_hip - b.pivot) + b.translation;
    const double d = (l.p_world_goal - hip).norm();
    EXPECT_LE(d, l.d_max * (1 + 1e-12));
    EXPECT_GE(d, l.d_min * (1 - 1e-12));
  }
  EXPECT_GT(test::RotAngle(b.world_R_turn), 0.1);
}

}  // namespace
}  // namespace mwarp::ik

namespace mwarp::ik {
namespace {

// The leg and head sections of data/joint_limits.json equal the built-in defaults (the arm's are
// checked in limits_test.cc). Degrees -> radians of the same decimals: at most 1 ulp apart.
TEST(JointLimits, LegAndHeadSectionsOfTheDataFileEqualTheDefaults) {
  const std::string path = std::string(MWARP_SOURCE_DIR) + "/data/joint_limits.json";
  const JointLimits file = ParseJointLimits(io::ReadWholeFile(path), path);
  const JointLimits def = DefaultJointLimits();
  const double eps = 1e-15;
  EXPECT_NEAR((file.hip.axis - def.hip.axis).norm(), 0.0, eps);
  EXPECT_NEAR(file.hip.swing_max, def.hip.swing_max, eps);
  EXPECT_NEAR(file.hip_twist_min, def.hip_twist_min, eps);
  EXPECT_NEAR(file.hip_twist_max, def.hip_twist_max, eps);
  EXPECT_NEAR(file.knee_interior_min, def.knee_interior_min, eps);
  EXPECT_NEAR(file.ankle_min, def.ankle_min, eps);
  EXPECT_NEAR(file.ankle_max, def.ankle_max, eps);
  EXPECT_NEAR(file.neck_interior_min, def.neck_interior_min, eps);
  EXPECT_NEAR(file.head_swing_max, def.head_swing_max, eps);
  EXPECT_NEAR(file.head_twist_min, def.head_twist_min, eps);
  EXPECT_NEAR(file.head_twist_max, def.head_twist_max, eps);
}

}  // namespace
}  // namespace mwarp::ik
