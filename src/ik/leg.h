// Analytic 7-DOF leg IK (hip 3, knee 1, ankle 3): the two-bone core (two_bone.h) with the
// conventions of arm.h: world-space geometry on the frame's pose, the knee's bend applied about its
// hinge on top of the captured knee rotation, limits (limits.h) widened to include the captured
// value, untouched joints bit for bit, the result a list of new local rotations (chain.h).
//
// Steps: (1) R = |goal - hip|; outside [d_min, LL + LU] (d_min from the knee limit) the leg cannot
// reach: the caller may move the root (root.h) and solve again; the solver itself points the leg
// at the goal (`unreachable`). With `soft_reach` s > 0 a goal within s x (LU + LL) of full reach is
// approached smoothly (as for the arm). (2) Knee bend from the law of cosines. (3) Knee direction
// as captured: the captured knee's direction from the hip -> ankle axis, carried to the new axis by
// the least rotation, so the knee keeps pointing where it pointed. A nearly straight captured knee
// (bent less than kSettledKneeDeg) has no direction of its own: its bend plane is capture noise
// that turns by tens of degrees between two frames of a stance (a 40-degree knee swivel in one
// frame on cmu_131_01 over bumps). The solve then starts from the knee bent about the rig's hinge
// (anatomy.h; a swing of the lower bone at the knee, no twist), fully below kStraightKneeDeg,
// blended smoothly up to kSettledKneeDeg, so direction and hinge are continuous from frame to
// frame and the rig's flexion side is kept (also for a slightly hyperextended capture). (4) Hip:
// the rotation putting knee and ankle in place, then held within the hip's cone and twist limits.
// (5) Ankle: the foot's world orientation is the goal's, else the captured one (a planted foot
// stays flat), within the ankle's dorsi- and plantar-flexion limits.
#pragma once

#include <array>
#include <optional>
#include <span>

#include "core/types.h"
#include "figure/anatomy.h"
#include "figure/figure.h"
#include "figure/limits.h"
#include "ik/chain.h"

namespace mwarp::ik {

// Step 3: below this captured knee bend (degrees from straight) the solve's knee is the rig's
// hinge at that bend; above kSettledKneeDeg the captured knee; between, a smooth blend.
inline constexpr double kStraightKneeDeg = 5.0;
inline constexpr double kSettledKneeDeg = 15.0;

struct LegGoal {
  // Ankle target. World frame, file units. No default.
  Vec3 p_world_ankle = Vec3::Zero();
  // Foot (ankle joint) world orientation world_R_ankle, unit quaternion. nullopt: `free_foot`.
  std::optional<Quat> world_R_ankle;
  // Without world_R_ankle: the foot keeps its captured world orientation (kWorld, the default: a
  // planted foot stays flat) or its orientation relative to the shank (kParent).
  FreeEnd free_foot = FreeEnd::kWorld;
  // Soft reach: share of the leg's length, in [0, 0.5]; 0 = off (goals exact).
  double soft_reach = 0.0;
};

// The captured leg at one frame. Index k: 0 hip, 1 knee, 2 ankle.
struct LegFrame {
  Mat3 world_R_hip_parent;  // world orientation of the hip's parent
  Mat3 world_R_hips;        // world orientation of the pelvis joint
  Mat3 parent_R_joint[3];   // captured local rotations
  // The knee rotation the solve bends on top of: the captured one, or for a nearly straight knee
  // the captured one swung into the rig's hinge plane (step 3).
  Mat3 knee_base;
  Mat3 prev_R_parent[3];  // k >= 1: joint k-1 frame <- parent of joint k frame
  Vec3 prev_p_joint[3];   // k >= 1: joint k origin in joint k-1 frame
  Mat3 world_R_joint[3];  // captured world pose
  Vec3 p_world_joint[3];
  // The captured hip -> ankle axis and knee direction from it (unit, world; two_bone.h's
  // CapturedPole).
  Vec3 axis = -Vec3::UnitY();
  Vec3 pole = Vec3::UnitZ();
  figure::LimitAngles angles;  // this leg's captured limited angles
  figure::JointLimits
      limits;  // the solver's limits widened by `angles` (WidenedLimits): the solve's
};

class LegSolver {
 public:
  // Throws InputError("", 0, 0, msg) if hip, knee or ankle is unmapped, they are not a descendant
  // chain, one lacks three distinct rotation channels, or `limits` fails Validate(). `anatomy`
  // must outlive the solver.
  LegSolver(const figure::Figure& figure, figure::Side side);

  void Prepare(std::span<const double> frame, LegFrame* out) const;
  void Solve(const LegFrame& frame, const LegGoal& goal, ChainResult* out) const;
  ChainResult Solve(std::span<const double> frame, const LegGoal& goal) const;
  // Reach of the prepared leg: hip position (world) and the goal distances [d_min, d_max] from
  // it that the leg can meet (d_min from the knee limit widened by the captured knee).
  void Reach(const LegFrame& frame, Vec3* p_world_hip, double* d_min, double* d_max) const;

  figure::Side side() const { return side_; }
  const figure::Anatomy& anatomy() const { return *anatomy_; }
  const figure::JointLimits& limits() const { return limits_; }
  const std::array<int, 3>& chain() const { return chain_; }  // hip, knee, ankle
  int hips_joint() const { return hips_; }

 private:
  const figure::Anatomy* anatomy_;
  figure::Side side_;
  double mirror_;
  figure::JointLimits limits_;
  std::array<int, 3> chain_{};
  std::array<figure::Role, 3> chain_roles_{};
  int hips_ = -1;
  Vec3 hip_axis_p_;  // hip cone axis in the hips frame, this side
};

}  // namespace mwarp::ik
