// Issue 5: the analytic head solver (chest 3, neck 1, head 3; the paper's planar construction)
// on every human clip of ../shared/mocap.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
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

struct HeadFk {
  Vec3 p[3];
  Mat3 r[3];
  Mat3 chest_parent;
};

HeadFk Fk(const skeleton::Skeleton& s, const HeadSolver& solver, std::span<const double> frame) {
  skeleton::Pose pose;
  skeleton::ComputePose(s, frame, &pose);
  HeadFk c;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto j = static_cast<std::size_t>(solver.chain()[k]);
    c.p[k] = pose.p_world[j];
    c.r[k] = pose.world_R_joint[j];
  }
  const int parent = s.joint(solver.chain()[0]).parent;
  c.chest_parent =
      parent < 0 ? Mat3::Identity() : pose.world_R_joint[static_cast<std::size_t>(parent)];
  return c;
}

// A unit vector perpendicular to v (v unit).
Vec3 Perp(const Vec3& v) {
  const Vec3 other = std::abs(v.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return v.cross(other).normalized();
}

// Angle of the neck from the plane (E, H, C) about C -> H, measured on an FK (radians); nullopt
// when the plane or the neck's offset from the C-H line is degenerate.
std::optional<double> PlaneAngle(const HeadSolver& solver, const HeadFk& c) {
  const Vec3 u = (c.p[2] - c.p[0]).normalized();
  Vec3 w = c.r[2] * solver.anatomy().head_end_axis();
  w -= w.dot(u) * u;
  Vec3 n = c.p[1] - c.p[0];
  n -= n.dot(u) * u;
  // The solver uses the plane only where it is well defined (sine of E off the C-H line >= 0.4).
  if (w.norm() < 0.4 || n.norm() < 1e-6 * (c.p[2] - c.p[0]).norm()) return std::nullopt;
  return std::atan2(u.dot(w.cross(n)), w.dot(n));
}

// Round trip: frame j's head relative to the chest's parent, carried onto frame i.
TEST(HeadClips, RoundTripBetweenFramesMeetsTheBounds) {
  constexpr int kPairs = 300;
  std::map<std::string, int> totals;
  int plane_checked = 0;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const HeadSolver solver(*c.figure);
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> pick(0, c.clip.num_frames - 1);
    int reached = 0;
    for (int n = 0; n < kPairs; ++n) {
      const int i = pick(rng);
      const int j = pick(rng);
      const HeadFk pi = Fk(s, solver, c.clip.Frame(i));
      const HeadFk pj = Fk(s, solver, c.clip.Frame(j));
      const Mat3 carry = pi.chest_parent * pj.chest_parent.transpose();
      HeadGoal goal;
      goal.p_world_head = pi.p[0] + carry * (pj.p[2] - pj.p[0]);
      const Mat3 want = carry * pj.r[2];
      goal.world_R_head = Quat(want);
      const ChainResult r = solver.Solve(c.clip.Frame(i), goal);
      const std::string where = c.name + " i=" + std::to_string(i) + " j=" + std::to_string(j) +
                                " " + std::string(StatusName(r.status));
      const std::vector<double> rf = test::Applied(s, r, c.clip.Frame(i));
      for (double v : rf) ASSERT_TRUE(std::isfinite(v)) << where;
      const HeadFk out = Fk(s, solver, rf);
      ASSERT_LT((out.p[2] - r.p_world_end).norm(), testing::kPositionRel * r.chain_length) << where;
      ASSERT_EQ(test::LimitViolations(*c.anatomy, solver.limits(), c.clip.Frame(i), rf), "")
          << where;
      if (r.status == SolveStatus::kReached) {
        ++reached;
        ASSERT_LE((out.p[2] - goal.p_world_head).norm(), testing::kPositionRel * r.chain_length)
            << where;
        ASSERT_LE(test::RotAngle(out.r[2].transpose() * want) * kRadToDeg, testing::kOrientationDeg)
            << where;
        // The planar construction, for head moves of a quarter of the chain or more (head.h
        // step 1): the neck keeps its captured angle from the (E, H, C) plane.
        const auto before = PlaneAngle(solver, pi);
        const auto after = PlaneAngle(solver, out);
        const bool far = (goal.p_world_head - pi.p[2]).norm() >= 0.25 * r.chain_length;
        if (before && after && i != j && far && r.clamped.empty()) {
          ++plane_checked;
          // The angle is of a neck offset that can be ~1e-3 of the chain: atan2 of rounded
          // components, so 1e-6 rad rather than the position bound.
          ASSERT_NEAR(std::remainder(*after - *before, 2 * kPi), 0.0, 1e-6) << where;
        }
      } else {
        ASSERT_TRUE(!r.clamped.empty() || r.status == SolveStatus::kUnreachable) << where;
      }
      ++totals[std::string(StatusName(r.status))];
    }
    EXPECT_GE(reached, kPairs / 4) << c.name;
  }
  for (const auto& [k, v] : totals) std::printf("  head round trip %s: %d\n", k.c_str(), v);
  EXPECT_GT(plane_checked, 50);
}

