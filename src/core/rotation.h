// Rotation helpers shared by the figure's anatomy (figure/anatomy.h) and the IK chains.
//
// All vectors are Eigen column vectors; rotations act on column vectors. Angles are radians.
// Every helper is total: degenerate input (zero vectors, antiparallel pairs) gives a defined,
// finite answer, never NaN.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/types.h"

namespace mwarp::rotation {

// Numerical floor used to decide that a length or a sine is zero. Lengths are compared after
// scaling by the chain length, so this is relative.
inline constexpr double kTiny = 1e-12;

// Angle in [0, pi] between two vectors; 0 when either is (near) zero.
inline double AngleBetween(const Vec3& a, const Vec3& b) {
  const double s = a.cross(b).norm();
  const double c = a.dot(b);
  if (s == 0.0 && c == 0.0) return 0.0;
  return std::atan2(s, c);
}

// Signed angle in (-pi, pi] from a to b about `axis` (unit): positive = right-handed about axis.
// a and b are first projected onto the plane normal to axis.
inline double SignedAngleAbout(const Vec3& a, const Vec3& b, const Vec3& axis) {
  const Vec3 pa = a - a.dot(axis) * axis;
  const Vec3 pb = b - b.dot(axis) * axis;
  const double s = axis.dot(pa.cross(pb));
  const double c = pa.dot(pb);
  if (s == 0.0 && c == 0.0) return 0.0;
  return std::atan2(s, c);
}

// Any unit vector perpendicular to v (v non-zero); deterministic.
inline Vec3 AnyPerpendicular(const Vec3& v) {
  const Vec3 a = v.cwiseAbs();
  const Vec3 other = (a.x() <= a.y() && a.x() <= a.z()) ? Vec3::UnitX()
                     : (a.y() <= a.z())                 ? Vec3::UnitY()
                                                        : Vec3::UnitZ();
  return v.cross(other).normalized();
}

// The rotation by the angle t about unit `axis`, from c = cos t and s = sin t (Rodrigues'
// formula, no trigonometric call; c^2 + s^2 = 1 is the caller's).
inline Mat3 RotationFromCosSin(const Vec3& axis, double c, double s) {
  const Vec3 v = (1.0 - c) * axis;
  Mat3 r;
  r << c + v.x() * axis.x(), v.x() * axis.y() - s * axis.z(), v.x() * axis.z() + s * axis.y(),
      v.y() * axis.x() + s * axis.z(), c + v.y() * axis.y(), v.y() * axis.z() - s * axis.x(),
      v.z() * axis.x() - s * axis.y(), v.z() * axis.y() + s * axis.x(), c + v.z() * axis.z();
  return r;
}

// The rotation of smallest angle taking direction a to direction b (both non-zero). For
// antiparallel inputs the axis is AnyPerpendicular(a) (a half turn).
inline Mat3 MinimalRotation(const Vec3& a, const Vec3& b) {
  const Vec3 ua = a.normalized();
  const Vec3 ub = b.normalized();
  const Vec3 axis = ua.cross(ub);
  const double s = axis.norm();
  const double c = ua.dot(ub);
  if (s < kTiny) {
    if (c > 0.0) return Mat3::Identity();
    return Eigen::AngleAxisd(kPi, AnyPerpendicular(ua)).toRotationMatrix();
  }
  return RotationFromCosSin(axis / s, c, s);
}

// v rotated by the least rotation taking unit a onto unit b (MinimalRotation(a, b) * v, by
// Rodrigues' formula without building the matrix). For b exactly opposite a (no least rotation)
// v is returned unchanged.
inline Vec3 CarryByLeastRotation(const Vec3& a, const Vec3& b, const Vec3& v) {
  const double c = a.dot(b);
  if (c <= -1.0 + 1e-15) return v;
  const Vec3 k = a.cross(b);  // |k| = sin of the angle
  return c * v + k.cross(v) + (k.dot(v) / (1.0 + c)) * k;
}

// Rotation angle of a rotation matrix, in [0, pi].
inline double RotationAngle(const Mat3& r) {
  const double c = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  // Near 0 acos is ill-conditioned; use the skew part for small angles.
  const Vec3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(skew.norm() / 2.0, c);
}

// Unit vector `d` rotated towards `target` along their great circle until the angle between
// the result and `axis` is at most `max_angle` (unit vectors). If d is already inside the cone
// around axis, d is returned. Otherwise the point of the cone's boundary nearest to d.
inline Vec3 ClampToCone(const Vec3& d, const Vec3& axis, double max_angle) {
  const double angle = AngleBetween(d, axis);
  if (angle <= max_angle) return d;
  Vec3 n = axis.cross(d);
  if (n.norm() < kTiny) n = AnyPerpendicular(axis);
  return Eigen::AngleAxisd(max_angle, n.normalized()) * axis;
}

// Twist angle (radians, (-pi, pi]) of rotation r about unit axis v in the swing-twist
// decomposition r = swing * twist, twist about v.
inline double TwistAbout(const Mat3& r, const Vec3& v) {
  const Quat q(r);
  const double t = 2.0 * std::atan2(q.vec().dot(v), q.w());
  return std::remainder(t, 2.0 * kPi);
}

// v / |v| when |v| > min_norm, else `fallback`.
inline Vec3 NormalizedOr(const Vec3& v, const Vec3& fallback, double min_norm = kTiny) {
  const double n = v.norm();
  return n > min_norm ? Vec3(v / n) : fallback;
}

// Twist (about v, after the swing) of rotation r, radians: the swing-twist decomposition
// r = MinimalRotation(v, r v) * twist.
inline double TwistAfterSwing(const Vec3& v, const Mat3& r) {
  return TwistAbout(MinimalRotation(v, r * v).transpose() * r, v);
}

// Swing (angle of v) and twist (about v) of rotation r, radians.
inline void SwingTwist(const Vec3& v, const Mat3& r, double* swing, double* twist) {
  *swing = AngleBetween(v, r * v);
  *twist = TwistAfterSwing(v, r);
}

// Swing-twist limit of a local rotation r about unit axis v: swing = angle(v, r v) <= swing_max,
// twist (about v, after the swing) in [twist_min, twist_max]. Returns true (and rewrites r to the
// nearest admitted rotation of the same decomposition) when a limit was exceeded by more than
// `slack` radians. The chest limit of arm and head, and the head's limit relative to the chest.
inline bool ClampSwingTwist(const Vec3& v, double swing_max, double twist_min, double twist_max,
                            double slack, Mat3* r) {
  const Vec3 rv = *r * v;
  const double swing = AngleBetween(v, rv);
  Mat3 swing_r = MinimalRotation(v, rv);
  const double twist = TwistAbout(swing_r.transpose() * *r, v);
  bool clamped = false;
  if (swing > swing_max + slack) {
    Vec3 axis = v.cross(rv);
    axis = axis.norm() > kTiny ? Vec3(axis.normalized()) : AnyPerpendicular(v);
    swing_r = Eigen::AngleAxisd(swing_max, axis).toRotationMatrix();
    clamped = true;
  }
  double t = twist;
  if (t < twist_min - slack) {
    t = twist_min;
    clamped = true;
  } else if (t > twist_max + slack) {
    t = twist_max;
    clamped = true;
  }
  if (clamped) *r = swing_r * Eigen::AngleAxisd(t, v).toRotationMatrix();
  return clamped;
}

}  // namespace mwarp::rotation
