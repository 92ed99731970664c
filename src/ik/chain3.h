// Private helpers of the three-joint chains (leg.cc, head.cc): not part of the public ik.h.
// Conventions as in ik.h: world frame, file units, radians, rotations act on column vectors.
#pragma once

#include <algorithm>
#include <array>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/types.h"
#include "ik/geometry.h"
#include "roles/roles.h"
#include "skeleton/skeleton.h"

namespace mwarp::ik::internal {

inline void AddClamped(roles::Role r, std::vector<roles::Role>* list) {
  if (std::find(list->begin(), list->end(), r) == list->end()) list->push_back(r);
}

inline Vec3 NormalizedOr(const Vec3& v, const Vec3& fallback) {
  const double n = v.norm();
  return n > kTiny ? Vec3(v / n) : fallback;
}

// Rest-pose joint origins (all rotations zero): every joint frame has the root's orientation, so
// differences of these are vectors in any joint's own frame at rest.
inline std::vector<Vec3> RestPositions(const skeleton::Skeleton& s,
                                       std::span<const double> reference) {
  std::vector<Vec3> rest(static_cast<std::size_t>(s.size()), Vec3::Zero());
  for (int j = 0; j < s.size(); ++j) {
    const int p = s.joint(j).parent;
    rest[static_cast<std::size_t>(j)] =
        (p == kNoParent ? Vec3::Zero() : rest[static_cast<std::size_t>(p)]) +
        s.LocalTranslation(j, reference);
  }
  return rest;
}

inline bool IsAncestor(const skeleton::Skeleton& s, int ancestor, int j) {
  for (; j != kNoParent; j = s.joint(j).parent) {
    if (j == ancestor) return true;
  }
  return false;
}

// Shared constructor checks of the 3-joint chains: mapped, three rotation channels, descending.
inline std::array<int, 3> MapChain(const skeleton::Skeleton& s, const roles::RoleMap& roles,
                                   const std::array<roles::Role, 3>& chain_roles,
                                   const char* what) {
  std::array<int, 3> chain{};
  for (std::size_t k = 0; k < 3; ++k) {
    const int j = roles[chain_roles[k]];
    if (j < 0) {
      throw InputError("", 0, 0,
                       std::string(what) + " IK needs role " +
                           std::string(roles::RoleKey(chain_roles[k])) + ", which is not mapped");
    }
    if (!s.joint(j).euler_order) {
      throw InputError("", 0, 0,
                       std::string(what) + " IK: joint " + s.joint(j).name +
                           " needs three rotation channels on distinct axes");
    }
    chain[k] = j;
  }
  for (std::size_t k = 1; k < 3; ++k) {
    if (chain[k] == chain[k - 1] || !IsAncestor(s, chain[k - 1], chain[k])) {
      throw InputError("", 0, 0,
                       std::string(what) + " IK: " + s.joint(chain[k]).name + " is not below " +
                           s.joint(chain[k - 1]).name);
    }
  }
  return chain;
}

// Swing-twist limit of a local rotation r about unit axis v: swing = angle(v, r v) <= swing_max,
// twist (about v, after the swing) in [twist_min, twist_max]. Returns true (and rewrites r to the
// nearest admitted rotation of the same decomposition) when a limit was exceeded by more than
// `slack` radians. Same rule as the arm's chest limit (arm.cc).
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

// Swing (angle of v) and twist (about v) of rotation r, radians.
inline void SwingTwist(const Vec3& v, const Mat3& r, double* swing, double* twist) {
  const Vec3 rv = r * v;
  *swing = AngleBetween(v, rv);
  *twist = TwistAbout(MinimalRotation(v, rv).transpose() * r, v);
}

// FK of the path root -> chain[2]: the three chain joints' captured local rotations, their
// relative transforms (prev_R_parent[k]: chain joint k-1 frame <- parent of joint k; prev_p_joint
// [k]: joint k origin in joint k-1's frame; k = 0 gives identity / zero), world pose, the world
// orientation of chain[0]'s parent, and of `extra` (a joint on the path, -1 for none).
void PrepareThreeJointChain(const skeleton::Skeleton& s, const std::array<int, 3>& chain,
                            std::span<const double> frame, Mat3* world_R_first_parent,
                            Mat3 (&parent_R_joint)[3], Mat3 (&prev_R_parent)[3],
                            Vec3 (&prev_p_joint)[3], Mat3 (&world_R_joint)[3],
                            Vec3 (&p_world_joint)[3], int extra, Mat3* world_R_extra);

}  // namespace mwarp::ik::internal
