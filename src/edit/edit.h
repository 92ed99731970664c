// The editing pipeline of `mwarp edit`: constraints -> IK at each constrained frame ->
// per-channel displacement points -> multilevel B-spline displacement curves -> edited motion,
// plus the report, whose errors are measured by FK of the edited values (the exact doubles the
// writer writes, so they agree with FK of the written file).
//
// Layers, each a smooth displacement on top of the ones before (DESIGN.md "Motion warping"):
//  1. Root: constraints on effector root ask the first ROOT joint's world position to move by a
//     vector (offset, or position - original); the root's position channels get the points
//     (m, delta) and are warped. The body moves rigidly. Every other constraint's target is
//     resolved on this root-moved motion ("offset" is relative to the moved body).
//  2. Hips: where a foot goal is out of its leg's reach, the hips (role hips) move by the least
//     translation (and turn, where translation is not enough) that brings every foot goal of that
//     frame into reach (ik/root.h); those moves are one smooth displacement of the hips' channels,
//     with no point at any other frame, so a key on another chain nearby is solved on top of it
//     rather than forcing it back. Foot goals the curve itself carries out of reach get points of
//     their own, up to four rounds.
//  3. Chains: at each constrained frame, on the motion of layers 1-2, the chains are solved in
//     file order (ik/arm.h, leg.h, head.h); when a later chain moved a joint an earlier chain
//     shares (the chest, for two hands), the earlier chains are solved again with that joint
//     held, so every goal of the frame holds together; a head goal owns the chest, hands at its
//     frame keep the chest as the head leaves it. Only the joints a solve changed get points:
//     (m, new - original) per rotation channel, with the constraint's radius k (the largest k of
//     the constraints that changed that joint at m), on the Euler branch and 360-degree wrap of
//     the joint's previous key when that key's window reaches this one (else of the original
//     frame), so dense keys never see a false 360-degree jump. warp::FitChannelDisplacement fits
//     each channel; frames outside every window keep their values bit for bit.
//  4. On top: a key whose frame another key's curve changed (a head turn's chest six frames from a
//     hand key) is solved again on the warped frame, with the shared joints held at their curve's
//     value there (points pinning them), up to three rounds.
//  5. Limits on every frame: every frame inside a window is measured against the joint limits
//     (ik/limits.h) widened by the original frame. A frame beyond a limit by more than
//     kLimitToleranceDeg gets, at its run's worst frame, a point holding the joint at the limit,
//     and the joint's channels are fitted again (four rounds); what then remains is held frame by
//     frame. The report lists the frames that needed it (FrameRecord::limit_corrections).
// Met: a constraint is met when FK of the edited frame puts the effector within
// kPositionTolerance x its chain's length (root: x figure height) of its target and, with an
// orientation, within kOrientationToleranceDeg of it (with soft reach: within that tolerance plus
// the distance the soft reach stopped the joint short of it).
#pragma once

#include <optional>
#include <vector>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "ik/ik.h"
#include "report/report.h"
#include "roles/roles.h"
#include "skeleton/skeleton.h"
#include "warp/warp.h"

namespace mwarp::edit {

inline constexpr double kPositionTolerance = ik::kPositionTolerance;              // x chain length
inline constexpr double kOrientationToleranceDeg = ik::kOrientationToleranceDeg;  // degrees
// Layer 5: a warped frame may exceed a limit (widened by its original frame) by this much before
// it is corrected; below it the excess is rounding of the curves, not a pose.
inline constexpr double kLimitToleranceDeg = 0.5;

struct EditOptions {
  ik::SwivelMode swivel = ik::SwivelMode::kKeep;
  ik::JointLimits limits = ik::DefaultJointLimits();
  warp::FitOptions fit;  // tolerance 1e-9 (degrees or file units), level cap
  // Soft reach for hand and foot goals (ik/arm.h step 2): share of the limb's length, [0, 0.5];
  // 0 = off, every key exact.
  double soft_reach = 0.0;
};

struct EditResult {
  std::vector<double> values;  // edited frames, Clip::values layout
  // Constraint records, frame records and summary; clip, constraints and options are left for
  // the caller to fill.
  report::Report report;
  bool all_met = true;
};

// Runs the pipeline. `roles` must map every role the constraints need (CheckAgainstClip);
// throws InputError for a chain the skeleton cannot be solved on (e.g. a joint without three
// rotation channels).
EditResult Edit(const bvh::Clip& clip, const skeleton::Skeleton& skeleton,
                const roles::RoleMap& roles, const constraints::ConstraintSet& set,
                const EditOptions& options);

}  // namespace mwarp::edit
