// Fast nearest-branch Euler decomposition for the solvers' output (private to ik).
//
// Same contract as core's MatrixToEulerNearest (core/euler.h) and hence as
// Skeleton::SetLocalRotation: of the two Tait-Bryan branches (a0, a1, a2) and
// (a0 + pi, pi - a1, a2 + pi), each wrapped by 2*pi to the reference, the one nearest (least
// squares) to the reference. Closed form: three atan2 and one sqrt, no trial matrices. Within
// 1e-6 of gimbal lock (|cos a1| < 1e-6) it defers to MatrixToEulerNearest, which also splits
// a0 +- a2 there. tests/ik/euler_fast_test.cc checks agreement with SetLocalRotation.
#pragma once

#include <cmath>
#include <span>

#include "core/euler.h"
#include "core/types.h"
#include "skeleton/skeleton.h"

namespace mwarp::ik::internal {

inline Vec3 FastEulerNearest(const EulerOrder& order, const Mat3& r, const Vec3& reference) {
  const int i = order.axes[0];
  const int j = order.axes[1];
  const int k = order.axes[2];
  const double s = j == (i + 1) % 3 ? 1.0 : -1.0;  // +1 for the cyclic orders
  // R = R_i(a0) R_j(a1) R_k(a2): R(i,k) = s sin a1, R(j,k) = -s sin a0 cos a1,
  // R(k,k) = cos a0 cos a1, R(i,j) = -s cos a1 sin a2, R(i,i) = cos a1 cos a2.
  const double cos_a1 = std::hypot(r(i, i), r(i, j));
  if (cos_a1 < 1e-6) return MatrixToEulerNearest(order, r, reference);
  const double a0 = std::atan2(-s * r(j, k), r(k, k));
  const double a1 = std::atan2(s * r(i, k), cos_a1);
  const double a2 = std::atan2(-s * r(i, j), r(i, i));
  const Vec3 p(WrapNearest(a0, reference[0]), WrapNearest(a1, reference[1]),
               WrapNearest(a2, reference[2]));
  const Vec3 q(WrapNearest(a0 + kPi, reference[0]), WrapNearest(kPi - a1, reference[1]),
               WrapNearest(a2 + kPi, reference[2]));
  return (p - reference).squaredNorm() <= (q - reference).squaredNorm() ? p : q;
}

// Skeleton::SetLocalRotation with FastEulerNearest.
inline void SetLocalRotationFast(const skeleton::Skeleton& s, int joint, const Mat3& parent_R_joint,
                                 std::span<const double> reference, std::span<double> frame) {
  const skeleton::Joint& jt = s.joint(joint);
  Vec3 ref;
  for (std::size_t c = 0; c < 3; ++c) {
    ref[static_cast<Eigen::Index>(c)] =
        reference[static_cast<std::size_t>(jt.rotation_channels[c][1])] * kDegToRad;
  }
  const Vec3 a = FastEulerNearest(*jt.euler_order, parent_R_joint, ref);
  for (std::size_t c = 0; c < 3; ++c) {
    frame[static_cast<std::size_t>(jt.rotation_channels[c][1])] =
        a[static_cast<Eigen::Index>(c)] * kRadToDeg;
  }
}

}  // namespace mwarp::ik::internal
