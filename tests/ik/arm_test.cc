// Issue 3 tests (a)-(f) of the analytic arm solver on every human clip of ../shared/mocap, plus
// synthetic skeletons for mirror symmetry and degenerate chains.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include "arm_support.h"
#include "bvh/bvh.h"
#include "core/error.h"
#include "ik/ik.h"
#include "ik/swivel.h"
#include "support/human_clips.h"
#include "support/tolerances.h"

namespace mwarp::ik {
namespace {

using test::Fk;
using test::IsReached;
using testing::HumanClips;

constexpr std::array<figure::Side, 2> kSides = {figure::Side::kLeft, figure::Side::kRight};

TEST(ArmClips, EveryHumanClipIsCovered) {
  EXPECT_EQ(HumanClips().size(), testing::kExpectedHumanClips);
}

// (a) Round trip: the arm pose of frame j is the goal at frame i.
TEST(ArmClips, RoundTripBetweenFramesMeetsTheBounds) {
  constexpr int kPairsPerSide = 1000;  // 2000 pairs per skeleton
  std::map<std::string, int> totals;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (figure::Side side : kSides) {
      const ArmSolver solver(*c.figure, side);
      std::mt19937 rng(42);
      std::uniform_int_distribution<int> pick(0, c.clip.num_frames - 1);
      int reached = 0;
      for (int n = 0; n < kPairsPerSide; ++n) {
        const int i = pick(rng);
        const int j = pick(rng);
        // Frame j's hand relative to its chest, carried onto frame i's chest (world goals from
        // another frame would mostly be out of reach in clips where the figure walks away).
        const test::ChainFk pose_i = Fk(s, solver, c.clip.Frame(i));
        const test::ChainFk pose_j = Fk(s, solver, c.clip.Frame(j));
        const Mat3 carry = pose_i.r[0] * pose_j.r[0].transpose();
        test::ChainFk goal_pose;
        goal_pose.p[4] = pose_i.p[0] + carry * (pose_j.p[4] - pose_j.p[0]);
        goal_pose.r[4] = carry * pose_j.r[4];
        ArmGoal goal;
        goal.p_world_wrist = goal_pose.p[4];
        goal.world_R_wrist = Quat(goal_pose.r[4]);
        const ChainResult r = solver.Solve(c.clip.Frame(i), goal);
        const std::string where = c.name + " " + std::string(figure::SideName(side)) +
                                  " i=" + std::to_string(i) + " j=" + std::to_string(j) +
                                  " status " + std::string(StatusName(r.status));
        const std::vector<double> rf = test::Applied(s, r, c.clip.Frame(i));
        for (double v : rf) ASSERT_TRUE(std::isfinite(v)) << where;
        const test::ChainFk out = Fk(s, solver, rf);
        const double len = r.chain_length;
        // The record tells the truth about the written channels.
        ASSERT_LT((out.p[4] - r.p_world_end).norm(), testing::kPositionRel * len) << where;
        ASSERT_EQ(test::ChangedOutsideChain(s, solver, c.clip.Frame(i), rf), "") << where;
        ASSERT_EQ(test::LimitViolations(*c.anatomy, solver.limits(), c.clip.Frame(i), rf), "")
            << where;
        if (IsReached(r.status)) {
          ++reached;
          ASSERT_LE((out.p[4] - goal.p_world_wrist).norm(), testing::kPositionRel * len) << where;
          const double ori = test::RotAngle(out.r[4].transpose() * goal_pose.r[4]) * kRadToDeg;
          ASSERT_LE(ori, testing::kOrientationDeg) << where;
        } else {
          // Not reached must have a reason: a clamp, or a goal out of reach.
          ASSERT_TRUE(!r.clamped.empty() || r.status == SolveStatus::kUnreachable) << where;
        }
        ++totals[std::string(StatusName(r.status))];
        ++totals[c.name + " " + std::string(StatusName(r.status))];
      }
      // The same skeleton's own poses are mostly reachable; a low rate means a broken solver.
      EXPECT_GE(reached, kPairsPerSide / 2) << c.name << " " << figure::SideName(side);
    }
  }
  for (const auto& [k, v] : totals) std::printf("  round trip status %s: %d\n", k.c_str(), v);
}

// (b) Goals just beyond reach and too close: collar and/or chest move, within their limits, and
// the goal is met.
TEST(ArmClips, JustBeyondReachAndTooCloseUseCollarAndChest) {
  std::map<std::string, int> totals;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (figure::Side side : kSides) {
      const ArmSolver solver(*c.figure, side);
      const int step = std::max(1, c.clip.num_frames / 40);
      for (int i = 0; i < c.clip.num_frames; i += step) {
        const test::ChainFk cap = Fk(s, solver, c.clip.Frame(i));
        const double lu = (cap.p[3] - cap.p[2]).norm();
        const double ll = (cap.p[4] - cap.p[3]).norm();
        const Vec3 dir = (cap.p[4] - cap.p[2]).normalized();
        // The too-close radius of the elbow limit, widened by a captured elbow already closer.
        const double min_interior =
            std::min(30.25 * kDegToRad, test::Angle(cap.p[2] - cap.p[3], cap.p[4] - cap.p[3]));
        const double d_min = std::sqrt(lu * lu + ll * ll - 2 * lu * ll * std::cos(min_interior));
        for (int kind = 0; kind < 2; ++kind) {
          ArmGoal goal;
          // 3% beyond the straight arm, or at 80% of the too-close radius.
          goal.p_world_wrist = cap.p[2] + (kind == 0 ? 1.03 * (lu + ll) : 0.8 * d_min) * dir;
          const ChainResult r = solver.Solve(c.clip.Frame(i), goal);
          const std::string where = c.name + " " + std::string(figure::SideName(side)) + " frame " +
                                    std::to_string(i) + (kind == 0 ? " far " : " near ") +
                                    std::string(StatusName(r.status));
          ++totals[std::string(kind == 0 ? "far " : "near ") + std::string(StatusName(r.status))];
          ASSERT_NE(r.status, SolveStatus::kReached) << where;
          ASSERT_TRUE(r.collar_moved || r.chest_moved) << where;
          const std::vector<double> rf = test::Applied(s, r, c.clip.Frame(i));
          ASSERT_EQ(test::LimitViolations(*c.anatomy, solver.limits(), c.clip.Frame(i), rf), "")
              << where;
          const test::ChainFk out = Fk(s, solver, rf);
          if (IsReached(r.status)) {
            ASSERT_LE((out.p[4] - goal.p_world_wrist).norm(),
                      testing::kPositionRel * r.chain_length)
                << where;
            // The collar/chest moved the shoulder: the captured shoulder could not have done it.
            ASSERT_GT((out.p[2] - cap.p[2]).norm(), 1e-9 * r.chain_length) << where;
          } else {
            // Unreachable may be pure geometry (e.g. a T-pose arm already in line with its
            // clavicle cannot reach 3% further by rotations); limited must name its clamp.
            ASSERT_TRUE(r.status == SolveStatus::kUnreachable || r.status == SolveStatus::kLimited)
                << where;
            if (r.status == SolveStatus::kLimited) {
              ASSERT_FALSE(r.clamped.empty()) << where;
            }
          }
        }
      }
    }
  }
  for (const auto& [k, v] : totals) std::printf("  adjustment status %s: %d\n", k.c_str(), v);
  EXPECT_GT(totals["far reached_with_collar"] + totals["far reached_with_chest"], 0);
  EXPECT_GT(totals["near reached_with_collar"] + totals["near reached_with_chest"], 0);
}

