// The editing pipeline of `mwarp edit`: constraints -> IK at each constrained frame ->
// per-channel displacement points -> multilevel B-spline displacement curves -> edited motion,
// plus the report, whose errors are measured by FK of the edited values (the exact doubles the
// writer writes, so they agree with FK of the written file).
//
// Order of work (DESIGN.md "Motion warping", issue 4):
//  1. Root constraints (effector root) first: each asks the first ROOT joint's world position to
//     move by a vector (offset, or position - original); the root's position channels get the
//     points (m, delta) and are warped like every other channel. The body moves rigidly.
//  2. Every other constraint is solved on the root-displaced frame m. A target given as `offset`
//     is added to the effector's world position in that root-displaced frame ("relative to the
//     moved body"). Chains at one frame are solved in file order; when a later chain moved a joint
//     an earlier chain shares (the chest, for two hands), the earlier chains are solved again with
//     that joint held, so every goal of the frame holds together.
//  2b. (issue 5) Before the chains of frame m: if a foot goal there is out of its leg's reach, the
//     hips (role hips) move by the least translation (and turn, where translation is not enough)
//     that brings every foot goal of m into reach (ik::SolveRootAdjustment); all chains of m are
//     then solved on the moved body, and the foot records list "root" in adjustments. The hips'
//     position and rotation channels get points (m, new - root-displaced value), fitted in a pass
//     of their own, with zero points at every other constrained frame so neighbours keep theirs.
//     With a head goal at m the head chain owns the chest: hands at m are solved with it held.
//  3. Each channel of every chain solved at m gets the point (m, new - original), in degrees
//     (SetLocalRotation keeps new values on the original's Euler branch and 360-degree wrap, so no
//     false 360-degree jump), with the constraint's radius k; a channel two chains share at m gets
//     the larger k. Channels not solved at m are free there. warp::FitChannelDisplacement fits the
//     points of each channel; frames outside every window keep their values bit for bit.
// Met: a constraint is met when FK of the edited frame puts the effector within
// kPositionTolerance x arm (or leg) length of its target (root: x figure height) and, with an
// orientation, within kOrientationToleranceDeg of it.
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

inline constexpr double kPositionTolerance = 1e-6;        // x chain length, file units
inline constexpr double kOrientationToleranceDeg = 1e-4;  // degrees

struct EditOptions {
  ik::SwivelMode swivel = ik::SwivelMode::kRelative;
  ik::JointLimits limits = ik::DefaultJointLimits();
  warp::FitOptions fit;  // tolerance 1e-9 (degrees or file units), level cap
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
