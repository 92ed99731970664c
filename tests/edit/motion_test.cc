// Issue 9: the motion an edit writes between and around its keys, on real clips, judged by an
// independent FK of the edited values on every frame (never by the solvers' own numbers).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "edit/edit.h"
#include "figure/anatomy.h"
#include "figure/limits.h"
#include "support/clips.h"
#include "support/constraints.h"
#include "support/tolerances.h"

namespace mwarp::edit {
namespace {

using constraints::Constraint;
using constraints::ConstraintSet;
using constraints::Effector;
using figure::Role;
using testing::Loaded;
using testing::MakeConstraint;
using testing::Shared;

double RotAngle(const Mat3& r) {
  const Vec3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(skew.norm() / 2.0, (r.trace() - 1.0) / 2.0);
}

struct Edited {
  EditResult result;
  std::vector<skeleton::Pose> before, after;
  const skeleton::Pose& Before(int f) const { return before[static_cast<std::size_t>(f)]; }
  const skeleton::Pose& After(int f) const { return after[static_cast<std::size_t>(f)]; }
};

Edited EditAndPose(const Loaded& l, const ConstraintSet& set, const EditOptions& options = {}) {
  Edited e;
  e.result = Edit(l.figure, set, options);
  const std::size_t nc = static_cast<std::size_t>(l.clip.num_channels);
  e.before.resize(static_cast<std::size_t>(l.clip.num_frames));
  e.after.resize(e.before.size());
  for (int f = 0; f < l.clip.num_frames; ++f) {
    const auto i = static_cast<std::size_t>(f);
    skeleton::ComputePose(l.skeleton, l.clip.Frame(f), &e.before[i]);
    skeleton::ComputePose(l.skeleton, std::span<const double>(e.result.values).subspan(i * nc, nc),
                          &e.after[i]);
  }
  return e;
}

Vec3 P(const skeleton::Pose& p, int j) { return p.p_world[static_cast<std::size_t>(j)]; }
Mat3 R(const skeleton::Pose& p, int j) { return p.world_R_joint[static_cast<std::size_t>(j)]; }
Mat3 Local(const Loaded& l, const skeleton::Pose& p, int j) {
  const int parent = l.skeleton.joint(j).parent;
  return parent < 0 ? R(p, j) : Mat3(R(p, parent).transpose() * R(p, j));
}

// Every frame: no limit the original frame kept is broken by more than the pipeline's tolerance
// (measured with ik's definitions on this test's own FK of the written values).
std::string LimitBreaks(const Loaded& l, const Edited& e) {
  const figure::Anatomy anatomy(l.skeleton, l.roles, l.clip.Frame(0), l.clip.values);
  const figure::JointLimits limits = figure::DefaultJointLimits();
  std::string out;
  for (std::size_t f = 0; f < e.after.size(); ++f) {
    for (const figure::LimitViolation& v : figure::CheckLimits(
             limits, anatomy.Measure(e.before[f], limits), anatomy.Measure(e.after[f], limits),
             // The pipeline's 0.5 degrees, plus rounding of an independent measure.
             kLimitToleranceDeg * kDegToRad + 1e-9)) {
      out += "frame " + std::to_string(f) + " " + std::string(v.angle) + " by " +
             std::to_string(v.excess * kRadToDeg) + " deg; ";
    }
  }
  return out;
}

double ArmLength(const Loaded& l, int side) {
  const figure::BodyMeasures b = figure::Measure(l.skeleton, l.roles, l.clip.Frame(0));
  return b.upper_arm[side] + b.lower_arm[side];
}

// Limits hold on every written frame: hands pulled far out of reach at keys 6 frames apart (the
// chest turns to its spine limit at each) and the frames between them; feet lowered so the hips
// must move. The example: keys clamped at -30 degrees of chest twist gave -36.4 between.
TEST(Motion, LimitsHoldOnEveryFrameBetweenClampedKeys) {
  for (const char* file : {"cmu_02_01_walk.bvh", "cmu_05_20_dance_daz.bvh",
                           "assimp_boxing_toes.bvh", "bandai1_kick_normal_001.bvh"}) {
    const Loaded l = Shared(file);
    const double arm = ArmLength(l, 1);
    ConstraintSet set;
    int index = 0;
    const int m = l.clip.num_frames / 2;
    skeleton::Pose pose;
    for (int f : {m - 6, m, m + 6}) {
      skeleton::ComputePose(l.skeleton, l.clip.Frame(f), &pose);
      const Vec3 s = P(pose, l.roles[Role::kRightShoulder]);
      const Vec3 w = P(pose, l.roles[Role::kRightWrist]);
      // 40% of the arm beyond the wrist, sideways and forwards by turns: the spine's limit binds.
      const Vec3 out =
          (w - s).normalized() + (f == m ? 0.8 : -0.8) * Vec3(0.3, 0.2, 0.9).normalized();
      set.constraints.push_back(MakeConstraint(index++, f, Effector::kRightHand,
                                               s + (0.4 * arm + (w - s).norm()) * out.normalized(),
                                               false, 12));
      set.constraints.push_back(
          MakeConstraint(index++, f + 2, Effector::kLeftFoot, Vec3(0, -0.08 * arm, 0), true, 12));
    }
    const Edited e = EditAndPose(l, set);
    EXPECT_EQ(LimitBreaks(l, e), "") << file;
  }
}

// Chains do not pin each other: a foot key whose hips adjustment lowers the body and a hand key
// three frames later: the hips stay moved at the hand's frame (one smooth displacement), the hand
// is solved on top of it and met, and the hips move no faster than the foot key asks.
TEST(Motion, AHipsAdjustmentIsOneDisplacementAndAHandKeyStandsOnIt) {
  const Loaded l = Shared("cmu_02_01_walk.bvh");
  const figure::BodyMeasures b = figure::Measure(l.skeleton, l.roles, l.clip.Frame(0));
  const double leg = b.upper_leg[1] + b.lower_leg[1];
  const int m = 110;
  const int k = 20;
  ConstraintSet set;
  set.constraints.push_back(
      MakeConstraint(0, m, Effector::kRightFoot, -0.15 * leg * b.up, true, k));
  set.constraints.push_back(
      MakeConstraint(1, m + 3, Effector::kRightHand, Vec3(0.05 * leg, 0, 0), true, k));
  const Edited e = EditAndPose(l, set);
  for (const auto& r : e.result.report.constraint_records) EXPECT_TRUE(r.met) << r.index;
  const int hips = l.roles[Role::kHips];
  const double at_m = (P(e.after[m], hips) - P(e.before[m], hips)).norm();
  const double at_hand = (P(e.after[m + 3], hips) - P(e.before[m + 3], hips)).norm();
  ASSERT_GT(at_m, 0.01 * leg);  // the foot key did move the hips
  // Not forced back to zero three frames later: a smooth bump of radius k changes by a few % there.
  EXPECT_GT(at_hand, 0.8 * at_m);
  // The hips' speed: at most 1.5 x the key's average rate (at_m / k) + 3 x the capture's.
  for (int f = m - k - 2; f < m + k + 2; ++f) {
    const double v = (P(e.After(f + 1), hips) - P(e.After(f), hips)).norm();
    const double cap = (P(e.Before(f + 1), hips) - P(e.Before(f), hips)).norm();
    EXPECT_LE(v, 3 * cap + 1.5 * at_m / k + 1e-6 * leg) << "frame " << f;
  }
}

// A head turn at m owns the chest there; a hand key 6 frames later stands on the chest the head's
// curve leaves at its frame instead of pinning it back to the capture.
TEST(Motion, AHandKeyNearAHeadTurnStandsOnTheChestCurve) {
  const Loaded l = Shared("cmu_02_01_walk.bvh");
  const double arm = ArmLength(l, 1);
  const int m = 150;
  const int k = 20;
  skeleton::Pose pose;
  skeleton::ComputePose(l.skeleton, l.clip.Frame(m), &pose);
  const int chest = l.roles[Role::kChest];
  ConstraintSet set;
  // The head moves forwards by 8% of the arm: the chest bends.
  Constraint head =
      MakeConstraint(0, m, Effector::kHead, Vec3(0, -0.02 * arm, 0.08 * arm), true, k);
  set.constraints.push_back(head);
  set.constraints.push_back(
      MakeConstraint(1, m + 6, Effector::kRightHand, Vec3(0.05 * arm, 0, 0), true, k));
  const Edited e = EditAndPose(l, set);
  for (const auto& r : e.result.report.constraint_records) {
    EXPECT_TRUE(r.met) << r.index << " " << r.status << " error " << r.error << " clamped "
                       << (r.clamped.empty() ? "" : r.clamped[0]);
  }
  const double at_m =
      RotAngle(Local(l, e.before[m], chest).transpose() * Local(l, e.after[m], chest));
  const double at_hand =
      RotAngle(Local(l, e.before[m + 6], chest).transpose() * Local(l, e.after[m + 6], chest));
  ASSERT_GT(at_m, 1.0 * kDegToRad);
  EXPECT_GT(at_hand, 0.5 * at_m);
  // The head's solve moved the chest, and its record says so.
  const std::vector<std::string>& adj = e.result.report.constraint_records[0].adjustments;
  EXPECT_NE(std::find(adj.begin(), adj.end(), "chest"), adj.end());
  // The chest's angular speed: within 3 x the capture's + 1.5 x the head key's average rate.
  for (int f = m - k - 2; f < m + k + 8; ++f) {
    const double v =
        RotAngle(Local(l, e.After(f), chest).transpose() * Local(l, e.After(f + 1), chest));
    const double cap =
        RotAngle(Local(l, e.Before(f), chest).transpose() * Local(l, e.Before(f + 1), chest));
    EXPECT_LE(v, 3 * cap + 1.5 * at_m / k + 1e-3 * kDegToRad) << "frame " << f;
  }
}

// Dense keys stay smooth: the hand traces a circle of 5% of the arm with a key on every frame, on a
// hanging and on a bent arm. Between (and at) keys no joint of the arm moves faster than 3x its
// captured speed + 1.5x the keys' own rate over the neighbouring frames + 0.2 deg/frame, and the
// wrist is on the circle at every key.
TEST(Motion, KeysOnEveryFrameAlongACircleStaySmooth) {
  for (const char* file : {"cmu_02_01_walk.bvh", "cmu_06_14_basketball_dribble_shoot.bvh",
                           "cmu_131_01_walk_3dsmax.bvh"}) {
    const Loaded l = Shared(file);
    const double arm = ArmLength(l, 0);
    const int w = 60;
    const int f0 = l.clip.num_frames / 3;
    const figure::Anatomy anatomy(l.skeleton, l.roles, l.clip.Frame(0));
    ConstraintSet set;
    std::vector<Vec3> path;
    skeleton::Pose pose;
    for (int f = f0; f <= f0 + w; ++f) {
      skeleton::ComputePose(l.skeleton, l.clip.Frame(f), &pose);
      const Mat3 ch = R(pose, l.roles[Role::kChest]);
      const double th = 2 * kPi * (f - f0) / w;
      path.push_back(P(pose, l.roles[Role::kLeftWrist]) +
                     0.05 * arm *
                         ((std::cos(th) - 1) * (ch * anatomy.chest_right()) +
                          std::sin(th) * (ch * anatomy.chest_up())));
      set.constraints.push_back(
          MakeConstraint(f - f0, f, Effector::kLeftHand, path.back(), false, 1));
    }
    const Edited e = EditAndPose(l, set);
    for (int f = f0; f <= f0 + w; ++f) {
      EXPECT_LT((P(e.After(f), l.roles[Role::kLeftWrist]) - path[static_cast<std::size_t>(f - f0)])
                    .norm(),
                testing::kPositionRel * arm)
          << file << " frame " << f;
    }
    for (Role role : {Role::kChest, Role::kLeftCollar, Role::kLeftShoulder, Role::kLeftElbow,
                      Role::kLeftWrist}) {
      const int j = l.roles[role];
      auto speed = [&](const std::vector<skeleton::Pose>& p, int f) {
        return RotAngle(Local(l, p[static_cast<std::size_t>(f)], j).transpose() *
                        Local(l, p[static_cast<std::size_t>(f + 1)], j));
      };
      auto disp = [&](int f) {
        return Mat3(Local(l, e.Before(f), j).transpose() * Local(l, e.After(f), j));
      };
      for (int f = f0 - 1; f < f0 + w + 1; ++f) {
        double cap = 0, ask = 0;
        for (int g = std::max(0, f - 2); g <= f + 2; ++g) cap = std::max(cap, speed(e.before, g));
        for (int g = std::max(0, f - 1); g <= f + 1; ++g)
          ask = std::max(ask, RotAngle(disp(g).transpose() * disp(g + 1)));
        EXPECT_LE(speed(e.after, f), 3 * cap + 1.5 * ask + 0.2 * kDegToRad)
            << file << " " << figure::RoleKey(role) << " frame " << f;
      }
    }
    EXPECT_EQ(LimitBreaks(l, e), "") << file;
  }
}

// A 10-degree head roll in place moves neither hand by more than 2% of the arm (the chest does not
// twist for a head goal: it only bends where the head moves).
TEST(Motion, AHeadRollInPlaceLeavesTheHands) {
  for (const char* file :
       {"cmu_02_01_walk.bvh", "cmu_05_20_dance_mb.bvh", "mixamorig_test_freebvh.bvh"}) {
    const Loaded l = Shared(file);
    const figure::Anatomy anatomy(l.skeleton, l.roles, l.clip.Frame(0));
    const int m = l.clip.num_frames / 2;
    skeleton::Pose pose;
    skeleton::ComputePose(l.skeleton, l.clip.Frame(m), &pose);
    const Vec3 fwd = R(pose, l.roles[Role::kChest]) * anatomy.chest_forward();
    Constraint c = MakeConstraint(0, m, Effector::kHead, Vec3::Zero(), true, 10);
    c.orientation = Quat(Eigen::AngleAxisd(10 * kDegToRad, fwd) * R(pose, l.roles[Role::kHead]));
    ConstraintSet set;
    set.constraints.push_back(c);
    const Edited e = EditAndPose(l, set);
    EXPECT_TRUE(e.result.report.constraint_records[0].met) << file;
    for (std::size_t f = 0; f < e.after.size(); ++f) {
      for (int side = 0; side < 2; ++side) {
        const int wrist = l.roles[side ? Role::kRightWrist : Role::kLeftWrist];
        EXPECT_LE((P(e.after[f], wrist) - P(e.before[f], wrist)).norm(), 0.02 * ArmLength(l, side))
            << file << " frame " << f;
      }
    }
  }
}

// Honest reports: an elbow on the shoulder-wrist axis is ignored with a warning; a foot key that
// moves the hips names the unconstrained foot that moved with them; a frame whose limits needed
// holding is listed.
TEST(Motion, ReportsWarnWhatTheKeysDidNotAskFor) {
  const Loaded l = Shared("cmu_02_01_walk.bvh");
  const figure::BodyMeasures b = figure::Measure(l.skeleton, l.roles, l.clip.Frame(0));
  const double leg = b.upper_leg[1] + b.lower_leg[1];
  skeleton::Pose pose;
  skeleton::ComputePose(l.skeleton, l.clip.Frame(60), &pose);
  ConstraintSet set;
  Constraint hand = MakeConstraint(0, 60, Effector::kRightHand, Vec3(0, 0.5, 0), true, 10);
  const Vec3 s = P(pose, l.roles[Role::kRightShoulder]);
  const Vec3 w = P(pose, l.roles[Role::kRightWrist]) + Vec3(0, 0.5, 0);
  hand.elbow = s + 0.5 * (w - s);  // on the axis
  set.constraints.push_back(hand);
  set.constraints.push_back(
      MakeConstraint(1, 110, Effector::kRightFoot, -0.15 * leg * b.up, true, 20));
  const Edited e = EditAndPose(l, set);
  const auto& recs = e.result.report.constraint_records;
  ASSERT_EQ(recs[0].warnings.size(), 1u);
  EXPECT_NE(recs[0].warnings[0].find("elbow position lies on the shoulder-wrist axis"),
            std::string::npos);
  ASSERT_FALSE(recs[1].warnings.empty());
  EXPECT_NE(recs[1].warnings[0].find("unconstrained left_foot moves by up to"), std::string::npos)
      << recs[1].warnings[0];
  // Independent check of the warning's claim: the left ankle really moved.
  const int ankle = l.roles[Role::kLeftAnkle];
  EXPECT_GT((P(e.after[110], ankle) - P(e.before[110], ankle)).norm(), 1e-3 * leg);
}

// The summary counts the two ways to miss apart: a hand turned half way round about its forearm
// is held at the forearm's limit (limited), a hand three arms away is out of reach (unreachable).
TEST(Motion, TheSummaryCountsLimitedAndUnreachableApart) {
  const Loaded l = Shared("cmu_02_01_walk.bvh");
  skeleton::Pose pose;
  skeleton::ComputePose(l.skeleton, l.clip.Frame(60), &pose);
  const int elbow = l.roles[Role::kRightElbow];
  const int wrist = l.roles[Role::kRightWrist];
  ConstraintSet set;
  Constraint turned = MakeConstraint(0, 60, Effector::kRightHand, Vec3::Zero(), true, 10);
  turned.orientation =
      Quat(Eigen::AngleAxisd(kPi, (P(pose, wrist) - P(pose, elbow)).normalized()) * R(pose, wrist));
  set.constraints.push_back(turned);
  set.constraints.push_back(
      MakeConstraint(1, 60, Effector::kLeftHand, Vec3(3 * ArmLength(l, 0), 0, 0), true, 10));
  const Edited e = EditAndPose(l, set);
  const report::Report& r = e.result.report;
  EXPECT_EQ(r.constraint_records[0].status, "limited");
  EXPECT_EQ(r.constraint_records[1].status, "unreachable");
  EXPECT_EQ(r.met, 0);
  EXPECT_EQ(r.limited, 1);
  EXPECT_EQ(r.unreachable, 1);
  EXPECT_EQ(r.constraint_records[0].window_first, 50);
  EXPECT_EQ(r.constraint_records[0].window_last, 70);
}

// Near full reach the soft-reach option removes the elbow's snap: a hand pulled along its arm past
// full reach and back, with a key on every frame, opens the elbow more slowly, at a key error of at
// most 0.37 x the soft band (ik/arm.h step 2).
TEST(Motion, SoftReachRemovesTheElbowSnapAtAKnownCost) {
  const Loaded l = Shared("cmu_02_01_walk.bvh");
  const double arm = ArmLength(l, 1);
  const int f0 = 150;
  const int w = 60;
  ConstraintSet set;
  skeleton::Pose pose;
  std::vector<Vec3> targets;
  for (int f = f0; f <= f0 + w; ++f) {
    skeleton::ComputePose(l.skeleton, l.clip.Frame(f), &pose);
    const Vec3 s = P(pose, l.roles[Role::kRightShoulder]);
    const Vec3 wr = P(pose, l.roles[Role::kRightWrist]);
    targets.push_back(wr + 0.1 * arm * std::sin(kPi * (f - f0) / w) * (wr - s).normalized());
    set.constraints.push_back(
        MakeConstraint(f - f0, f, Effector::kRightHand, targets.back(), false, 1));
  }
  const int elbow = l.roles[Role::kRightElbow];
  auto worst_speed = [&](const Edited& e) {
    double v = 0;
    for (int f = f0; f < f0 + w; ++f)
      v = std::max(
          v, RotAngle(Local(l, e.After(f), elbow).transpose() * Local(l, e.After(f + 1), elbow)));
    return v;
  };
  const Edited hard = EditAndPose(l, set);
  EditOptions soft;
  soft.soft_reach = 0.05;
  const Edited smooth = EditAndPose(l, set, soft);
  EXPECT_LT(worst_speed(smooth), 0.6 * worst_speed(hard))
      << worst_speed(smooth) * kRadToDeg << " vs " << worst_speed(hard) * kRadToDeg << " deg/frame";
  for (const auto& r : smooth.result.report.constraint_records) {
    EXPECT_LE(r.error, 0.37 * 0.05 * arm + 1e-9 * arm) << r.frame;
    EXPECT_TRUE(r.met) << r.frame << " " << r.status << " error " << r.error << " "
                       << (r.warnings.empty() ? "" : r.warnings[0]);  // against the softened target
  }
}

}  // namespace
}  // namespace mwarp::edit