// (c) Far out of reach: `unreachable`, best effort = straight arm pointing at the goal.
TEST(ArmClips, UnreachableGoalGivesStraightArmTowardsIt) {
  int held = 0;
  int straight = 0;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (figure::Side side : kSides) {
      const ArmSolver solver(*c.figure, side);
      const int i = c.clip.num_frames / 2;
      const test::ChainFk cap = Fk(s, solver, c.clip.Frame(i));
      const double len = (cap.p[3] - cap.p[2]).norm() + (cap.p[4] - cap.p[3]).norm();
      const Vec3 dirs[] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, -1)};
      for (const Vec3& d : dirs) {
        ArmGoal goal;
        goal.p_world_wrist = cap.p[0] + 4.0 * len * d;
        const ChainResult r = solver.Solve(c.clip.Frame(i), goal);
        const std::string where = c.name + " " + std::string(figure::SideName(side));
        ASSERT_EQ(r.status, SolveStatus::kUnreachable) << where;
        const std::vector<double> rf = test::Applied(s, r, c.clip.Frame(i));
        const test::ChainFk out = Fk(s, solver, rf);
        EXPECT_EQ(test::LimitViolations(*c.anatomy, solver.limits(), c.clip.Frame(i), rf), "")
            << where;
        const figure::Role shoulder_role = side == figure::Side::kRight
                                               ? figure::Role::kRightShoulder
                                               : figure::Role::kLeftShoulder;
        if (r.clamped.contains(shoulder_role)) {
          // Goal behind the shoulder's cone: the humerus is held on the cone's boundary; or the
          // upper arm's twist is held at its limit.
          const double on_cone =
              test::Angle(out.r[0].transpose() * (out.p[3] - out.p[2]),
                          solver.anatomy().ChestDirection(solver.limits().shoulder.axis, side));
          const double cap_cone =
              test::Angle(cap.r[0].transpose() * (cap.p[3] - cap.p[2]),
                          solver.anatomy().ChestDirection(solver.limits().shoulder.axis, side));
          const double twist =
              c.anatomy->HumeralTwist(side, out.r[0], out.r[2], out.p[2], out.p[3]);
          const double cap_twist =
              c.anatomy->HumeralTwist(side, cap.r[0], cap.r[2], cap.p[2], cap.p[3]);
          const figure::JointLimits& l = solver.limits();
          const bool twist_held =
              std::abs(twist - std::max(l.humeral_twist_max, cap_twist)) < 1e-7 ||
              std::abs(twist - std::min(l.humeral_twist_min, cap_twist)) < 1e-7;
          EXPECT_TRUE(std::abs(on_cone - std::max(l.shoulder.swing_max, cap_cone)) < 1e-7 ||
                      twist_held)
              << where << " cone " << on_cone << " twist " << twist;
          ++held;
          continue;
        }
        ++straight;
        // Straight arm (interior 180 deg) whose wrist lies on the shoulder -> goal line.
        const double interior = test::Angle(out.p[2] - out.p[3], out.p[4] - out.p[3]);
        EXPECT_NEAR(interior, kPi, 1e-6) << where;
        const Vec3 to_goal = (goal.p_world_wrist - out.p[2]).normalized();
        EXPECT_LT(test::Angle(out.p[4] - out.p[2], to_goal), 1e-6) << where;
        EXPECT_NEAR(r.position_error, (goal.p_world_wrist - out.p[2]).norm() - len,
                    testing::kPositionRel * len)
            << where;
      }
      // Goal exactly on the shoulder: finite output and a clear status.
      ArmGoal on_shoulder;
      on_shoulder.p_world_wrist = cap.p[2];
      const ChainResult r = solver.Solve(c.clip.Frame(i), on_shoulder);
      for (double v : test::Applied(s, r, c.clip.Frame(i))) ASSERT_TRUE(std::isfinite(v)) << c.name;
      EXPECT_NE(r.status, SolveStatus::kReached) << c.name;
      EXPECT_TRUE(std::isfinite(r.position_error));
    }
  }
  std::printf("  unreachable: %d straight towards the goal, %d held at the shoulder cone\n",
              straight, held);
  EXPECT_GT(straight, held);
}

