// The learned swivel (swivel_model.h, SwivelMode::kLearned) against truths built independently:
// an arm turned rigidly about its shoulder-wrist axis (the hand keeps its direction in the
// forearm's frame, so the hand term must give back the turn), the reach potential's terms worked
// by hand, and the solver on the shared clips measured by independent FK.
#include "ik/swivel_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "arm_support.h"
#include "ik/ik.h"
#include "ik/swivel.h"
#include "support/human_clips.h"
#include "support/tolerances.h"

namespace mwarp::ik {
namespace {

using testing::HumanClips;

const SwivelModelCoefficients kNoReach{};

// The weight of a hand whose axis is perpendicular to the shoulder-wrist axis by |h_perp| = s
// (swivel_model.h: A = |v_perp| |h_perp| = s^2 for a rigidly turned arm).
double HandWeight(double s) {
  const double a2 = s * s * s * s;
  return a2 / (a2 + kModelHandFloor * kModelHandFloor);
}

Vec3 RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}
Vec3 RandomPerpendicular(std::mt19937& rng, const Vec3& a) {
  const Vec3 v = RandomUnit(rng);
  return (v - v.dot(a) * a).normalized();
}

// The rotation about unit `axis` that takes the elbow direction `pole` to swivel + delta.
Mat3 SwivelTurn(const SwivelFrame& sf, const Vec3& axis, const Vec3& pole, double delta) {
  const Vec3 turned = SwivelDirection(sf, SwivelAngle(sf, pole) + delta);
  const double angle = std::atan2(axis.dot(pole.cross(turned)), pole.dot(turned));
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

// An arm moved (least rotation of the whole arm, reach kept) and then turned about its new axis
// by delta: the hand term gives back delta (scaled by its documented weight).
TEST(SwivelModel, HandTermRecoversARigidTurn) {
  std::mt19937 rng(20);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    SwivelBasis basis;
    basis.up = RandomUnit(rng);
    basis.reference = RandomPerpendicular(rng, basis.up);
    basis.mirror = trial % 2 == 0 ? 1.0 : -1.0;
    const SwivelModelArm arm{0.5 + u(rng), 0.5 + u(rng)};
    const double lo = std::abs(arm.upper - arm.lower), hi = arm.upper + arm.lower;
    const double reach = lo + (0.05 + 0.9 * u(rng)) * (hi - lo);
    const Vec3 a0 = RandomUnit(rng);
    const Vec3 p0 = RandomPerpendicular(rng, a0);
    const Vec3 h0 = RandomPerpendicular(rng, a0);  // |h_perp| = 1
    const Vec3 a1 = RandomUnit(rng);
    const Mat3 carry = Quat::FromTwoVectors(a0, a1).toRotationMatrix();
    const Vec3 keep = carry * p0;
    ASSERT_LT((CarryPole(a0, a1, p0) - keep).norm(), testing::kGeometry) << trial;
    const double delta = (u(rng) * 2.0 - 1.0) * 140.0 * kDegToRad;
    const Mat3 turn = SwivelTurn(MakeSwivelFrame(a1, basis), a1, keep, delta);
    const SwivelModelPose captured{a0, p0, reach, h0, basis};
    const SwivelModelPose now{a1, keep, reach, turn * carry * h0, basis};
    EXPECT_NEAR(ModelSwivelChange(captured, now, true, arm, kNoReach), delta * HandWeight(1.0),
                1e-9)
        << trial;
  }
}

// Past kModelHandTaper the change fades to zero at a half turn, from both sides; a hand along the
// shoulder-wrist axis gives no change.
TEST(SwivelModel, HandTermFadesAtAHalfTurnAndAlongTheAxis) {
  SwivelBasis basis;
  const Vec3 a = Vec3(1.0, -2.0, 0.5).normalized();
  const Vec3 p = (Vec3::UnitZ() - Vec3::UnitZ().dot(a) * a).normalized();
  const Vec3 h = a.cross(p);
  const SwivelModelArm arm{1.0, 1.0};
  const SwivelFrame sf = MakeSwivelFrame(a, basis);
  const SwivelModelPose captured{a, p, 1.5, h, basis};
  for (double deg : {179.9, -179.9}) {
    const SwivelModelPose now{a, p, 1.5, SwivelTurn(sf, a, p, deg * kDegToRad) * h, basis};
    const double change = ModelSwivelChange(captured, now, true, arm, kNoReach);
    // Linear fade: 150 deg x (180 - 179.9) / 30 = 0.5 deg, with the sign of the turn.
    EXPECT_NEAR(change * kRadToDeg, std::copysign(0.5, deg) * HandWeight(1.0), 1e-6) << deg;
  }
  const SwivelModelPose along{a, p, 1.5, a, basis};
  EXPECT_EQ(ModelSwivelChange(along, along, true, arm, kNoReach), 0.0);
  const SwivelModelPose hand_along{a, p, 1.5, a, basis};
  EXPECT_NEAR(ModelSwivelChange(captured, hand_along, true, arm, kNoReach), 0.0, 1e-12);
}

// The reach potential's terms, worked by hand: arm 1 + 1, chest up +y, reference +x, so the model
// coordinates are (x, y, mirror z) of (wrist - shoulder) / 2.
TEST(SwivelModel, ReachTermsByHand) {
  const SwivelModelArm arm{1.0, 1.0};
  SwivelBasis right;
  right.up = Vec3::UnitY();
  right.reference = Vec3::UnitX();
  SwivelBasis left = right;
  left.mirror = -1.0;
  // p from (0.5, 0, 0) to (0, 1, 0): per term, t(now) - t(captured).
  const double expected[kSwivelReachTerms] = {-0.5, 1.0, 0.0, -0.25, 0.0, 0.0, 1.0, 0.0, 0.0};
  for (int i = 0; i < kSwivelReachTerms; ++i) {
    SwivelModelCoefficients c;
    c.reach[U(i)] = 1.0;
    const SwivelModelPose captured{Vec3::UnitX(), Vec3::UnitY(), 1.0, Vec3::UnitX(), right};
    const SwivelModelPose now{Vec3::UnitY(), Vec3::UnitX(), 2.0, Vec3::UnitX(), right};
    EXPECT_DOUBLE_EQ(ModelSwivelChange(captured, now, false, arm, c), expected[i]) << i;
  }
  // The third coordinate is mirrored: a wrist at +z is lateral for one arm, medial for the other.
  SwivelModelCoefficients c;
  c.reach[2] = 1.0;
  for (const SwivelBasis& b : {right, left}) {
    const SwivelModelPose captured{Vec3::UnitX(), Vec3::UnitY(), 0.0, Vec3::UnitX(), b};
    const SwivelModelPose now{Vec3::UnitZ(), Vec3::UnitY(), 2.0, Vec3::UnitX(), b};
    EXPECT_DOUBLE_EQ(ModelSwivelChange(captured, now, false, arm, c), b.mirror);
  }
  // The captured goal changes nothing, with the built-in coefficients.
  const SwivelModelPose captured{Vec3(0.3, -0.9, 0.1).normalized(), Vec3::UnitX(), 1.2,
                                 Vec3::UnitZ(), right};
  EXPECT_EQ(ModelSwivelChange(captured, captured, false, arm), 0.0);
}

// On every shared clip and arm: the captured goal keeps the frame with --swivel learned.
TEST(SwivelModelClips, CapturedGoalKeepsFrame) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (figure::Side side : {figure::Side::kLeft, figure::Side::kRight}) {
      const ArmSolver solver(*c.figure, side);
      ASSERT_NO_FATAL_FAILURE(
          test::CheckCapturedGoalKeepsFrame(s, c.clip, c.name, [&](int i, bool with_orientation) {
            const test::ChainFk cap = test::Fk(s, solver, c.clip.Frame(i));
            ArmGoal goal;
            goal.p_world_wrist = cap.p[4];
            if (with_orientation) goal.world_R_wrist = Quat(cap.r[4]);
            goal.swivel = SwivelMode::kLearned;
            return solver.Solve(c.clip.Frame(i), goal);
          }));
    }
  }
}

