// Swivel angle phi of the elbow (or knee) on its circle, and the hand orientation angle beta of
// the paper's Table 1. Pure math; angles in radians unless a name ends in _deg.
//
// Both angles are measured in a frame that turns with the chest (SwivelBasis): its unit "up"
// axis (the chest's anatomical up, ik.h) and a unit reference direction r perpendicular to it,
// the horizontal forward-lateral direction (anatomical (1, 0, 1) in right-arm coordinates: 45
// degrees between straight ahead and straight out to the side, the middle of the shoulder's
// range). Everything below is defined for any limb direction except the one opposite r
// (backwards and across the body, through the torso), and is continuous everywhere else: there
// is no reference that vanishes for a hanging arm or hand. (Any such field of directions has a
// singular point somewhere; this one puts it where no arm goes.)
//
// Swivel frame of a circle with axis u (unit, shoulder -> wrist):
//     zero    = -up carried from r to u by the least rotation (the rotation about r x u that
//               takes r onto u), made perpendicular to u            phi = 0
//     quarter = mirror * (zero x u)                                  phi = +90 deg
//     direction(phi) = cos(phi) * zero + sin(phi) * quarter
// with mirror = +1 for the right arm and -1 for the left one. For every horizontal u, and for
// every u in the vertical plane through r, `zero` is the circle's lowest point, the paper's
// phi = 0; positive phi lifts the elbow outwards on both arms, so the left arm is the mirror
// image of the right one.
//
// Hand roll beta, seen along the hand's long axis h (s = the hand's side axis, the thumb side of
// a palm-down T-pose hand at the rest pose):
//     s0   = mirror * (up x r) carried from r to h by the least rotation, perpendicular to h:
//            the neutral side axis; for a horizontal h it is the paper's neutral hand (side axis
//            in the chest's horizontal plane, pointing medially for a hand held forward: the
//            thumb of a palm-down hand)
//     beta = mirror * (signed angle from s0 to s about h), wrapped to [0, 2 pi).
// So beta = 0 is the palm-down neutral hand, beta = 90 deg the thumb turned up (a handshake),
// 180 deg palm up, 270 deg thumb down, on either arm. This is the sense in which the paper's
// Table 1 fits captured motion: measured on 18 shared clips (bench/quality/swivel_study), Table 1
// predicts the captured phi with a median error of 16.5 degrees read this way and 54 degrees
// read the other way round (README, "Elbow swivel").
#pragma once

#include "core/types.h"

namespace mwarp::ik {

// The chest-fixed directions the angles are measured from, in world coordinates at one pose.
struct SwivelBasis {
  Vec3 up = Vec3::UnitY();         // unit: the chest's anatomical up
  Vec3 reference = Vec3::UnitX();  // unit, perpendicular to up: r, forward-lateral horizontal
  double mirror = 1.0;             // +1 right arm, -1 left arm
};

struct SwivelFrame {
  Vec3 zero = -Vec3::UnitY();    // phi = 0 direction, unit, perpendicular to the axis
  Vec3 quarter = Vec3::UnitX();  // phi = +90 deg direction, unit
};

SwivelFrame MakeSwivelFrame(const Vec3& axis, const SwivelBasis& basis);
Vec3 SwivelDirection(const SwivelFrame& frame, double phi);
// phi of v's projection onto the frame's plane, in (-pi, pi]; 0 for a vector along the axis.
double SwivelAngle(const SwivelFrame& frame, const Vec3& v);

// The paper's Table 1 (beta -> phi, degrees): 0->25, 45->35, 90->42, 135->53, 180->65, 225->76,
// 270->86, 315->115, linear in between. beta is periodic (360 = 0), so between 315 and 360 the
// table is interpolated linearly from 115 back to the 25 of beta = 0: continuous in beta, at the
// price of a steep 90-degree drop over that last 45 degrees. Radians in and out; any beta.
double TablePhi(double beta);

// beta of a hand with long axis h and side axis s (unit world vectors), see the header comment.
double HandRoll(const Vec3& h, const Vec3& s, const SwivelBasis& basis);

// v (perpendicular to unit `from`) carried to unit `to` by the least rotation taking `from` onto
// `to`, then made perpendicular to `to` and unit: the captured elbow's direction from the
// shoulder-wrist axis, kept as that axis moves. Zero vector when v is (almost) zero. `to` exactly
// opposite `from` has no least rotation: v is then only made perpendicular to `to`.
Vec3 CarryPole(const Vec3& from, const Vec3& to, const Vec3& v);

}  // namespace mwarp::ik