// (d) Elbow override and the three swivel modes: the realised elbow direction (measured on the
// output's FK) is the mode's: keep = the captured elbow carried by the least rotation, relative =
// that turned by TablePhi(beta_new) - TablePhi(beta_captured), table = TablePhi(beta_new).
TEST(ArmClips, SwivelModesAndElbowOverrideRealiseTheirPhi) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (figure::Side side : kSides) {
      const ArmSolver solver(*c.figure, side);
      std::mt19937 rng(9);
      std::uniform_int_distribution<int> pick(0, c.clip.num_frames - 1);
      int checked = 0;
      for (int n = 0; n < 60; ++n) {
        const int i = pick(rng);
        const int j = pick(rng);
        const test::ChainFk cap = Fk(s, solver, c.clip.Frame(i));
        const test::ChainFk gp = Fk(s, solver, c.clip.Frame(j));
        // Move the goal wrist of frame i a little along the frame-j direction so both frames
        // matter but the goal stays reachable.
        ArmGoal goal;
        goal.p_world_wrist = cap.p[4] + 0.1 * (gp.p[4] - gp.p[2] - (cap.p[4] - cap.p[2]));
        goal.world_R_wrist = Quat(gp.r[4]);
        const Vec3 uc = (cap.p[4] - cap.p[2]).normalized();
        const Vec3 cap_perp = (cap.p[3] - cap.p[2]) - (cap.p[3] - cap.p[2]).dot(uc) * uc;
        for (int mode = 0; mode < 4; ++mode) {
          ArmGoal g = goal;
          g.swivel = mode == 1 ? SwivelMode::kRelative
                               : (mode == 2 ? SwivelMode::kTable : SwivelMode::kKeep);
          if (mode == 3) g.p_world_elbow = cap.p[3] + 0.3 * (cap.p[3] - cap.p[0]);
          const ChainResult r = solver.Solve(c.clip.Frame(i), g);
          // phi is pure only without adjustments and without a twist-limit swivel correction.
          if (r.status != SolveStatus::kReached || !r.clamped.empty()) continue;
          const test::ChainFk out = Fk(s, solver, test::Applied(s, r, c.clip.Frame(i)));
          const Vec3 u = (out.p[4] - out.p[2]).normalized();
          const Vec3 elbow_perp = (out.p[3] - out.p[2]) - (out.p[3] - out.p[2]).dot(u) * u;
          if (elbow_perp.norm() < 1e-3 * r.chain_length) continue;  // nearly straight: ill-posed
          // The captured elbow direction of an arm bent by less than 2 degrees is blended with
          // the rig hinge's (arm.h step 3): compare only clearly bent captured arms.
          if (mode < 2 && cap_perp.norm() < 0.05 * r.chain_length) continue;
          const double realised = test::RealisedPhi(solver, out);
          const SwivelFrame sf = MakeSwivelFrame(u, solver.Basis(out.r[0]));
          const double beta_new = solver.HandRollOf(out.r[4], out.r[0]);
          double want = 0.0;
          if (mode <= 1) {
            want = SwivelAngle(sf, CarryPole(uc, u, cap_perp.normalized()));
            if (mode == 1)
              want += TablePhi(beta_new) - TablePhi(solver.HandRollOf(cap.r[4], cap.r[0]));
          } else if (mode == 2) {
            want = TablePhi(beta_new);
          } else {
            ASSERT_TRUE(r.elbow_from_goal);
            want = SwivelAngle(sf, *g.p_world_elbow - out.p[2]);
          }
          const double diff = std::remainder(realised - want, 2.0 * kPi);
          // phi measured through an elbow ~LU*sin(alpha) off the axis: 1e-7 rad covers rounding.
          EXPECT_LT(std::abs(diff), 1e-7)
              << c.name << " " << figure::SideName(side) << " mode " << mode << " i " << i;
          EXPECT_LT(std::abs(std::remainder(r.phi_deg * kDegToRad - want, 2.0 * kPi)), 1e-7);
          ++checked;
        }
      }
      EXPECT_GT(checked, 0) << c.name << " " << figure::SideName(side);
    }
  }
}