// The hand turned about the captured shoulder-wrist axis as a rigidly turned arm would turn it:
// the solved elbow (independent FK) swivels by that turn times the hand term's weight, where no
// limit or chest move intervenes; kKeep leaves the elbow where it was.
TEST(SwivelModelClips, ElbowFollowsARigidlyTurnedHand) {
  int checked = 0;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (figure::Side side : {figure::Side::kLeft, figure::Side::kRight}) {
      const ArmSolver solver(*c.figure, side);
      const Vec3& hand = c.anatomy->hand_axis(side);
      const int step = std::max(1, c.clip.num_frames / 4);
      for (int i = step; i < c.clip.num_frames; i += step) {
        const std::span<const double> frame = c.clip.Frame(i);
        const test::ChainFk cap = test::Fk(s, solver, frame);
        const Vec3 axis = (cap.p[4] - cap.p[2]).normalized();
        Vec3 pole = cap.p[3] - cap.p[2];
        pole = (pole - pole.dot(axis) * axis).normalized();
        const SwivelFrame sf = MakeSwivelFrame(axis, solver.Basis(cap.r[0]));
        for (double deg : {-40.0, 25.0}) {
          const double delta = deg * kDegToRad;
          ArmGoal goal;
          goal.p_world_wrist = cap.p[4];
          goal.world_R_wrist = Quat(SwivelTurn(sf, axis, pole, delta) * cap.r[4]);
          goal.swivel = SwivelMode::kLearned;
          const ChainResult r = solver.Solve(frame, goal);
          if (r.status != SolveStatus::kReached || !r.clamped.empty() || r.chest_moved) continue;
          const test::ChainFk out = test::Fk(s, solver, test::Applied(s, r, frame));
          const Vec3 h = cap.r[4] * hand;
          const double weight = HandWeight((h - h.dot(axis) * axis).norm());
          const double turned = std::remainder(
              test::RealisedPhi(solver, out) - test::RealisedPhi(solver, cap), 2.0 * kPi);
          EXPECT_NEAR(turned, delta * weight, 1e-6) << c.name << " frame " << i << " " << deg;
          EXPECT_LE(r.position_error, testing::kPositionRel * r.chain_length) << c.name;
          goal.swivel = SwivelMode::kKeep;
          const test::ChainFk kept =
              test::Fk(s, solver, test::Applied(s, solver.Solve(frame, goal), frame));
          EXPECT_LT((kept.p[3] - cap.p[3]).norm(), testing::kPositionRel * r.chain_length)
              << c.name << " frame " << i;
          ++checked;
        }
      }
    }
  }
  EXPECT_GE(checked, 40);
}

}  // namespace
}  // namespace mwarp::ik
