// The root (hips) adjustment: the smallest move of the hips that brings every foot goal of a frame
// into its leg's reach (the paper: "hip joint need to be solved when and only when there are no
// solutions found"). World frame, file units.
#pragma once

#include <span>

#include "core/types.h"
#include "skeleton/skeleton.h"

namespace mwarp::ik {

struct LegReach {
  Vec3 p_world_hip = Vec3::Zero();   // hip joint, world, before the move
  Vec3 p_world_goal = Vec3::Zero();  // ankle goal, world
  double d_min = 0.0, d_max = 0.0;   // reachable goal distances from the hip (LegSolver::Reach)
};
struct RootAdjustment {
  bool needed = false;    // some goal was out of reach
  bool feasible = false;  // after the move every goal is in reach (within 1e-12 relative)
  // New world hip positions: p' = pivot + world_R_turn * (p - pivot) + translation.
  Vec3 translation = Vec3::Zero();
  Mat3 world_R_turn = Mat3::Identity();
  Vec3 pivot = Vec3::Zero();  // the hips joint, world
};
// Translation first: of the candidates (radial projections onto each goal's reach shell, 1e-9 of
// the reach inside it so that a fitted curve's rounding keeps the goal in reach, and the
// points of pairwise shell intersections nearest to no move), the shortest one that puts every
// hip within reach. When no translation can (the goals are farther apart, or closer, than the
// hips allow), the pelvis turns about `pivot` by the least rotation aligning the hip -> hip
// direction with the goal -> goal direction, and translation is tried again. Output finite.
RootAdjustment SolveRootAdjustment(std::span<const LegReach> legs, const Vec3& pivot);
// Writes an adjustment into the `hips` joint's position and rotation channels of `frame`
// (nearest Euler branch to `reference`). Returns false (frame unchanged) if the joint lacks
// position channels for a non-zero translation or rotation channels for a non-identity turn.
bool ApplyRootAdjustment(const skeleton::Skeleton& skeleton, int hips,
                         const RootAdjustment& adjustment, std::span<const double> reference,
                         std::span<double> frame);

}  // namespace mwarp::ik