// (f) No Euler flip: the captured goal changes no channel by more than 1e-9 degrees, and without
// an orientation goal changes no joint at all.
TEST(ArmClips, SolvingTheCapturedPoseChangesNothing) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (figure::Side side : kSides) {
      const ArmSolver solver(*c.figure, side);
      const int step = std::max(1, c.clip.num_frames / 200);
      for (int i = 0; i < c.clip.num_frames; i += step) {
        const test::ChainFk cap = Fk(s, solver, c.clip.Frame(i));
        for (bool with_orientation : {true, false}) {
          ArmGoal goal;
          goal.p_world_wrist = cap.p[4];
          if (with_orientation) goal.world_R_wrist = Quat(cap.r[4]);
          const ChainResult r = solver.Solve(c.clip.Frame(i), goal);
          ASSERT_EQ(r.status, SolveStatus::kReached) << c.name << " frame " << i;
          if (!with_orientation) {
            ASSERT_TRUE(r.rotations.empty()) << c.name << " frame " << i;
          }
          const auto f = c.clip.Frame(i);
          const std::vector<double> rf = test::Applied(s, r, f);
          for (std::size_t k = 0; k < f.size(); ++k) {
            ASSERT_LE(std::abs(rf[k] - f[k]), testing::kNoFlipDeg)
                << c.name << " " << figure::SideName(side) << " frame " << i << " channel " << k;
          }
        }
      }
    }
  }
}