TEST(HeadClips, BeyondReachIsUnreachableWithinLimits) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const HeadSolver solver(*c.figure);
    const int i = c.clip.num_frames / 2;
    const HeadFk cap = Fk(s, solver, c.clip.Frame(i));
    const double len = (cap.p[1] - cap.p[0]).norm() + (cap.p[2] - cap.p[1]).norm();
    HeadGoal goal;
    goal.p_world_head = cap.p[0] + 3.0 * len * (cap.p[2] - cap.p[0]).normalized();
    const ChainResult r = solver.Solve(c.clip.Frame(i), goal);
    ASSERT_EQ(r.status, SolveStatus::kUnreachable) << c.name;
    const std::vector<double> rf = test::Applied(s, r, c.clip.Frame(i));
    for (double v : rf) ASSERT_TRUE(std::isfinite(v)) << c.name;
    EXPECT_EQ(test::LimitViolations(*c.anatomy, solver.limits(), c.clip.Frame(i), rf), "")
        << c.name;
    // Best effort: the achieved head is at most the straight chain's length from the chest.
    const HeadFk out = Fk(s, solver, rf);
    EXPECT_LE((out.p[2] - out.p[0]).norm(), len * (1 + 1e-9)) << c.name;
    EXPECT_GE(r.position_error, 2.0 * len - 1e-9 * len) << c.name;
  }
}

// A head turn past its limit is held at the limit and reported.
TEST(HeadClips, HeadTurnBeyondItsLimitIsClamped) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const HeadSolver solver(*c.figure);
    const HeadFk cap = Fk(s, solver, c.clip.Frame(0));
    const Vec3 up_w = cap.r[0] * solver.anatomy().chest_up();
    HeadGoal goal;
    goal.p_world_head = cap.p[2];
    goal.world_R_head = Quat(Eigen::AngleAxisd(kPi, up_w).toRotationMatrix() * cap.r[2]);
    const ChainResult r = solver.Solve(c.clip.Frame(0), goal);
    EXPECT_EQ(r.status, SolveStatus::kLimited) << c.name;
    ASSERT_EQ(r.clamped.size(), 1u) << c.name;
    EXPECT_EQ(r.clamped[0], figure::Role::kHead) << c.name;
    EXPECT_EQ(test::LimitViolations(*c.anatomy, solver.limits(), c.clip.Frame(0),
                                    test::Applied(s, r, c.clip.Frame(0))),
              "")
        << c.name;
    EXPECT_LE(r.position_error, testing::kPositionRel * r.chain_length) << c.name;
  }
}

TEST(HeadClips, IdentityGoalDoesNotFlipEuler) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const HeadSolver solver(*c.figure);
    ASSERT_NO_FATAL_FAILURE(
        test::CheckCapturedGoalKeepsFrame(s, c.clip, c.name, [&](int i, bool with_orientation) {
          const HeadFk cap = Fk(s, solver, c.clip.Frame(i));
          HeadGoal goal;
          goal.p_world_head = cap.p[2];
          if (with_orientation) goal.world_R_head = Quat(cap.r[2]);
          return solver.Solve(c.clip.Frame(i), goal);
        }));
  }
}

// Without an orientation goal the head keeps its captured world orientation (the gaze).
TEST(HeadClips, GazeSurvivesAHeadMove) {
  int checked = 0;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const HeadSolver solver(*c.figure);
    const int i = c.clip.num_frames / 2;
    const HeadFk cap = Fk(s, solver, c.clip.Frame(i));
    const double len = (cap.p[1] - cap.p[0]).norm() + (cap.p[2] - cap.p[1]).norm();
    HeadGoal goal;  // a 5-degree lean about the chest (same distance: the neck stays in reach)
    const Vec3 axis = cap.r[0] * Perp(solver.anatomy().chest_up());
    goal.p_world_head = cap.p[0] + Eigen::AngleAxisd(5.0 * kDegToRad, axis) * (cap.p[2] - cap.p[0]);
    const ChainResult r = solver.Solve(c.clip.Frame(i), goal);
    // A head near its limit relative to the chest may be held there once the chest turns.
    if (!r.clamped.empty()) continue;
    ASSERT_EQ(r.status, SolveStatus::kReached) << c.name;
    ++checked;
    const HeadFk out = Fk(s, solver, test::Applied(s, r, c.clip.Frame(i)));
    EXPECT_LE(test::RotAngle(out.r[2].transpose() * cap.r[2]) * kRadToDeg, testing::kOrientationDeg)
        << c.name;
    EXPECT_LE((out.p[2] - goal.p_world_head).norm(), testing::kPositionRel * len) << c.name;
  }
  EXPECT_GE(checked, 20);
}

