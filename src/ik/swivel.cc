#include "ik/swivel.h"

#include <array>
#include <cmath>

#include "ik/geometry.h"

namespace mwarp::ik {

namespace {

// Unit component of v perpendicular to unit u; a deterministic perpendicular when v is (almost)
// along u.
Vec3 PerpendicularUnit(const Vec3& v, const Vec3& u) {
  const Vec3 p = v - v.dot(u) * u;
  if (p.norm() > 1e-9) return p.normalized();
  return internal::AnyPerpendicular(u);
}

}  // namespace

SwivelFrame MakeSwivelFrame(const Vec3& axis, const SwivelBasis& basis) {
  SwivelFrame f;
  f.zero =
      PerpendicularUnit(internal::CarryByLeastRotation(basis.reference, axis, -basis.up), axis);
  f.quarter = basis.mirror * f.zero.cross(axis);
  return f;
}

Vec3 SwivelDirection(const SwivelFrame& frame, double phi) {
  return std::cos(phi) * frame.zero + std::sin(phi) * frame.quarter;
}

double SwivelAngle(const SwivelFrame& frame, const Vec3& v) {
  const double y = v.dot(frame.quarter);
  const double x = v.dot(frame.zero);
  if (x == 0.0 && y == 0.0) return 0.0;
  return std::atan2(y, x);
}

double TablePhi(double beta) {
  // Table 1 of the paper, degrees, with the periodic closing point 360 -> 25.
  static constexpr std::array<double, 9> kPhiDeg = {25, 35, 42, 53, 65, 76, 86, 115, 25};
  double b = std::fmod(beta * kRadToDeg, 360.0);
  if (b < 0.0) b += 360.0;
  const double x = b / 45.0;
  int i = static_cast<int>(x);
  if (i > 7) i = 7;
  const double t = x - i;
  const double phi_deg = kPhiDeg[static_cast<std::size_t>(i)] * (1.0 - t) +
                         kPhiDeg[static_cast<std::size_t>(i) + 1] * t;
  return phi_deg * kDegToRad;
}

double HandRoll(const Vec3& h, const Vec3& s, const SwivelBasis& basis) {
  const Vec3 neutral_at_r =
      PerpendicularUnit(basis.mirror * basis.up.cross(basis.reference), basis.reference);
  const Vec3 s0 =
      PerpendicularUnit(internal::CarryByLeastRotation(basis.reference, h, neutral_at_r), h);
  double beta = basis.mirror * internal::SignedAngleAbout(s0, s, h);
  if (beta < 0.0) beta += 2.0 * kPi;
  if (beta >= 2.0 * kPi) beta -= 2.0 * kPi;
  return beta;
}

Vec3 CarryPole(const Vec3& from, const Vec3& to, const Vec3& v) {
  const Vec3 c = internal::CarryByLeastRotation(from, to, v);
  const Vec3 p = c - c.dot(to) * to;
  const double n = p.norm();
  return n > 1e-12 * std::max(1.0, v.norm()) ? Vec3(p / n) : Vec3::Zero();
}

}  // namespace mwarp::ik
