// mwarp ik: analytic inverse kinematics for the five chains of a human figure (the paper's
// section 4): arm (arm.h), leg (leg.h) and head (head.h) solvers, the root (hips) adjustment
// (root.h), the two-bone core (two_bone.h), the elbow swivel and hand roll (swivel.h), joint
// limits (limits.h) and the anatomical frames they are measured in (anatomy.h). Pure math: no
// I/O (the limits file arrives as text: limits.h ParseJointLimits), no logging.
//
// Conventions of every header here:
// - World frame, the clip's file units, radians in memory (degrees where a name ends in _deg);
//   rotations act on column vectors, parent_R_joint maps joint coordinates into the parent's.
// - Geometry is done in world space on the pose of the frame being solved, so any rig works
//   whatever its local axes; angles are measured in anatomical frames taken from the rig's rest
//   pose (anatomy.h), so a limit or a swivel angle means the same on every rig.
// - One contract for every chain (chain.h): prepare a frame (FK of the chain), solve a goal, get a
//   ChainResult: status, achieved end, errors, the new local rotations of the joints that changed
//   (nothing else moves), clamps, adjustments, warnings. A solve allocates nothing.
// - Every joint limit is widened to include the captured value at the frame being solved, so
//   solving the captured goal changes nothing and an edit never makes a joint worse.
// - Solutions are continuous in the goal wherever it is reachable: no reference direction used
//   here vanishes in a pose a human takes (swivel.h).
#pragma once

#include "figure/anatomy.h"
#include "figure/limits.h"
#include "ik/arm.h"
#include "ik/chain.h"
#include "ik/head.h"
#include "ik/leg.h"
#include "ik/root.h"
#include "ik/swivel.h"
#include "ik/two_bone.h"