// The paper's head chain: the chest bends and does not twist. Whatever the goal, the chest's new
// orientation is the least rotation of its captured one that moves the chest -> neck bone (no
// turn about that bone), and a head that turns in place leaves chest and neck alone.
TEST(HeadClips, TheChestBendsWithoutTwistingAndAHeadTurnInPlaceLeavesIt) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const HeadSolver solver(*c.figure);
    std::mt19937 rng(13);
    std::uniform_int_distribution<int> pick(0, c.clip.num_frames - 1);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int t = 0; t < 40; ++t) {
      const int i = pick(rng);
      const HeadFk cap = Fk(s, solver, c.clip.Frame(i));
      const double len = (cap.p[1] - cap.p[0]).norm() + (cap.p[2] - cap.p[1]).norm();
      HeadGoal goal;
      goal.p_world_head = cap.p[2] + 0.1 * len * Vec3(n(rng), n(rng), n(rng));
      goal.world_R_head = Quat(
          Eigen::AngleAxisd(0.3 * n(rng), Vec3(n(rng), n(rng), n(rng)).normalized()) * cap.r[2]);
      const ChainResult r = solver.Solve(c.clip.Frame(i), goal);
      const HeadFk out = Fk(s, solver, test::Applied(s, r, c.clip.Frame(i)));
      if (r.clamped.contains(figure::Role::kChest)) continue;  // the spine limit may turn it
      // The chest's rotation from captured to new, about the captured chest -> neck bone.
      const Mat3 delta = out.r[0] * cap.r[0].transpose();
      const Vec3 bone = (cap.p[1] - cap.p[0]).normalized();
      const Quat q(delta);
      const double twist = 2.0 * std::atan2(q.vec().dot(bone), q.w());
      EXPECT_LT(std::abs(std::remainder(twist, 2 * kPi)) * kRadToDeg, 1e-6) << c.name << " i " << i;
      EXPECT_TRUE(r.chest_moved) << c.name;
      // Turned in place: only the head joint changes.
      HeadGoal turn;
      turn.p_world_head = cap.p[2];
      turn.world_R_head = goal.world_R_head;
      const ChainResult t2 = solver.Solve(c.clip.Frame(i), turn);
      ASSERT_EQ(t2.rotations.size(), 1u) << c.name;
      EXPECT_EQ(t2.rotations[0].joint, solver.chain()[2]) << c.name;
      EXPECT_FALSE(t2.chest_moved) << c.name;
    }
  }
}

// Continuous in the goal (issue 9's example: a 10-degree roll with a 0.0035-unit offset used to
// twist the chest by 20 degrees, with a zero offset not at all): moving a rolled head's goal by
// 1e-6 of the chain moves the chest by a small fraction of a degree.
TEST(HeadClips, TheSolutionIsContinuousInTheGoal) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const HeadSolver solver(*c.figure);
    const int step = std::max(1, c.clip.num_frames / 15);
    for (int i = 0; i < c.clip.num_frames; i += step) {
      const HeadFk cap = Fk(s, solver, c.clip.Frame(i));
      const double len = (cap.p[1] - cap.p[0]).norm() + (cap.p[2] - cap.p[1]).norm();
      const Vec3 fwd = cap.r[0] * c.anatomy->chest_forward();
      HeadGoal a;
      a.p_world_head = cap.p[2];
      a.world_R_head = Quat(Eigen::AngleAxisd(10 * kDegToRad, fwd) * cap.r[2]);
      HeadGoal b = a;
      b.p_world_head += 1e-6 * len * Vec3(0.6, 0.0, 0.8);
      const HeadFk oa =
          Fk(s, solver, test::Applied(s, solver.Solve(c.clip.Frame(i), a), c.clip.Frame(i)));
      const HeadFk ob =
          Fk(s, solver, test::Applied(s, solver.Solve(c.clip.Frame(i), b), c.clip.Frame(i)));
      // A move of 1e-6 turns the chest by ~1e-6 / (|CN| / len) rad, more near a straight neck
      // (at full reach the law of cosines' angle grows like the square root of the reach given
      // up: sqrt(2e-6) rad = 0.08 deg): 0.3 deg bounds it on every shared rig.
      EXPECT_LT(test::RotAngle(oa.r[0].transpose() * ob.r[0]) * kRadToDeg, 0.3)
          << c.name << " frame " << i;
    }
  }
}

}  // namespace
}  // namespace mwarp::ik
