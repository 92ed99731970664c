#include "ik/two_bone.h"

#include <algorithm>
#include <cmath>

#include "ik/geometry.h"

namespace mwarp::ik {

using internal::AngleBetween;
using internal::AnyPerpendicular;
using internal::kTiny;
using internal::MinimalRotation;

namespace {

// The root -> goal axis (unit) of goal offset g = goal - root, |g| = dist. A goal on the root
// joint has no direction: the captured one (root -> end, else the upper bone) is kept.
Vec3 GoalAxis(const TwoBoneChain& chain, const Vec3& a, const Vec3& b, const Vec3& g, double dist,
              double scale) {
  if (dist > kTiny * scale) return g / dist;
  const Vec3 c0 = chain.world_R_root * (a + b);
  return c0.norm() > kTiny * scale ? Vec3(c0.normalized())
                                   : Vec3(chain.world_R_root * a).normalized();
}

// A straight (or folded) captured limb has no hinge of its own: the one the circle's tangent
// would give, carried back into the root frame by the least rotation that brings the upper bone
// (length lu) into place along e_dir; u and pole are orthonormal.
Vec3 StraightLimbHinge(const TwoBoneChain& chain, const Vec3& u, const Vec3& pole,
                       const Vec3& e_dir, double lu) {
  const Vec3& a = chain.root_p_mid;
  const Vec3 n_target = pole.cross(u);  // unit: u and pole are orthonormal
  const Mat3 q = MinimalRotation(chain.world_R_root * a, e_dir) * chain.world_R_root;
  Vec3 n = q.transpose() * n_target;
  const Vec3 ua = a / lu;
  n -= n.dot(ua) * ua;
  return n.norm() > 1e-9 ? Vec3(n.normalized()) : AnyPerpendicular(ua);
}

// The root's world orientation that aligns the source frame (c = root -> end after the bend,
// elbow side) in the root frame with (u, pole) in the world. The elbow lies on the side c x n of
// the axis (n = a x b / |a x b|).
Mat3 AlignRoot(const Vec3& a, const Vec3& c, const Vec3& n, const Vec3& u, const Vec3& pole,
               double scale) {
  Vec3 xs = c.norm() > kTiny * scale ? Vec3(c.normalized()) : Vec3(n.cross(a).normalized());
  Vec3 ys = xs.cross(n);
  ys = ys.norm() > kTiny ? Vec3(ys.normalized()) : AnyPerpendicular(xs);
  const Vec3 zs = xs.cross(ys);
  const Vec3 zt = u.cross(pole);  // image of -n: zs = xs x (xs x n) = -n
  Mat3 fs;
  fs << xs, ys, zs;
  Mat3 ft;
  ft << u, pole, zt;
  return ft * fs.transpose();
}

}  // namespace

TwoBoneSolution SolveTwoBone(const TwoBoneChain& chain, const Vec3& p_world_goal,
                             const Vec3& pole_world, double min_interior) {
  TwoBoneSolution out;
  const Vec3& a = chain.root_p_mid;
  const Vec3 b = chain.root_R_mid * chain.mid_p_end;  // lower bone, root frame, captured
  const double lu = a.norm();
  const double ll = b.norm();
  const double scale = lu + ll;

  const Vec3 g = p_world_goal - chain.p_world_root;
  const double dist = g.norm();
  const Vec3 u = GoalAxis(chain, a, b, g, dist, scale);

  const double d_max = lu + ll;
  const double cos_min = std::cos(std::clamp(min_interior, 0.0, kPi));
  const double d_min = internal::MinReach(lu, ll, cos_min);
  const double slack = 1e-12 * scale;
  out.in_reach = dist <= d_max + slack && dist >= d_min - slack;
  const double d = std::clamp(dist, d_min, d_max);

  // Interior angle at the middle joint (law of cosines) and the circle's half-angle alpha at the
  // root between u and the upper bone.
  const double cos_interior = std::clamp((lu * lu + ll * ll - d * d) / (2.0 * lu * ll), -1.0, 1.0);
  const double interior = std::acos(cos_interior);
  double cos_alpha = 1.0;
  if (d > kTiny * scale) {
    cos_alpha = std::clamp((lu * lu + d * d - ll * ll) / (2.0 * lu * d), -1.0, 1.0);
  }
  const double sin_alpha = std::sqrt(std::max(0.0, 1.0 - cos_alpha * cos_alpha));

  // Pole perpendicular to u.
  Vec3 pole = pole_world - pole_world.dot(u) * u;
  if (pole.norm() < 1e-9 * std::max(1.0, pole_world.norm())) pole = AnyPerpendicular(u);
  pole.normalize();
  const Vec3 e_dir = cos_alpha * u + sin_alpha * pole;  // unit, root -> middle joint

  // Hinge axis in the root frame.
  Vec3 n = HingeAxis(chain);
  if (n.isZero()) n = StraightLimbHinge(chain, u, pole, e_dir, lu);

  // Bend: turning b about n by +t opens the angle between a and b by t, so the interior angle
  // (between -a and b) falls by t.
  const double interior0 = AngleBetween(-a, b);
  const double bend = interior0 - interior;
  const double cos_bend = std::cos(bend);
  const double sin_bend = std::sin(bend);
  const Mat3 bend_root = internal::RotationFromCosSin(n, cos_bend, sin_bend);
  const Vec3 b_new = bend_root * b;
  out.world_R_root = AlignRoot(a, a + b_new, n, u, pole, scale);

  out.hinge_root = n;
  out.bend = bend;
  out.interior_angle = interior;
  const Vec3 n_mid = chain.root_R_mid.transpose() * n;
  out.mid_R_bend = internal::RotationFromCosSin(n_mid, cos_bend, sin_bend);
  out.p_world_mid = chain.p_world_root + out.world_R_root * a;
  out.p_world_end = out.p_world_mid + out.world_R_root * b_new;
  return out;
}

Vec3 HingeAxis(const TwoBoneChain& chain) {
  const Vec3& a = chain.root_p_mid;
  const Vec3 b = chain.root_R_mid * chain.mid_p_end;
  const Vec3 n = a.cross(b);
  if (n.norm() > 1e-9 * a.norm() * b.norm()) return n.normalized();
  const Vec3 ua = a.normalized();
  const Vec3 rig = chain.rig_hinge - chain.rig_hinge.dot(ua) * ua;
  return rig.norm() > 1e-6 ? Vec3(rig.normalized()) : Vec3::Zero();
}

Vec3 CapturedPole(const TwoBoneChain& chain) {
  const Vec3 a = chain.world_R_root * chain.root_p_mid;
  const Vec3 c = a + chain.world_R_root * (chain.root_R_mid * chain.mid_p_end);
  const double cn = c.norm();
  if (cn < kTiny * (a.norm() + 1.0)) return Vec3::Zero();
  const Vec3 u = c / cn;
  const Vec3 perp = a - a.dot(u) * u;
  if (perp.norm() >= 1e-9 * a.norm()) return perp.normalized();
  const Vec3 n = chain.world_R_root * HingeAxis(chain);
  Vec3 hinge_pole = a.cross(n);
  hinge_pole -= hinge_pole.dot(u) * u;
  return hinge_pole.norm() > 1e-9 * a.norm() ? Vec3(hinge_pole.normalized()) : Vec3::Zero();
}

}  // namespace mwarp::ik
