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
#include "clips.h"
#include "core/error.h"
#include "ik/ik.h"
#include "ik/swivel.h"
#include "ik_tolerances.h"

namespace mwarp::ik {
namespace {

using test::Fk;
using test::HumanClips;
using test::IsReached;

constexpr std::array<Side, 2> kSides = {Side::kLeft, Side::kRight};

TEST(ArmClips, EveryHumanClipIsCovered) {
  EXPECT_EQ(HumanClips().size(), test::kExpectedHumanClips);
}

// (a) Round trip: the arm pose of frame j is the goal at frame i.
TEST(ArmClips, RoundTripBetweenFramesMeetsTheBounds) {
  constexpr int kPairsPerSide = 1000;  // 2000 pairs per skeleton
  std::map<std::string, int> totals;
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (Side side : kSides) {
      const ArmSolver solver(s, c.roles, side, DefaultJointLimits(), c.clip.Frame(0));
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
        const ArmResult r = solver.Solve(c.clip.Frame(i), goal);
        const std::string where = c.name + " " + std::string(SideName(side)) +
                                  " i=" + std::to_string(i) + " j=" + std::to_string(j) +
                                  " status " + std::string(StatusName(r.status));
        ASSERT_EQ(r.frame.size(), static_cast<std::size_t>(s.num_channels()));
        for (double v : r.frame) ASSERT_TRUE(std::isfinite(v)) << where;
        const test::ChainFk out = Fk(s, solver, r.frame);
        const double len = r.arm_length;
        // The record tells the truth about the written channels.
        ASSERT_LT((out.p[4] - r.p_world_wrist).norm(), test::kPositionRel * len) << where;
        ASSERT_EQ(test::ChangedOutsideChain(s, solver, c.clip.Frame(i), r.frame), "") << where;
        ASSERT_EQ(test::LimitViolations(s, solver, c.clip.Frame(i), r.frame), "") << where;
        if (IsReached(r.status)) {
          ++reached;
          ASSERT_LE((out.p[4] - goal.p_world_wrist).norm(), test::kPositionRel * len) << where;
          const double ori = test::RotAngle(out.r[4].transpose() * goal_pose.r[4]) * kRadToDeg;
          ASSERT_LE(ori, test::kOrientationDeg) << where;
        } else {
          // Not reached must have a reason: a clamp, or a goal out of reach.
          ASSERT_TRUE(!r.clamped.empty() || r.status == ArmStatus::kUnreachable) << where;
        }
        ++totals[std::string(StatusName(r.status))];
        ++totals[c.name + " " + std::string(StatusName(r.status))];
      }
      // The same skeleton's own poses are mostly reachable; a low rate means a broken solver.
      EXPECT_GE(reached, kPairsPerSide / 2) << c.name << " " << SideName(side);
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
    for (Side side : kSides) {
      const ArmSolver solver(s, c.roles, side, DefaultJointLimits(), c.clip.Frame(0));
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
          const ArmResult r = solver.Solve(c.clip.Frame(i), goal);
          const std::string where = c.name + " " + std::string(SideName(side)) + " frame " +
                                    std::to_string(i) + (kind == 0 ? " far " : " near ") +
                                    std::string(StatusName(r.status));
          ++totals[std::string(kind == 0 ? "far " : "near ") + std::string(StatusName(r.status))];
          ASSERT_NE(r.status, ArmStatus::kReached) << where;
          ASSERT_TRUE(r.collar_moved || r.chest_moved) << where;
          ASSERT_EQ(test::LimitViolations(s, solver, c.clip.Frame(i), r.frame), "") << where;
          const test::ChainFk out = Fk(s, solver, r.frame);
          if (IsReached(r.status)) {
            ASSERT_LE((out.p[4] - goal.p_world_wrist).norm(), test::kPositionRel * r.arm_length)
                << where;
            // The collar/chest moved the shoulder: the captured shoulder could not have done it.
            ASSERT_GT((out.p[2] - cap.p[2]).norm(), 1e-9 * r.arm_length) << where;
          } else {
            // Unreachable may be pure geometry (e.g. a T-pose arm already in line with its
            // clavicle cannot reach 3% further by rotations); limited must name its clamp.
            ASSERT_TRUE(r.status == ArmStatus::kUnreachable || r.status == ArmStatus::kLimited)
                << where;
            if (r.status == ArmStatus::kLimited) {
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
    for (Side side : kSides) {
      const ArmSolver solver(s, c.roles, side, DefaultJointLimits(), c.clip.Frame(0));
      const int i = c.clip.num_frames / 2;
      const test::ChainFk cap = Fk(s, solver, c.clip.Frame(i));
      const double len = (cap.p[3] - cap.p[2]).norm() + (cap.p[4] - cap.p[3]).norm();
      const Vec3 dirs[] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, -1)};
      for (const Vec3& d : dirs) {
        ArmGoal goal;
        goal.p_world_wrist = cap.p[0] + 4.0 * len * d;
        const ArmResult r = solver.Solve(c.clip.Frame(i), goal);
        const std::string where = c.name + " " + std::string(SideName(side));
        ASSERT_EQ(r.status, ArmStatus::kUnreachable) << where;
        const test::ChainFk out = Fk(s, solver, r.frame);
        EXPECT_EQ(test::LimitViolations(s, solver, c.clip.Frame(i), r.frame), "") << where;
        const roles::Role shoulder_role =
            side == Side::kRight ? roles::Role::kRightShoulder : roles::Role::kLeftShoulder;
        if (std::find(r.clamped.begin(), r.clamped.end(), shoulder_role) != r.clamped.end()) {
          // Goal behind the shoulder's cone: the humerus is held on the cone's boundary.
          const double on_cone =
              test::Angle(out.r[0].transpose() * (out.p[3] - out.p[2]),
                          solver.AnatomicalToChest(solver.limits().shoulder.axis));
          const double cap_cone =
              test::Angle(cap.r[0].transpose() * (cap.p[3] - cap.p[2]),
                          solver.AnatomicalToChest(solver.limits().shoulder.axis));
          EXPECT_NEAR(on_cone, std::max(solver.limits().shoulder.swing_max, cap_cone), 1e-7);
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
                    test::kPositionRel * len)
            << where;
      }
      // Goal exactly on the shoulder: finite output and a clear status.
      ArmGoal on_shoulder;
      on_shoulder.p_world_wrist = cap.p[2];
      const ArmResult r = solver.Solve(c.clip.Frame(i), on_shoulder);
      for (double v : r.frame) ASSERT_TRUE(std::isfinite(v)) << c.name;
      EXPECT_NE(r.status, ArmStatus::kReached) << c.name;
      EXPECT_TRUE(std::isfinite(r.position_error));
    }
  }
  std::printf("  unreachable: %d straight towards the goal, %d held at the shoulder cone\n",
              straight, held);
  EXPECT_GT(straight, held);
}

// (d) Elbow override and both swivel modes: the realised phi (measured on the output's FK) is
// the mode's phi.
TEST(ArmClips, SwivelModesAndElbowOverrideRealiseTheirPhi) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (Side side : kSides) {
      const ArmSolver solver(s, c.roles, side, DefaultJointLimits(), c.clip.Frame(0));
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
        for (int mode = 0; mode < 3; ++mode) {
          ArmGoal g = goal;
          g.swivel = mode == 1 ? SwivelMode::kTable : SwivelMode::kRelative;
          if (mode == 2) g.p_world_elbow = cap.p[3] + 0.3 * (cap.p[3] - cap.p[0]);
          const ArmResult r = solver.Solve(c.clip.Frame(i), g);
          if (r.status != ArmStatus::kReached) continue;  // phi is only pure without adjustment
          const test::ChainFk out = Fk(s, solver, r.frame);
          const Vec3 u = (out.p[4] - out.p[2]).normalized();
          const Vec3 elbow_perp = (out.p[3] - out.p[2]) - (out.p[3] - out.p[2]).dot(u) * u;
          if (elbow_perp.norm() < 1e-3 * r.arm_length) continue;  // nearly straight: phi ill-posed
          const double realised = test::RealisedPhi(solver, out);
          const double beta_new = solver.HandRollOf(out.r[4], out.r[0]);
          double want = 0.0;
          if (mode == 0) {
            const Vec3 uc = (cap.p[4] - cap.p[2]).normalized();
            const Vec3 cap_perp = (cap.p[3] - cap.p[2]) - (cap.p[3] - cap.p[2]).dot(uc) * uc;
            if (cap_perp.norm() < 1e-3 * r.arm_length) continue;  // captured phi ill-posed
            const double beta_cap = solver.HandRollOf(cap.r[4], cap.r[0]);
            want = test::RealisedPhi(solver, cap) + TablePhi(beta_new) - TablePhi(beta_cap);
          } else if (mode == 1) {
            want = TablePhi(beta_new);
          } else {
            ASSERT_TRUE(r.elbow_from_goal);
            const SwivelFrame f =
                MakeSwivelFrame(u, out.r[0] * solver.chest_up(), out.r[0] * solver.chest_forward(),
                                side == Side::kRight ? 1.0 : -1.0);
            want = SwivelAngle(f, *g.p_world_elbow - out.p[2]);
          }
          const double diff = std::remainder(realised - want, 2.0 * kPi);
          // phi measured through an elbow ~LU*sin(alpha) off the axis: 1e-7 rad covers rounding.
          EXPECT_LT(std::abs(diff), 1e-7)
              << c.name << " " << SideName(side) << " mode " << mode << " i " << i;
          EXPECT_LT(std::abs(std::remainder(r.phi_deg * kDegToRad - want, 2.0 * kPi)), 1e-7);
          ++checked;
        }
      }
      EXPECT_GT(checked, 0) << c.name << " " << SideName(side);
    }
  }
}