// Continuous in the goal where it used to flip (issue 9): on arms hanging within 10 degrees of the
// chest's down axis, a 0.1% move of the wrist turns the upper arm by well under a degree and moves
// the elbow by at most ten times the wrist (the old chest-down swivel reference vanished there:
// 5% moves turned it by up to 176 degrees). A wrist moving along an arm bent by 10..15 degrees
// moves the elbow out by about the cotangent of half the bend times as much: up to 7.6.
TEST(ArmClips, ContinuousInTheGoalNearAHangingArm) {
  int checked = 0;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (figure::Side side : kSides) {
      const ArmSolver solver(*c.figure, side);
      std::mt19937 rng(21);
      std::normal_distribution<double> n(0.0, 1.0);
      for (int i = 0; i < c.clip.num_frames; i += 3) {
        const test::ChainFk cap = Fk(s, solver, c.clip.Frame(i));
        const Vec3 down = -(cap.r[0] * c.anatomy->chest_up());
        if (test::Angle(cap.p[4] - cap.p[2], down) > 10 * kDegToRad) continue;
        // Nearly straight arms are left out: there the elbow moves like the square root of the
        // reach given up (the snap soft reach removes), continuous but not a few times the wrist.
        if (test::Angle(cap.p[2] - cap.p[3], cap.p[4] - cap.p[3]) > 170 * kDegToRad) continue;
        const double len = (cap.p[3] - cap.p[2]).norm() + (cap.p[4] - cap.p[3]).norm();
        ArmGoal g;
        g.p_world_wrist = cap.p[4] + 1e-3 * len * Vec3(n(rng), n(rng), n(rng)).normalized();
        const ChainResult r = solver.Solve(c.clip.Frame(i), g);
        if (r.status != SolveStatus::kReached || !r.clamped.empty()) continue;
        const test::ChainFk out = Fk(s, solver, test::Applied(s, r, c.clip.Frame(i)));
        const std::string where =
            c.name + " " + std::string(figure::SideName(side)) + " frame " + std::to_string(i);
        EXPECT_LT(test::RotAngle(cap.r[2].transpose() * out.r[2]) * kRadToDeg, 1.0) << where;
        EXPECT_LT((out.p[3] - cap.p[3]).norm(), 10.0 * (out.p[4] - cap.p[4]).norm() + 1e-9 * len)
            << where;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 500);
}

// A hand turned 180 degrees about the forearm is beyond the forearm's twist (issue 9: it used to be
// `reached` with the wrist joint twisting 122 degrees): the twist is held at its limit and said so.
TEST(ArmClips, AHandTurnedHalfWayRoundIsHeldAtTheForearmLimit) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const ArmSolver solver(*c.figure, figure::Side::kRight);
    // A frame whose captured forearm is within 30 degrees of neutral (the limit widens to the
    // captured twist, so a capture already turned far can turn further).
    int i = -1;
    for (int f = 0; f < c.clip.num_frames && i < 0; ++f) {
      const test::ChainFk p = Fk(s, solver, c.clip.Frame(f));
      if (std::abs(c.anatomy->ForearmTwist(figure::Side::kRight, p.r[2], p.r[4], p.p[2], p.p[3],
                                           p.p[4])) < 30 * kDegToRad) {
        i = f;
      }
    }
    if (i < 0) continue;
    const test::ChainFk cap = Fk(s, solver, c.clip.Frame(i));
    ArmGoal g;
    g.p_world_wrist = cap.p[4];
    g.world_R_wrist = Quat(Eigen::AngleAxisd(kPi, (cap.p[4] - cap.p[3]).normalized()) * cap.r[4]);
    const ChainResult r = solver.Solve(c.clip.Frame(i), g);
    EXPECT_EQ(r.status, SolveStatus::kLimited) << c.name;
    EXPECT_TRUE(r.clamped.contains(figure::Role::kRightWrist)) << c.name;
    EXPECT_EQ(test::LimitViolations(*c.anatomy, solver.limits(), c.clip.Frame(i),
                                    test::Applied(s, r, c.clip.Frame(i))),
              "")
        << c.name;
  }
}

