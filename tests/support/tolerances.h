// Tolerances shared by the test modules, each with its reason. A bound used by one test file only
// stays in that file, beside its reason.
#pragma once

namespace mwarp::testing {

// Issue 3's accuracy bound for a reachable goal, kept by the whole edit (issue 5): the effector's
// position error relative to its chain length (arm, leg, neck). The ik solves are closed-form
// double arithmetic (a few dozen rotations composed), so the real errors are ~1e-14; this is the
// contract (tests/ik, tests/edit).
inline constexpr double kPositionRel = 1e-6;
// Issue 3's bound on a reachable goal's orientation error, in degrees (tests/ik).
inline constexpr double kOrientationDeg = 1e-4;
// Channels that must come back unchanged (degrees): issue 3 (f), solving the captured pose moves
// no channel (tests/ik), and writing a joint's own rotation back is the identity
// (tests/skeleton). Re-deriving Euler angles from recomposed matrices costs ~1e-13 deg on angles
// up to ~1000; a branch flip costs 180+.
inline constexpr double kNoFlipDeg = 1e-9;
// Pure geometry of the two-bone core on unit-scale chains: rounding of ~10 flops on O(1) values
// (tests/ik).
inline constexpr double kGeometry = 1e-10;
// A joint limit checked from an independent FK of the output (radians) may differ from the
// solver's own value by rounding of acos/atan2 near the boundary (tests/ik, tests/edit).
inline constexpr double kLimitRad = 1e-7;
// Mirror symmetry: the two arms of a mirrored frame are solved by separate, mirrored code paths
// whose roundings differ; both are within kPositionRel of their goals, so compare at that scale
// (tests/ik).
inline constexpr double kMirrorRel = 1e-6;

}  // namespace mwarp::testing
