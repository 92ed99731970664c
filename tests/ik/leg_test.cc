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
#include "ik/ik.h"
#include "support/human_clips.h"
#include "support/tolerances.h"

namespace mwarp::ik {
namespace {

using testing::HumanClips;

constexpr std::array<figure::Side, 2> kSides = {figure::Side::kLeft, figure::Side::kRight};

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

bool HasLegs(const testing::LoadedClip& c) {
  using figure::Role;
  for (Role r : {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle, Role::kRightHip,
                 Role::kRightKnee, Role::kRightAnkle}) {
    if (c.roles[r] < 0) return false;
  }
  return true;
}

TEST(LegClips, EveryHumanClipHasLegs) {
  ASSERT_EQ(HumanClips().size(), testing::kExpectedHumanClips);
  for (const auto& c : HumanClips()) EXPECT_TRUE(HasLegs(c)) << c.name;
}

// Round trip: frame j's foot relative to its pelvis, carried onto frame i's pelvis, is the goal.
TEST(LegClips, RoundTripBetweenFramesMeetsTheBounds) {
  constexpr int kPairsPerSide = 300;
  std::map<std::string, int> totals;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (figure::Side side : kSides) {
      const LegSolver solver(*c.figure, side);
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
        const ChainResult r = solver.Solve(c.clip.Frame(i), goal);
        const std::string where = c.name + " " + std::string(figure::SideName(side)) +
                                  " i=" + std::to_string(i) + " j=" + std::to_string(j) + " " +
                                  std::string(StatusName(r.status));
        const std::vector<double> rf = test::Applied(s, r, c.clip.Frame(i));
        for (double v : rf) ASSERT_TRUE(std::isfinite(v)) << where;
        const LegFk out = Fk(s, solver, rf);
        ASSERT_LT((out.p[2] - r.p_world_end).norm(), testing::kPositionRel * r.chain_length)
            << where;
        ASSERT_EQ(test::ChangedOutsideChain(s, solver, c.clip.Frame(i), rf), "") << where;
        ASSERT_EQ(test::LimitViolations(*c.anatomy, solver.limits(), c.clip.Frame(i), rf), "")
            << where;
        // The hip-to-ankle distance is the same bones' own: always within the straight leg.
        if (r.status == SolveStatus::kReached) {
          ++reached;
          ASSERT_LE((out.p[2] - goal.p_world_ankle).norm(), testing::kPositionRel * r.chain_length)
              << where;
          ASSERT_LE(test::RotAngle(out.r[2].transpose() * want) * kRadToDeg,
                    testing::kOrientationDeg)
              << where;
        } else {
          ASSERT_FALSE(r.clamped.empty()) << where;  // not reached must name a limit
        }
        ++totals[std::string(StatusName(r.status))];
        for (figure::Role role : r.clamped)
          ++totals["clamped " + std::string(figure::RoleKey(role))];
      }
      // The captured knee swivel of frame i is kept (issue 5), so frame j's foot seen from frame
      // i's knee plane can need an ankle angle or hip twist outside the anatomical ranges (the
      // kick clips most: 63 of 300 reached on bandai1's left leg); each of those names its clamp
      // above. Fewer than one in five reached would mean a broken solver.
      EXPECT_GE(reached, kPairsPerSide / 5) << c.name << " " << figure::SideName(side);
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
    for (figure::Side side : kSides) {
      const LegSolver solver(*c.figure, side);
      const int i = c.clip.num_frames / 2;
      const LegFk cap = Fk(s, solver, c.clip.Frame(i));
      const double len = (cap.p[1] - cap.p[0]).norm() + (cap.p[2] - cap.p[1]).norm();
      const Vec3 dir = (cap.p[2] - cap.p[0]).normalized();
      const std::string where = c.name + " " + std::string(figure::SideName(side));
      LegGoal far;
      far.p_world_ankle = cap.p[0] + 1.5 * len * dir;
      const ChainResult r = solver.Solve(c.clip.Frame(i), far);
      ASSERT_EQ(r.status, SolveStatus::kUnreachable) << where;
      const std::vector<double> rf = test::Applied(s, r, c.clip.Frame(i));
      EXPECT_EQ(test::LimitViolations(*c.anatomy, solver.limits(), c.clip.Frame(i), rf), "")
          << where;
      const LegFk out = Fk(s, solver, rf);
      if (r.clamped.empty()) {
        ++straight;
        EXPECT_NEAR(test::Angle(out.p[0] - out.p[1], out.p[2] - out.p[1]), kPi, 1e-6) << where;
        EXPECT_LT(test::Angle(out.p[2] - out.p[0], dir), 1e-6) << where;
        EXPECT_NEAR(r.position_error, 0.5 * len, testing::kPositionRel * len) << where;
      }
      LegGoal near;
      near.p_world_ankle = cap.p[0] + 0.05 * len * dir;
      const ChainResult n = solver.Solve(c.clip.Frame(i), near);
      EXPECT_NE(n.status, SolveStatus::kReached) << where;
      const std::vector<double> nf = test::Applied(s, n, c.clip.Frame(i));
      EXPECT_EQ(test::LimitViolations(*c.anatomy, solver.limits(), c.clip.Frame(i), nf), "")
          << where;
      for (double v : nf) ASSERT_TRUE(std::isfinite(v)) << where;
    }
  }
  EXPECT_GT(straight, 0);
}

// The captured goal changes nothing: without orientation bit for bit; with the captured
// orientation given, no channel moves by more than kNoFlipDeg.
TEST(LegClips, IdentityGoalDoesNotFlipEuler) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (figure::Side side : kSides) {
      const LegSolver solver(*c.figure, side);
      ASSERT_NO_FATAL_FAILURE(
          test::CheckCapturedGoalKeepsFrame(s, c.clip, c.name, [&](int i, bool with_orientation) {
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
    const LegSolver solver(*c.figure, figure::Side::kRight);
    const int i = c.clip.num_frames / 3;
    const LegFk cap = Fk(s, solver, c.clip.Frame(i));
    const double len = (cap.p[1] - cap.p[0]).norm() + (cap.p[2] - cap.p[1]).norm();
    LegGoal goal;
    goal.p_world_ankle = cap.p[2] + 0.05 * len * (cap.p[0] - cap.p[2]).normalized();  // lift
    const ChainResult r = solver.Solve(c.clip.Frame(i), goal);
    if (r.status != SolveStatus::kReached || !r.clamped.empty()) continue;
    ++checked;
    const LegFk out = Fk(s, solver, test::Applied(s, r, c.clip.Frame(i)));
    EXPECT_LE(test::RotAngle(out.r[2].transpose() * cap.r[2]) * kRadToDeg, testing::kOrientationDeg)
        << c.name;
    EXPECT_LE((out.p[2] - goal.p_world_ankle).norm(), testing::kPositionRel * len) << c.name;
  }
  EXPECT_GE(checked, 20);
}

// A nearly straight captured knee has no direction of its own (leg.h step 3): whatever plane a
// 2-degree bend lies in (the capture noise of a stance knee, turning from frame to frame), a goal
// that lifts the ankle bends the knee to the rig's side. Without step 3 the knee followed that
// plane round the thigh, a 40-degree swivel between two frames on cmu_131_01 over bumps.
TEST(LegClips, ANearlyStraightKneeBendsToTheRigsSide) {
  int checked = 0;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const LegSolver solver(*c.figure, figure::Side::kRight);
    const int hip = solver.chain()[0], knee = solver.chain()[1];
    if (s.joint(knee).parent != hip) continue;  // the swing below is about the hip's frame
    const std::vector<double> captured(c.clip.Frame(c.clip.num_frames / 3).begin(),
                                       c.clip.Frame(c.clip.num_frames / 3).end());
    const LegFk cap = Fk(s, solver, captured);
    const Vec3 ua = (cap.p[1] - cap.p[0]).normalized();
    const double lu = (cap.p[1] - cap.p[0]).norm(), ll = (cap.p[2] - cap.p[1]).norm();
    const Vec3 rig = cap.r[0] * c.anatomy->knee_hinge(figure::Side::kRight);
    const Vec3 hinge = (rig - rig.dot(ua) * ua).normalized();
    // The knee bent 2 degrees in the plane turned by `plane` about the thigh; the ankle's goal
    // lifted by 10 % of the leg towards the hip.
    auto knee_side = [&](double plane) {
      const Vec3 axis = Eigen::AngleAxisd(plane, ua) * hinge;
      const Vec3 lower = Eigen::AngleAxisd(2.0 * kDegToRad, axis) * ua;
      const Mat3 world_R_knee =
          Quat::FromTwoVectors(cap.p[2] - cap.p[1], lower).toRotationMatrix() * cap.r[1];
      std::vector<double> frame = captured;
      s.SetLocalRotation(knee, cap.r[0].transpose() * world_R_knee, captured, frame);
      const LegFk bent = Fk(s, solver, frame);
      LegGoal goal;
      goal.p_world_ankle = bent.p[2] + 0.1 * (lu + ll) * (bent.p[0] - bent.p[2]).normalized();
      const ChainResult r = solver.Solve(frame, goal);
      const LegFk out = Fk(s, solver, test::Applied(s, r, frame));
      const Vec3 axis_out = (out.p[2] - out.p[0]).normalized();
      const Vec3 off = out.p[1] - out.p[0];
      return Vec3((off - off.dot(axis_out) * axis_out).normalized());
    };
    const Vec3 reference = knee_side(0.0);
    double worst = 0;
    for (int k = 1; k < 12; ++k) {
      worst =
          std::max(worst, std::acos(std::clamp(reference.dot(knee_side(k * kPi / 6)), -1.0, 1.0)));
    }
    // The knee's side may move with the thigh's own swing (the hip's twist limit, the pole carried
    // to the new hip -> ankle axis), never round the thigh: 10 degrees.
    EXPECT_LE(worst * kRadToDeg, 10.0) << c.name;
    ++checked;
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
  // 10 units too far: the hips come down 10 (and the 1e-9 x 90 inward margin).
  EXPECT_NEAR((a.translation - Vec3(0, -10, 0)).norm(), 0.0, 2e-7);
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
  EXPECT_NEAR((a.translation - Vec3(0, -10, 0)).norm(), 0.0, 2e-7);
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