// A symmetric synthetic figure (CMU 3ds Max joint names, ZXY everywhere, Y up, facing +Z).
std::string SymmetricBvh(double forearm = 10.0) {
  auto arm = [&](const char* side, double sx) {
    char buf[1024];
    std::snprintf(
        buf, sizeof buf,
        "JOINT %sCollar\n{\nOFFSET %g 6 0.5\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        "JOINT %sShoulder\n{\nOFFSET %g 0.5 -0.3\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        "JOINT %sElbow\n{\nOFFSET %g 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        "JOINT %sWrist\n{\nOFFSET %g 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
        "End Site\n{\nOFFSET %g 0 0\n}\n}\n}\n}\n}\n",
        side, 1.5 * sx, side, 6.0 * sx, side, 11.0 * sx, side, forearm * sx, 4.0 * sx);
    return std::string(buf);
  };
  auto leg = [&](const char* side, double sx) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "JOINT %sHip\n{\nOFFSET %g -2 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
                  "JOINT %sKnee\n{\nOFFSET 0 -18 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
                  "JOINT %sAnkle\n{\nOFFSET 0 -17 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
                  "End Site\n{\nOFFSET 0 -2 4\n}\n}\n}\n}\n",
                  side, 4.0 * sx, side, side);
    return std::string(buf);
  };
  std::string t =
      "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\n"
      "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "JOINT Chest\n{\nOFFSET 0 10 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "JOINT Neck\n{\nOFFSET 0 12 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "JOINT Head\n{\nOFFSET 0 4 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "End Site\n{\nOFFSET 0 5 0\n}\n}\n}\n";
  t += arm("Left", 1.0) + arm("Right", -1.0) + "}\n" + leg("Left", 1.0) + leg("Right", -1.0);
  t += "}\nMOTION\nFrames: 1\nFrame Time: 0.1\n";
  const int channels = 6 + 3 * 17;  // chest, neck, head, 2 x 4 arm, 2 x 3 leg joints
  for (int i = 0; i < channels; ++i) t += i ? " 0" : "0";
  return t + "\n";
}

struct Synthetic {
  bvh::Clip clip;
  std::unique_ptr<skeleton::Skeleton> s;
  figure::RoleMap roles;
  std::unique_ptr<const figure::Figure> figure;  // points at `clip`: a Synthetic is not moved
  const figure::Anatomy* anatomy = nullptr;
  explicit Synthetic(double forearm)
      : clip(bvh::Parse(SymmetricBvh(forearm), "symmetric.bvh")),
        s(std::make_unique<skeleton::Skeleton>(clip, skeleton::DetectPositionPolicy(clip))),
        roles(figure::DetectRoles(*s)),
        figure(std::make_unique<const figure::Figure>(clip, *s, roles)),
        anatomy(&figure->anatomy()) {}
  Synthetic(const Synthetic&) = delete;
  Synthetic& operator=(const Synthetic&) = delete;
};
Synthetic MakeSynthetic(double forearm = 10.0) { return Synthetic(forearm); }

// Sets joint `name`'s ZXY angles (degrees).
void SetZxy(const Synthetic& x, std::vector<double>* f, const std::string& name, double z,
            double xr, double y) {
  const auto& rc = x.s->joint(x.s->Find(name)).rotation_channels;
  (*f)[static_cast<std::size_t>(rc[0][1])] = z;
  (*f)[static_cast<std::size_t>(rc[1][1])] = xr;
  (*f)[static_cast<std::size_t>(rc[2][1])] = y;
}

// (e) Mirror symmetry: mirrored frame and mirrored goals give mirrored solutions.
TEST(ArmSynthetic, LeftAndRightArmsAreMirrorImages) {
  const Synthetic x = MakeSynthetic();
  ASSERT_TRUE(x.roles.Missing().empty());
  const ArmSolver right(*x.figure, figure::Side::kRight);
  const ArmSolver left(*x.figure, figure::Side::kLeft);
  const Mat3 m = Vec3(-1, 1, 1).asDiagonal();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ang(-40, 40);
  std::uniform_real_distribution<double> off(-6, 6);
  std::map<std::string, int> statuses;
  for (int n = 0; n < 300; ++n) {
    std::vector<double> f(x.clip.values.begin(), x.clip.values.end());
    SetZxy(x, &f, "Chest", 0, ang(rng) / 2, 0);  // flexion only: mirror-symmetric
    const char* joints[] = {"Collar", "Shoulder", "Elbow", "Wrist"};
    for (const char* j : joints) {
      const double z = ang(rng), xr = ang(rng), y = ang(rng);
      SetZxy(x, &f, std::string("Right") + j, z, xr, y);
      SetZxy(x, &f, std::string("Left") + j, -z, xr, -y);  // M R M in ZXY
    }
    const test::ChainFk rc = Fk(*x.s, right, f);
    const test::ChainFk lc = Fk(*x.s, left, f);
    ASSERT_LT((lc.p[4] - m * rc.p[4]).norm(), 1e-9);  // the frame really is symmetric
    ArmGoal gr;
    gr.p_world_wrist = rc.p[4] + Vec3(off(rng), off(rng), off(rng)) * (n % 3 == 0 ? 3.0 : 1.0);
    gr.world_R_wrist =
        Quat(Eigen::AngleAxisd(ang(rng) * kDegToRad, Vec3(0.3, 1, 0.2).normalized()) * rc.r[4]);
    gr.swivel =
        n % 3 == 0 ? SwivelMode::kTable : (n % 3 == 1 ? SwivelMode::kRelative : SwivelMode::kKeep);
    ArmGoal gl = gr;
    gl.p_world_wrist = m * gr.p_world_wrist;
    gl.world_R_wrist = Quat(m * gr.world_R_wrist->toRotationMatrix() * m);
    const ChainResult rr = right.Solve(f, gr);
    const ChainResult rl = left.Solve(f, gl);
    ++statuses[std::string(StatusName(rr.status))];
    ASSERT_EQ(rr.status, rl.status) << n;
    EXPECT_NEAR(rr.phi_deg, rl.phi_deg, 1e-6) << n;
    EXPECT_NEAR(rr.beta_deg, rl.beta_deg, 1e-6) << n;
    const test::ChainFk ro = Fk(*x.s, right, test::Applied(*x.s, rr, f));
    const test::ChainFk lo = Fk(*x.s, left, test::Applied(*x.s, rl, f));
    for (int k = 0; k < 5; ++k) {
      EXPECT_LT((lo.p[k] - m * ro.p[k]).norm(), testing::kMirrorRel * rr.chain_length)
          << n << " joint " << k << " " << StatusName(rr.status);
      EXPECT_LT((lo.r[k] - m * ro.r[k] * m).norm(), testing::kMirrorRel) << n << " joint " << k;
    }
  }
  for (const auto& [k, v] : statuses) std::printf("  mirror status %s: %d\n", k.c_str(), v);
  EXPECT_GT(statuses["reached"], 0);
  EXPECT_GT(statuses["reached_with_collar"] + statuses["reached_with_chest"], 0);
}

TEST(ArmSynthetic, ZeroLengthForearmIsDegenerate) {
  const Synthetic x = MakeSynthetic(0.0);
  const ArmSolver right(*x.figure, figure::Side::kRight);
  ArmGoal g;
  g.p_world_wrist = Vec3(-10, 20, 5);
  const ChainResult r = right.Solve(x.clip.Frame(0), g);
  EXPECT_EQ(r.status, SolveStatus::kDegenerate);
  EXPECT_TRUE(r.rotations.empty());
  EXPECT_TRUE(std::isfinite(r.position_error));
}

// A straight captured arm bends about the rig's own hinge (anatomy.h), not about an axis the
// goal happens to suggest; a free hand keeps its orientation relative to the forearm (the
// default, FreeEnd::kParent) or in the world (kWorld) unless the wrist is held.
TEST(ArmSynthetic, StraightCapturedArmBendsAboutTheRigHinge) {
  const Synthetic x = MakeSynthetic();  // rest pose: both arms straight (T-pose)
  const ArmSolver right(*x.figure, figure::Side::kRight);
  const test::ChainFk cap = Fk(*x.s, right, x.clip.Frame(0));
  const double len = (cap.p[3] - cap.p[2]).norm() + (cap.p[4] - cap.p[3]).norm();
  for (const FreeEnd mode : {FreeEnd::kParent, FreeEnd::kWorld}) {
    int kept = 0;
    for (const Vec3& d : {Vec3(-8, -10, 6), Vec3(-12, 0, 5), Vec3(-10, -5, -3), Vec3(-14, 2, 0)}) {
      ArmGoal g;
      g.p_world_wrist = cap.p[2] + d;
      g.free_hand = mode;
      const ChainResult r = right.Solve(x.clip.Frame(0), g);
      ASSERT_EQ(r.status, SolveStatus::kReached) << StatusName(r.status);
      const test::ChainFk out = Fk(*x.s, right, test::Applied(*x.s, r, x.clip.Frame(0)));
      EXPECT_LT((out.p[4] - g.p_world_wrist).norm(), testing::kPositionRel * len);
      const Vec3 bend_axis =
          out.r[2].transpose() * (out.p[3] - out.p[2]).cross(out.p[4] - out.p[3]).normalized();
      EXPECT_LT((bend_axis - x.anatomy->elbow_hinge(figure::Side::kRight)).norm(), 1e-9)
          << d.transpose();
      if (!r.clamped.empty()) continue;
      ++kept;
      const Mat3 want = mode == FreeEnd::kParent ? Mat3(cap.r[3].transpose() * cap.r[4]) : cap.r[4];
      const Mat3 got = mode == FreeEnd::kParent ? Mat3(out.r[3].transpose() * out.r[4]) : out.r[4];
      EXPECT_LT(test::RotAngle(got.transpose() * want) * kRadToDeg, testing::kOrientationDeg)
          << d.transpose();
    }
    EXPECT_GT(kept, 0);
  }
}

TEST(ArmSynthetic, MissingRoleOrBadLimitsThrow) {
  const Synthetic x = MakeSynthetic();
  figure::RoleMap broken = x.roles;
  broken[figure::Role::kRightElbow] = -1;
  const figure::Figure broken_figure(x.clip, *x.s, broken);
  EXPECT_THROW(ArmSolver(broken_figure, figure::Side::kRight), InputError);
  figure::JointLimits bad;
  bad.elbow_interior_min = -1;
  const figure::Figure bad_limits(x.clip, *x.s, x.roles, bad);
  EXPECT_THROW(ArmSolver(bad_limits, figure::Side::kRight), InputError);
}

}  // namespace
}  // namespace mwarp::ik
