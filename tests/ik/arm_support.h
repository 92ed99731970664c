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
#include "skeleton/skeleton.h"
#include "support/tolerances.h"

namespace mwarp::ik::test {

inline double Angle(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Rotation angle of r in [0, pi] (atan2 form: accurate near 0, unlike acos of the trace).
inline double RotAngle(const Mat3& r) {
  const Vec3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(skew.norm() / 2.0, (r.trace() - 1.0) / 2.0);
}

// The frame with a result's rotations written into it (nearest Euler branch to the frame).
inline std::vector<double> Applied(const skeleton::Skeleton& s, const ChainResult& r,
                                   std::span<const double> frame) {
  std::vector<double> out(frame.begin(), frame.end());
  ApplyRotations(s, r, frame, out);
  return out;
}

// Chain joint positions and orientations from a full, independent FK of `frame`.
struct ChainFk {
  Vec3 p[5];
  Mat3 r[5];
};
template <typename Solver>
ChainFk Fk(const skeleton::Skeleton& s, const Solver& solver, std::span<const double> frame) {
  skeleton::Pose pose;
  skeleton::ComputePose(s, frame, &pose);
  ChainFk c;
  for (std::size_t k = 0; k < solver.chain().size(); ++k) {
    const auto j = static_cast<std::size_t>(solver.chain()[k]);
    c.p[k] = pose.p_world[j];
    c.r[k] = pose.world_R_joint[j];
  }
  return c;
}

// Realised swivel angle phi (radians) of an arm pose, measured from its FK (swivel.h).
inline double RealisedPhi(const ArmSolver& solver, const ChainFk& c) {
  const Vec3 axis = (c.p[4] - c.p[2]).normalized();
  return SwivelAngle(MakeSwivelFrame(axis, solver.Basis(c.r[0])), c.p[3] - c.p[2]);
}

// Every joint limit (limits.h), widened by the captured frame, measured on an independent FK of
// the output. Empty when all hold.
inline std::string LimitViolations(const figure::Anatomy& anatomy,
                                   const figure::JointLimits& limits,
                                   std::span<const double> captured,
                                   std::span<const double> output) {
  skeleton::Pose a, b;
  skeleton::ComputePose(anatomy.skeleton(), captured, &a);
  skeleton::ComputePose(anatomy.skeleton(), output, &b);
  std::ostringstream out;
  for (const figure::LimitViolation& v : figure::CheckLimits(
           limits, anatomy.Measure(a, limits), anatomy.Measure(b, limits), testing::kLimitRad)) {
    out << v.angle << " side " << v.side << " by " << v.excess * kRadToDeg << " deg; ";
  }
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

// The captured goal changes nothing (every chain), on every 20th frame of the clip:
// `solve(i, false)` (captured position, no orientation goal) changes no joint at all;
// `solve(i, true)` (with the captured orientation) moves no channel by more than kNoFlipDeg. Both
// must be `reached`. Call inside ASSERT_NO_FATAL_FAILURE: it stops at the first failure.
template <typename Solve>
void CheckCapturedGoalKeepsFrame(const skeleton::Skeleton& s, const bvh::Clip& clip,
                                 const std::string& name, Solve solve) {
  const int step = std::max(1, clip.num_frames / 20);
  for (int i = 0; i < clip.num_frames; i += step) {
    const std::string where = name + " frame " + std::to_string(i);
    ChainResult r = solve(i, false);
    ASSERT_EQ(r.status, SolveStatus::kReached) << where;
    ASSERT_TRUE(r.rotations.empty()) << where << ": " << r.rotations.size() << " joints changed";
    r = solve(i, true);
    ASSERT_EQ(r.status, SolveStatus::kReached) << where;
    const std::vector<double> out = Applied(s, r, clip.Frame(i));
    for (std::size_t k = 0; k < out.size(); ++k) {
      ASSERT_NEAR(out[k], clip.Frame(i)[k], testing::kNoFlipDeg) << where << " ch " << k;
    }
  }
}

inline bool IsReached(SolveStatus s) {
  return s == SolveStatus::kReached || s == SolveStatus::kReachedWithCollar ||
         s == SolveStatus::kReachedWithChest;
}

}  // namespace mwarp::ik::test
