// Swivel angle phi of the elbow (or knee) on its circle, and the hand orientation angle beta of
// the paper's Table 1. Pure math; angles in radians unless a name ends in _deg.
//
// Swivel frame of a circle with axis u (unit, shoulder -> wrist), for a body whose chest "up" is
// `up` and "forward" is `forward` (unit world vectors, see ik.h for how they are measured):
//     zero    = normalise(-up projected perpendicular to u)    phi = 0: the circle's lowest point
//               (if u is (anti)parallel to up: normalise(-forward projected), i.e. behind)
//     quarter = mirror * (zero x u)                             phi = +90 deg
// with mirror = +1 for the right arm and -1 for the left one. For an arm held forward, quarter
// points away from the body (lateral) on both sides, so positive phi lifts the elbow outwards on
// both arms and the left arm is the mirror image of the right one.
//     direction(phi) = cos(phi) * zero + sin(phi) * quarter.
//
// Hand roll beta (the paper's hand orientation angle), seen along the hand's long axis h:
//
//                    up (chest)
//                     |      s = hand side axis (thumb side at the rest pose)
//                     |     /
//          s0 --------+----        s0 = neutral side axis: perpendicular to h AND lying in the
//                      \ beta          chest's horizontal plane: s0 = mirror * (up x h);
//                       \              for a hand pointing forward it points medially (the
//                        s             thumb side of a palm-down hand).
//
//     beta = -mirror * (signed angle from s0 to s about h), wrapped to [0, 2 pi).
// So beta = 0 is the palm-down-like neutral hand, and beta grows as the thumb turns downwards
// (pronation) on either arm. When h is (anti)parallel to up, s0 = forward projected instead.
#pragma once

#include "core/types.h"

namespace mwarp::ik {

struct SwivelFrame {
  Vec3 zero = -Vec3::UnitY();    // phi = 0 direction, unit, perpendicular to the axis
  Vec3 quarter = Vec3::UnitX();  // phi = +90 deg direction, unit
};

SwivelFrame MakeSwivelFrame(const Vec3& axis, const Vec3& up, const Vec3& forward, double mirror);
Vec3 SwivelDirection(const SwivelFrame& frame, double phi);
// phi of v's projection onto the frame's plane, in (-pi, pi]; 0 for a vector along the axis.
double SwivelAngle(const SwivelFrame& frame, const Vec3& v);

// The paper's Table 1 (beta -> phi, degrees): 0->25, 45->35, 90->42, 135->53, 180->65, 225->76,
// 270->86, 315->115, linear in between. beta is periodic (360 = 0), so between 315 and 360 the
// table is interpolated linearly from 115 back to the 25 of beta = 0: continuous in beta, at the
// price of a steep 90-degree drop over that last 45 degrees. Radians in and out; any beta.
double TablePhi(double beta);

// beta of a hand with long axis h and side axis s (unit world vectors), see the header comment.
double HandRoll(const Vec3& h, const Vec3& s, const Vec3& up, const Vec3& forward, double mirror);

}  // namespace mwarp::ik
