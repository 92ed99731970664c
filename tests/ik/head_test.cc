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
#include "clips.h"
#include "ik/ik.h"
#include "ik_tolerances.h"

namespace mwarp::ik {
namespace {

using test::HumanClips;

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

void SwingTwist(const Vec3& v, const Mat3& r, double* swing, double* twist) {
  const Vec3 rv = r * v;
  *swing = test::Angle(v, rv);
  const Quat q(Quat::FromTwoVectors(v, rv).toRotationMatrix().transpose() * r);
  *twist = std::remainder(2.0 * std::atan2(q.vec().dot(v), q.w()), 2.0 * kPi);
}

std::string HeadLimitViolations(const skeleton::Skeleton& s, const HeadSolver& solver,
                                std::span<const double> captured, std::span<const double> output) {
  const JointLimits& l = solver.limits();
  const HeadFk a = Fk(s, solver, captured);
  const HeadFk b = Fk(s, solver, output);
  std::ostringstream out;
  auto neck = [](const HeadFk& c) { return test::Angle(c.p[0] - c.p[1], c.p[2] - c.p[1]); };
  if (neck(b) < std::min(l.neck_interior_min, neck(a)) - test::kLimitRad) out << "neck; ";
  const Vec3& up = solver.chest_up();
  double sa, ta, sb, tb;
  SwingTwist(up, a.chest_parent.transpose() * a.r[0], &sa, &ta);
  SwingTwist(up, b.chest_parent.transpose() * b.r[0], &sb, &tb);
  if (sb > std::max(l.chest_swing_max, sa) + test::kLimitRad) out << "chest swing " << sb << "; ";
  if (tb < std::min(l.chest_twist_min, ta) - test::kLimitRad ||
      tb > std::max(l.chest_twist_max, ta) + test::kLimitRad) {
    out << "chest twist " << tb << "; ";
  }
  SwingTwist(up, a.r[0].transpose() * a.r[2], &sa, &ta);
  SwingTwist(up, b.r[0].transpose() * b.r[2], &sb, &tb);
  if (sb > std::max(l.head_swing_max, sa) + test::kLimitRad) out << "head swing " << sb << "; ";
  if (tb < std::min(l.head_twist_min, ta) - test::kLimitRad ||
      tb > std::max(l.head_twist_max, ta) + test::kLimitRad) {
    out << "head twist " << tb << "; ";
  }
  return out.str();
}

// Angle of the neck from the plane (E, H, C) about C -> H, measured on an FK (radians); nullopt
// when the plane or the neck's offset from the C-H line is degenerate.
std::optional<double> PlaneAngle(const HeadSolver& solver, const HeadFk& c) {
  const Vec3 u = (c.p[2] - c.p[0]).normalized();
  Vec3 w = c.r[2] * solver.head_end_axis();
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
    const HeadSolver solver(s, c.roles, DefaultJointLimits(), c.clip.Frame(0));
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
      const HeadResult r = solver.Solve(c.clip.Frame(i), goal);
      const std::string where = c.name + " i=" + std::to_string(i) + " j=" + std::to_string(j) +
                                " " + std::string(StatusName(r.status));
      for (double v : r.frame) ASSERT_TRUE(std::isfinite(v)) << where;
      const HeadFk out = Fk(s, solver, r.frame);
      ASSERT_LT((out.p[2] - r.p_world_head).norm(), test::kPositionRel * r.chain_length) << where;
      ASSERT_EQ(HeadLimitViolations(s, solver, c.clip.Frame(i), r.frame), "") << where;
      if (r.status == ChainStatus::kReached) {
        ++reached;
        ASSERT_LE((out.p[2] - goal.p_world_head).norm(), test::kPositionRel * r.chain_length)
            << where;
        ASSERT_LE(test::RotAngle(out.r[2].transpose() * want) * kRadToDeg, test::kOrientationDeg)
            << where;
        // The planar construction: the neck keeps its captured angle from the (E, H, C) plane.
        const auto before = PlaneAngle(solver, pi);
        const auto after = PlaneAngle(solver, out);
        if (before && after && i != j) {
          ++plane_checked;
          // The angle is of a neck offset that can be ~1e-3 of the chain: atan2 of rounded
          // components, so 1e-6 rad rather than the position bound.
          ASSERT_NEAR(std::remainder(*after - *before, 2 * kPi), 0.0, 1e-6) << where;
        }
      } else {
        ASSERT_TRUE(!r.clamped.empty() || r.status == ChainStatus::kUnreachable) << where;
      }
      ++totals[std::string(StatusName(r.status))];
    }
    EXPECT_GE(reached, kPairs / 4) << c.name;
  }
  for (const auto& [k, v] : totals) std::printf("  head round trip %s: %d\n", k.c_str(), v);
  EXPECT_GT(plane_checked, 100);
}

