#include "core/euler.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mwarp {

std::optional<EulerOrder> EulerOrder::FromString(std::string_view letters) {
  if (letters.size() != 3) return std::nullopt;
  EulerOrder order;
  bool seen[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    const char c = letters[static_cast<size_t>(i)];
    if (c < 'X' || c > 'Z') return std::nullopt;
    const int axis = c - 'X';
    if (seen[axis]) return std::nullopt;
    seen[axis] = true;
    order.axes[static_cast<size_t>(i)] = axis;
  }
  return order;
}

std::string EulerOrder::ToString() const {
  std::string s;
  for (int a : axes) s += static_cast<char>('X' + a);
  return s;
}

Mat3 AxisRotation(int axis, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  const int a1 = (axis + 1) % 3;
  const int a2 = (axis + 2) % 3;
  Mat3 r = Mat3::Zero();
  r(axis, axis) = 1.0;
  r(a1, a1) = c;
  r(a2, a2) = c;
  r(a2, a1) = s;
  r(a1, a2) = -s;
  return r;
}

Mat3 EulerToMatrix(const EulerOrder& order, const Vec3& angles) {
  return AxisRotation(order.axes[0], angles[0]) * AxisRotation(order.axes[1], angles[1]) *
         AxisRotation(order.axes[2], angles[2]);
}

namespace {

// +1 for the cyclic orders XYZ, YZX, ZXY; -1 for the others.
double Parity(const EulerOrder& order) {
  return order.axes[1] == (order.axes[0] + 1) % 3 ? 1.0 : -1.0;
}

// Angle c of a rotation about `axis` whose row `row` (row != axis) is given by m.
double AngleFromRow(int axis, int row, const Mat3& m) {
  const int a1 = (axis + 1) % 3;
  const int a2 = (axis + 2) % 3;
  if (row == a1) return std::atan2(-m(a1, a2), m(a1, a1));
  return std::atan2(m(a2, a1), m(a2, a2));
}

// Given the first angle a0, the middle and last angles that best reproduce r. Exact (to rounding)
// whenever a0 belongs to a decomposition of r, which keeps the result accurate near gimbal lock.
Vec3 SolveRest(const EulerOrder& order, const Mat3& r, double a0) {
  const int i = order.axes[0];
  const int j = order.axes[1];
  const int k = order.axes[2];
  const Mat3 n = AxisRotation(i, a0).transpose() * r;  // = R_j(a1) * R_k(a2)
  const double a2 = AngleFromRow(k, j, n);
  const Mat3 m = n * AxisRotation(k, a2).transpose();  // = R_j(a1)
  const int j1 = (j + 1) % 3;
  const int j2 = (j + 2) % 3;
  const double a1 = std::atan2(m(j2, j1), m(j1, j1));
  return {a0, a1, a2};
}

}  // namespace

Vec3 MatrixToEuler(const EulerOrder& order, const Mat3& r) {
  const int j = order.axes[1];
  const int k = order.axes[2];
  const double s = Parity(order);
  const double a0 = std::atan2(-s * r(j, k), r(k, k));
  return SolveRest(order, r, a0);
}

double WrapNearest(double angle, double reference) {
  const double two_pi = 2.0 * kPi;
  return angle + two_pi * std::round((reference - angle) / two_pi);
}

Vec3 MatrixToEulerNearest(const EulerOrder& order, const Mat3& r, const Vec3& reference) {
  // Away from gimbal lock (|cos a1| >= 1e-6) the two branches have closed forms: three atan2 and
  // one hypot, each wrapped to the reference; the nearer one wins. (The solvers call this for
  // every joint they change, so it is most of a solve's cost.)
  {
    const int i = order.axes[0];
    const int j = order.axes[1];
    const int k = order.axes[2];
    const double s = Parity(order);
    // R = R_i(a0) R_j(a1) R_k(a2): R(i,k) = s sin a1, R(j,k) = -s sin a0 cos a1,
    // R(k,k) = cos a0 cos a1, R(i,j) = -s cos a1 sin a2, R(i,i) = cos a1 cos a2.
    const double cos_a1 = std::hypot(r(i, i), r(i, j));
    if (cos_a1 >= 1e-6) {
      const double a0 = std::atan2(-s * r(j, k), r(k, k));
      const double a1 = std::atan2(s * r(i, k), cos_a1);
      const double a2 = std::atan2(-s * r(i, j), r(i, i));
      const Vec3 p(WrapNearest(a0, reference[0]), WrapNearest(a1, reference[1]),
                   WrapNearest(a2, reference[2]));
      const Vec3 q(WrapNearest(a0 + kPi, reference[0]), WrapNearest(kPi - a1, reference[1]),
                   WrapNearest(a2 + kPi, reference[2]));
      return (p - reference).squaredNorm() <= (q - reference).squaredNorm() ? p : q;
    }
  }
  const Vec3 principal = MatrixToEuler(order, r);
  // Candidate first angles: both branches, and the reference's own a0 (which, when r came from the
  // reference, gives back the reference to rounding even where a0 is ill-conditioned).
  double first_angles[4] = {principal[0], principal[0] + kPi, reference[0], 0.0};
  int num_first = 3;
  // Near gimbal lock the first angle is (nearly) free: also try the one that splits the change of
  // a0 +- a2 evenly between the two, measured from the reference.
  if (std::abs(std::cos(principal[1])) < 1e-6) {
    const Vec3 rest = SolveRest(order, r, reference[0]);
    const double c0 = WrapNearest(rest[2], reference[2]);
    // Which sign keeps the matrix: rotating a0 by t and a2 by -sigma*t.
    const Mat3 probe = EulerToMatrix(order, Vec3(reference[0] + 0.1, rest[1], c0 - 0.1));
    const double sigma = (probe - r).norm() < 1e-3 ? 1.0 : -1.0;
    const double t = sigma * (c0 - reference[2]) / 2.0;
    first_angles[num_first++] = reference[0] + t;
  }
  // A candidate must reproduce r; among those, the closest to the reference wins. "Reproduce" is
  // relative to the best candidate: a matrix assembled by long chains of products is off SO(3) by
  // ~1e-12..1e-10, and then every branch has that error; choosing by error alone would pick a
  // branch at random.
  struct Candidate {
    Vec3 angles;
    double error;
  };
  Candidate candidates[4];
  int count = 0;
  double min_error = std::numeric_limits<double>::infinity();
  for (int c = 0; c < num_first; ++c) {
    const double a0 = first_angles[c];
    Vec3 e = SolveRest(order, r, a0);
    for (int n = 0; n < 3; ++n) e[n] = WrapNearest(e[n], reference[n]);
    const double error = (EulerToMatrix(order, e) - r).norm();
    candidates[count++] = {e, error};
    min_error = std::min(min_error, error);
  }
  const double accept = 2.0 * min_error + 1e-12;
  Vec3 best = principal;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int c = 0; c < count; ++c) {
    if (!(candidates[c].error <= accept)) continue;
    const double distance = (candidates[c].angles - reference).squaredNorm();
    if (distance < best_distance) {
      best = candidates[c].angles;
      best_distance = distance;
    }
  }
  return best;
}

}  // namespace mwarp