// (f) No Euler flip: the captured goal changes no channel by more than 1e-9 degrees.
TEST(ArmClips, SolvingTheCapturedPoseChangesNothing) {
  for (const auto& c : HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    for (Side side : kSides) {
      const ArmSolver solver(s, c.roles, side, DefaultJointLimits(), c.clip.Frame(0));
      const int step = std::max(1, c.clip.num_frames / 200);
      for (int i = 0; i < c.clip.num_frames; i += step) {
        const test::ChainFk cap = Fk(s, solver, c.clip.Frame(i));
        for (bool with_orientation : {true, false}) {
          ArmGoal goal;
          goal.p_world_wrist = cap.p[4];
          if (with_orientation) goal.world_R_wrist = Quat(cap.r[4]);
          const ArmResult r = solver.Solve(c.clip.Frame(i), goal);
          ASSERT_EQ(r.status, ArmStatus::kReached) << c.name << " frame " << i;
          const auto f = c.clip.Frame(i);
          for (std::size_t k = 0; k < f.size(); ++k) {
            ASSERT_LE(std::abs(r.frame[k] - f[k]), test::kNoFlipDeg)
                << c.name << " " << SideName(side) << " frame " << i << " channel " << k;
          }
        }
      }
    }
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
  roles::RoleMap roles;
};
Synthetic MakeSynthetic(double forearm = 10.0) {
  Synthetic x;
  x.clip = bvh::Parse(SymmetricBvh(forearm), "symmetric.bvh");
  x.s = std::make_unique<skeleton::Skeleton>(x.clip, skeleton::DetectPositionPolicy(x.clip));
  x.roles = roles::DetectRoles(*x.s);
  return x;
}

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
  const ArmSolver right(*x.s, x.roles, Side::kRight, DefaultJointLimits(), x.clip.Frame(0));
  const ArmSolver left(*x.s, x.roles, Side::kLeft, DefaultJointLimits(), x.clip.Frame(0));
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
    gr.swivel = n % 2 ? SwivelMode::kTable : SwivelMode::kRelative;
    ArmGoal gl = gr;
    gl.p_world_wrist = m * gr.p_world_wrist;
    gl.world_R_wrist = Quat(m * gr.world_R_wrist->toRotationMatrix() * m);
    const ArmResult rr = right.Solve(f, gr);
    const ArmResult rl = left.Solve(f, gl);
    ++statuses[std::string(StatusName(rr.status))];
    ASSERT_EQ(rr.status, rl.status) << n;
    EXPECT_NEAR(rr.phi_deg, rl.phi_deg, 1e-6) << n;
    EXPECT_NEAR(rr.beta_deg, rl.beta_deg, 1e-6) << n;
    const test::ChainFk ro = Fk(*x.s, right, rr.frame);
    const test::ChainFk lo = Fk(*x.s, left, rl.frame);
    for (int k = 0; k < 5; ++k) {
      EXPECT_LT((lo.p[k] - m * ro.p[k]).norm(), test::kMirrorRel * rr.arm_length)
          << n << " joint " << k << " " << StatusName(rr.status);
      EXPECT_LT((lo.r[k] - m * ro.r[k] * m).norm(), test::kMirrorRel) << n << " joint " << k;
    }
  }
  for (const auto& [k, v] : statuses) std::printf("  mirror status %s: %d\n", k.c_str(), v);
  EXPECT_GT(statuses["reached"], 0);
  EXPECT_GT(statuses["reached_with_collar"] + statuses["reached_with_chest"], 0);
}