TEST(HeadClips, BeyondReachIsUnreachableWithinLimits) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const HeadSolver solver(s, c.roles, DefaultJointLimits(), c.clip.Frame(0));
    const int i = c.clip.num_frames / 2;
    const HeadFk cap = Fk(s, solver, c.clip.Frame(i));
    const double len = (cap.p[1] - cap.p[0]).norm() + (cap.p[2] - cap.p[1]).norm();
    HeadGoal goal;
    goal.p_world_head = cap.p[0] + 3.0 * len * (cap.p[2] - cap.p[0]).normalized();
    const HeadResult r = solver.Solve(c.clip.Frame(i), goal);
    ASSERT_EQ(r.status, ChainStatus::kUnreachable) << c.name;
    for (double v : r.frame) ASSERT_TRUE(std::isfinite(v)) << c.name;
    EXPECT_EQ(HeadLimitViolations(s, solver, c.clip.Frame(i), r.frame), "") << c.name;
    // Best effort: the achieved head is at most the straight chain's length from the chest.
    const HeadFk out = Fk(s, solver, r.frame);
    EXPECT_LE((out.p[2] - out.p[0]).norm(), len * (1 + 1e-9)) << c.name;
    EXPECT_GE(r.position_error, 2.0 * len - 1e-9 * len) << c.name;
  }
}

// A head turn past its limit is held at the limit and reported.
TEST(HeadClips, HeadTurnBeyondItsLimitIsClamped) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const HeadSolver solver(s, c.roles, DefaultJointLimits(), c.clip.Frame(0));
    const HeadFk cap = Fk(s, solver, c.clip.Frame(0));
    const Vec3 up_w = cap.r[0] * solver.chest_up();
    HeadGoal goal;
    goal.p_world_head = cap.p[2];
    goal.world_R_head = Quat(Eigen::AngleAxisd(kPi, up_w).toRotationMatrix() * cap.r[2]);
    const HeadResult r = solver.Solve(c.clip.Frame(0), goal);
    EXPECT_EQ(r.status, ChainStatus::kLimited) << c.name;
    ASSERT_EQ(r.clamped.size(), 1u) << c.name;
    EXPECT_EQ(r.clamped[0], roles::Role::kHead) << c.name;
    EXPECT_EQ(HeadLimitViolations(s, solver, c.clip.Frame(0), r.frame), "") << c.name;
    EXPECT_LE(r.position_error, test::kPositionRel * r.chain_length) << c.name;
  }
}

TEST(HeadClips, IdentityGoalDoesNotFlipEuler) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const HeadSolver solver(s, c.roles, DefaultJointLimits(), c.clip.Frame(0));
    ASSERT_NO_FATAL_FAILURE(
        test::CheckCapturedGoalKeepsFrame(c.clip, c.name, [&](int i, bool with_orientation) {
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
    const HeadSolver solver(s, c.roles, DefaultJointLimits(), c.clip.Frame(0));
    const int i = c.clip.num_frames / 2;
    const HeadFk cap = Fk(s, solver, c.clip.Frame(i));
    const double len = (cap.p[1] - cap.p[0]).norm() + (cap.p[2] - cap.p[1]).norm();
    HeadGoal goal;  // a 5-degree lean about the chest (same distance: the neck stays in reach)
    const Vec3 axis = cap.r[0] * Perp(solver.chest_up());
    goal.p_world_head = cap.p[0] + Eigen::AngleAxisd(5.0 * kDegToRad, axis) * (cap.p[2] - cap.p[0]);
    const HeadResult r = solver.Solve(c.clip.Frame(i), goal);
    // A head near its limit relative to the chest may be held there once the chest turns.
    if (!r.clamped.empty()) continue;
    ASSERT_EQ(r.status, ChainStatus::kReached) << c.name;
    ++checked;
    const HeadFk out = Fk(s, solver, r.frame);
    EXPECT_LE(test::RotAngle(out.r[2].transpose() * cap.r[2]) * kRadToDeg, test::kOrientationDeg)
        << c.name;
    EXPECT_LE((out.p[2] - goal.p_world_head).norm(), test::kPositionRel * len) << c.name;
  }
  EXPECT_GE(checked, 20);
}

}  // namespace
}  // namespace mwarp::ik
