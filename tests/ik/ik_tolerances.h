// Tolerances of the ik tests, each with its reason.
#pragma once

namespace mwarp::ik::test {

// Issue 3's accuracy bounds for a reachable goal: wrist position error relative to the arm
// length, and hand orientation error in degrees. The solve is closed-form double arithmetic
// (a few dozen rotations composed), so the real errors are ~1e-14; these are the contract.
inline constexpr double kPositionRel = 1e-6;
inline constexpr double kOrientationDeg = 1e-4;
// Issue 3 (f): solving the captured pose must not move any channel by more than this (degrees).
// Re-deriving Euler angles from recomposed matrices costs ~1e-13 deg; a branch flip costs 180+.
inline constexpr double kNoFlipDeg = 1e-9;
// Pure geometry of the two-bone core on unit-scale chains: rounding of ~10 flops on O(1) values.
inline constexpr double kGeometry = 1e-10;
// A limit checked from an independent FK of the output may differ from the solver's own value
// by rounding of acos/atan2 near the boundary.
inline constexpr double kLimitRad = 1e-7;
// Mirror symmetry: the two arms of a mirrored frame are solved by separate, mirrored code paths
// whose roundings differ; both are within kPositionRel of their goals, so compare at that scale.
inline constexpr double kMirrorRel = 1e-6;

}  // namespace mwarp::ik::test