TEST(ArmSynthetic, ZeroLengthForearmIsDegenerate) {
  const Synthetic x = MakeSynthetic(0.0);
  const ArmSolver right(*x.s, x.roles, Side::kRight, DefaultJointLimits(), x.clip.Frame(0));
  ArmGoal g;
  g.p_world_wrist = Vec3(-10, 20, 5);
  const ArmResult r = right.Solve(x.clip.Frame(0), g);
  EXPECT_EQ(r.status, ArmStatus::kDegenerate);
  EXPECT_TRUE(std::equal(r.frame.begin(), r.frame.end(), x.clip.values.begin()));
  EXPECT_TRUE(std::isfinite(r.position_error));
}

TEST(ArmSynthetic, StraightCapturedArmBendsWithoutNaN) {
  const Synthetic x = MakeSynthetic();  // rest pose: both arms straight (T-pose)
  const ArmSolver right(*x.s, x.roles, Side::kRight, DefaultJointLimits(), x.clip.Frame(0));
  const test::ChainFk cap = Fk(*x.s, right, x.clip.Frame(0));
  ArmGoal g;
  g.p_world_wrist = cap.p[2] + Vec3(-8, -10, 6);
  const ArmResult r = right.Solve(x.clip.Frame(0), g);
  ASSERT_EQ(r.status, ArmStatus::kReached) << StatusName(r.status);
  const test::ChainFk out = Fk(*x.s, right, r.frame);
  EXPECT_LT((out.p[4] - g.p_world_wrist).norm(), test::kPositionRel * r.arm_length);
  // Captured hand orientation kept.
  EXPECT_LT(test::RotAngle(out.r[4].transpose() * cap.r[4]) * kRadToDeg, test::kOrientationDeg);
}

TEST(ArmSynthetic, MissingRoleOrBadLimitsThrow) {
  const Synthetic x = MakeSynthetic();
  roles::RoleMap broken = x.roles;
  broken[roles::Role::kRightElbow] = -1;
  EXPECT_THROW(ArmSolver(*x.s, broken, Side::kRight, DefaultJointLimits(), x.clip.Frame(0)),
               InputError);
  JointLimits bad;
  bad.elbow_interior_min = -1;
  EXPECT_THROW(ArmSolver(*x.s, x.roles, Side::kRight, bad, x.clip.Frame(0)), InputError);
}

}  // namespace
}  // namespace mwarp::ik
