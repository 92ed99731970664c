// Euler angles <-> rotation matrices for the six Tait-Bryan orders of BVH.
//
// Convention (the same as three.js BVHLoader, Blender and Assimp): an order lists the rotation
// channels as they appear on a BVH CHANNELS line, and the rotations are intrinsic, multiplied left
// to right. "Zrotation Xrotation Yrotation" is EulerOrder ZXY and means
//     parent_R_joint = Rz(a0) * Rx(a1) * Ry(a2),
// acting on column vectors, with a0 the first listed angle. Rx, Ry, Rz are right-handed rotations
// about the joint's local axes. Angles here are radians.
//
// Decomposition: for the first and last axis the angle is in (-pi, pi], for the middle axis in
// [-pi/2, pi/2] (MatrixToEuler). Every rotation has two such triples, (a0, a1, a2) and
// (a0 + pi, pi - a1, a2 + pi), plus 2*pi wraps of each angle; in gimbal lock (|a1| = pi/2) only
// a0 +- a2 is determined. MatrixToEulerNearest picks, among all of these, the triple closest (least
// squares) to a reference triple: the project uses it so that edited channels stay on the captured
// branch and never jump by 360 degrees.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/types.h"

namespace mwarp {

struct EulerOrder {
  // Axis of each listed rotation: 0 = X, 1 = Y, 2 = Z. Always a permutation of {0, 1, 2}.
  std::array<int, 3> axes{2, 0, 1};

  // "ZXY" etc. nullopt unless three distinct letters from X, Y, Z (upper case).
  static std::optional<EulerOrder> FromString(std::string_view letters);
  std::string ToString() const;
  friend bool operator==(const EulerOrder&, const EulerOrder&) = default;
};

// Right-handed rotation by `angle` radians about axis 0 = X, 1 = Y, 2 = Z.
Mat3 AxisRotation(int axis, double angle);

// parent_R_joint = R_{axes[0]}(angles[0]) * R_{axes[1]}(angles[1]) * R_{axes[2]}(angles[2]).
Mat3 EulerToMatrix(const EulerOrder& order, const Vec3& angles);

// Principal decomposition of a rotation matrix (see the header comment for the ranges).
Vec3 MatrixToEuler(const EulerOrder& order, const Mat3& r);

// The decomposition closest to `reference` (radians): branch, 2*pi wraps and, in gimbal lock, the
// split of a0 +- a2. EulerToMatrix(order, result) == r to rounding. Closed form away from gimbal
// lock (|cos a1| >= 1e-6: three atan2, the nearer of the two branches), a search of candidate
// first angles within it.
Vec3 MatrixToEulerNearest(const EulerOrder& order, const Mat3& r, const Vec3& reference);

// angle + 2*pi*k for the integer k that brings it nearest to reference.
double WrapNearest(double angle, double reference);

}  // namespace mwarp
