// Shared helpers of the ik tests (arm, leg, head): independent FK checks on solver output.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "ik/ik.h"
#include "ik/swivel.h"
#include "ik_tolerances.h"
#include "skeleton/skeleton.h"

namespace mwarp::ik::test {

inline double Angle(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Rotation angle of r in [0, pi] (atan2 form: accurate near 0, unlike acos of the trace).
inline double RotAngle(const Mat3& r) {
  const Vec3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(skew.norm() / 2.0, (r.trace() - 1.0) / 2.0);
}

// Chain joint positions and orientations from a full, independent FK of `frame`.
struct ChainFk {
  Vec3 p[5];
  Mat3 r[5];
};
inline ChainFk Fk(const skeleton::Skeleton& s, const ArmSolver& solver,
                  std::span<const double> frame) {
  skeleton::Pose pose;
  skeleton::ComputePose(s, frame, &pose);
  ChainFk c;
  for (std::size_t k = 0; k < 5; ++k) {
    const auto j = static_cast<std::size_t>(solver.chain()[k]);
    c.p[k] = pose.p_world[j];
    c.r[k] = pose.world_R_joint[j];
  }
  return c;
}

// Realised swivel angle phi (radians) of a pose, measured from its FK.
inline double RealisedPhi(const ArmSolver& solver, const ChainFk& c) {
  const double mirror = solver.side() == Side::kRight ? 1.0 : -1.0;
  const Vec3 axis = (c.p[4] - c.p[2]).normalized();
  const SwivelFrame f =
      MakeSwivelFrame(axis, c.r[0] * solver.chest_up(), c.r[0] * solver.chest_forward(), mirror);
  return SwivelAngle(f, c.p[3] - c.p[2]);
}

// Every limit of the solver's limits, widened by the captured value (ik.h), checked on the
// output's FK. Empty when all hold.
inline std::string LimitViolations(const skeleton::Skeleton& s, const ArmSolver& solver,
                                   std::span<const double> captured,
                                   std::span<const double> output) {
  const JointLimits& l = solver.limits();
  const ChainFk a = Fk(s, solver, captured);
  const ChainFk b = Fk(s, solver, output);
  std::ostringstream out;
  auto interior = [](const ChainFk& c) { return Angle(c.p[2] - c.p[3], c.p[4] - c.p[3]); };
  const double min_int = std::min(l.elbow_interior_min, interior(a));
  if (interior(b) < min_int - kLimitRad) out << "elbow " << interior(b) << " < " << min_int << "; ";
  auto cone = [&](const ChainFk& c, const Vec3& dir_world, const Vec3& axis_rc) {
    return Angle(c.r[0].transpose() * dir_world, solver.AnatomicalToChest(axis_rc));
  };
  const double sh_a = cone(a, a.p[3] - a.p[2], l.shoulder.axis);
  const double sh_b = cone(b, b.p[3] - b.p[2], l.shoulder.axis);
  if (sh_b > std::max(l.shoulder.swing_max, sh_a) + kLimitRad) out << "shoulder " << sh_b << "; ";
  const double co_a = cone(a, a.p[2] - a.p[1], l.collar.axis);
  const double co_b = cone(b, b.p[2] - b.p[1], l.collar.axis);
  if (co_b > std::max(l.collar.swing_max, co_a) + kLimitRad) out << "collar " << co_b << "; ";
  const double wr_a = Angle(a.r[4] * solver.hand_axis(), a.p[4] - a.p[3]);
  const double wr_b = Angle(b.r[4] * solver.hand_axis(), b.p[4] - b.p[3]);
  if (wr_b > std::max(l.wrist_swing_max, wr_a) + kLimitRad) out << "wrist " << wr_b << "; ";
  auto chest_swing = [&](std::span<const double> f) {
    const Mat3 r = s.LocalRotation(solver.chain()[0], f);
    return Angle(solver.chest_up(), r * solver.chest_up());
  };
  const double ch_a = chest_swing(captured);
  const double ch_b = chest_swing(output);
  if (ch_b > std::max(l.chest_swing_max, ch_a) + kLimitRad) out << "chest " << ch_b << "; ";
  return out.str();
}

// Channels outside the chain joints' rotation channels must be bit-identical (any solver with
// chain()).
template <typename Solver>
std::string ChangedOutsideChain(const skeleton::Skeleton& s, const Solver& solver,
                                std::span<const double> a, std::span<const double> b) {
  std::vector<bool> chain(a.size(), false);
  for (int j : solver.chain()) {
    for (const auto& rc : s.joint(j).rotation_channels)
      chain[static_cast<std::size_t>(rc[1])] = true;
  }
  std::ostringstream out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!chain[i] && a[i] != b[i]) out << "channel " << i << " " << a[i] << " -> " << b[i] << "; ";
  }
  return out.str();
}

// The captured goal changes nothing (leg and head, issue 5), on every 20th frame of the clip:
// `solve(i, false)` (captured position, no orientation goal) gives frame i back bit for bit;
// `solve(i, true)` (with the captured orientation) moves no channel by more than kNoFlipDeg. Both
// must be `reached`. Call inside ASSERT_NO_FATAL_FAILURE: it stops at the first failure.
template <typename Solve>
void CheckCapturedGoalKeepsFrame(const bvh::Clip& clip, const std::string& name, Solve solve) {
  const int step = std::max(1, clip.num_frames / 20);
  for (int i = 0; i < clip.num_frames; i += step) {
    const std::string where = name + " frame " + std::to_string(i);
    auto r = solve(i, false);
    ASSERT_EQ(r.status, ChainStatus::kReached) << where;
    for (std::size_t k = 0; k < r.frame.size(); ++k) {
      ASSERT_EQ(r.frame[k], clip.Frame(i)[k]) << where << " channel " << k;
    }
    r = solve(i, true);
    ASSERT_EQ(r.status, ChainStatus::kReached) << where;
    for (std::size_t k = 0; k < r.frame.size(); ++k) {
      ASSERT_NEAR(r.frame[k], clip.Frame(i)[k], kNoFlipDeg) << where << " ch " << k;
    }
  }
}

inline bool IsReached(ArmStatus s) {
  return s == ArmStatus::kReached || s == ArmStatus::kReachedWithCollar ||
         s == ArmStatus::kReachedWithChest;
}

}  // namespace mwarp::ik::test
