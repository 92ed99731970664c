// The generic two-bone core of every chain solver: a root joint (3 DOF: shoulder, hip, chest),
// a middle hinge joint (1 DOF: elbow, knee, neck) and an end joint (wrist, ankle, head) whose
// position is the goal. Pure geometry in world space, no skeleton, no I/O.
//
//            root R ●──── a (upper bone, length LU) ────● middle M
//                    \                                 /
//                     \ d = |goal - R|                / b (lower bone, length LL)
//                      \                             /
//                       ●  goal G  ●────────────────●  end
//
// The middle joint stays on the "circle" of positions that keep both bone lengths: centre on the
// R-G axis u, normal u, at distance LU*cos(alpha) from R, radius LU*sin(alpha). The caller says
// where on that circle by a `pole` direction (perpendicular to u after projection) from the
// centre towards the wanted middle-joint position (see swivel.h for phi <-> pole).
//
// Conventions: rotations act on column vectors, world_R_root maps root-frame vectors to world.
// The bend is a rotation about the hinge axis, post-multiplied in the middle joint's frame, so
// everything else about the captured middle rotation (e.g. the forearm's twist) survives:
//     new root_R_mid = root_R_mid * mid_R_bend.
// The hinge axis (HingeAxis) is the normal of the captured (a, b) plane: the only axis about which
// a bend sets the interior angle exactly. A straight captured limb (|a x b| <= 1e-9 LU LL) has no
// plane: it bends about the rig's own hinge (TwoBoneChain::rig_hinge, anatomy.h) when given, else
// so that, after the root turns by the least rotation that puts the middle joint in place, the
// hinge is tangent to the circle (n = pole x u, the normal of the plane through root, middle joint
// and goal).
#pragma once

#include "core/types.h"

namespace mwarp::ik {

struct TwoBoneChain {
  // Root joint origin, world frame, file units.
  Vec3 p_world_root = Vec3::Zero();
  // Captured world orientation of the root joint (world <- root). Orthonormal.
  Mat3 world_R_root = Mat3::Identity();
  // Middle joint origin in the root frame (the upper bone; LU = norm, > 0). Fixed while the root
  // turns (joints in between stay as captured).
  Vec3 root_p_mid = Vec3::Zero();
  // Captured middle joint orientation in the root frame (root <- mid), including any joints in
  // between. Orthonormal.
  Mat3 root_R_mid = Mat3::Identity();
  // End joint origin in the middle joint's frame (the lower bone; LL = norm, > 0).
  Vec3 mid_p_end = Vec3::Zero();
  // The rig's hinge of the middle joint (the elbow's or knee's flexion axis), root frame, unit;
  // zero: none (see the header comment).
  Vec3 rig_hinge = Vec3::Zero();
};

// The hinge the chain bends about, root frame, unit (header comment); zero for a straight limb
// without a rig hinge.
Vec3 HingeAxis(const TwoBoneChain& chain);

struct TwoBoneSolution {
  Mat3 world_R_root = Mat3::Identity();  // new root orientation (world <- root)
  Mat3 mid_R_bend = Mat3::Identity();    // hinge rotation in the middle frame (see header)
  Vec3 hinge_root = Vec3::UnitZ();       // unit hinge axis, root frame
  double bend = 0.0;                     // signed angle of mid_R_bend about the hinge, radians
  double interior_angle = 0.0;           // angle at the middle joint between bones, [0, pi] rad
  Vec3 p_world_mid = Vec3::Zero();       // achieved middle joint origin, world
  Vec3 p_world_end = Vec3::Zero();       // achieved end joint origin, world
  // True when d lay within [d_min, LU + LL] (relative slack 1e-12), so p_world_end == goal to
  // rounding. False: the limb points at the goal with d clamped to that range (best effort).
  bool in_reach = false;
};

// Solves the chain for `p_world_goal`. `pole_world` is projected perpendicular to the R-G axis;
// if that leaves (almost) nothing, a deterministic perpendicular is used. `min_interior`
// (radians, in [0, pi]) is the smallest allowed angle at the middle joint, which sets
// d_min = sqrt(LU^2 + LL^2 - 2 LU LL cos(min_interior)). Requires LU > 0 and LL > 0 (the callers
// report zero-length bones as a status before calling). Output is always finite.
TwoBoneSolution SolveTwoBone(const TwoBoneChain& chain, const Vec3& p_world_goal,
                             const Vec3& pole_world, double min_interior);

// Unit direction from the circle's centre to the captured middle joint, perpendicular to the
// axis root -> captured end, world. For a straight captured limb: the direction the rig's hinge
// bends the middle joint to (a x n, the limit of the captured direction of a limb bent a little
// about n); zero without a rig hinge.
Vec3 CapturedPole(const TwoBoneChain& chain);

}  // namespace mwarp::ik
