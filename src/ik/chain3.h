// Internal to src/ik: helpers of the chain solvers (arm.cc, leg.cc, head.cc) and anatomy.cc, not
// part of the public headers. Conventions as in chain.h: world frame, file units, radians,
// rotations act on column vectors.
//
// A chain is N joints of a descendant path, index 0 the chain's first joint (chest or hip), as in
// ArmFrame / LegFrame / HeadFrame: `parent_R_joint[k]` is joint k's local rotation,
// `prev_R_parent[k]` (k >= 1) the frame of chain joint k-1 <- the parent of joint k (identity
// when the joints are adjacent), `prev_p_joint[k]` joint k's origin in chain joint k-1's frame;
// joints in between stay as captured. The helpers taking a `Frame` template parameter read those
// members of the three public frame structs.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/types.h"
#include "ik/chain.h"
#include "ik/geometry.h"
#include "ik/limits.h"
#include "ik/two_bone.h"
#include "roles/roles.h"
#include "skeleton/skeleton.h"

namespace mwarp::ik::internal {

// A limit counts as broken only beyond this many radians (rounding of the solve itself).
inline constexpr double kLimitSlack = 1e-9;

// The swivel of least magnitude, within a half turn either way, at which `admissible(delta)`
// holds (it fails at 0): a scan outwards in steps of 15 degrees, alternating +/-, then 30
// bisections of the boundary (to 2^-30 of a step). nullopt when no step is admissible.
template <class Admissible>
std::optional<double> LeastAdmissibleSwivel(Admissible admissible) {
  constexpr double kStep = kPi / 12.0;
  for (int step = 1; step <= 12; ++step) {
    for (double sign : {1.0, -1.0}) {
      double inside = sign * step * kStep;
      if (!admissible(inside)) continue;
      double outside = sign * (step - 1) * kStep;
      for (int i = 0; i < 30; ++i) {
        const double mid = 0.5 * (inside + outside);
        (admissible(mid) ? inside : outside) = mid;
      }
      return inside;
    }
  }
  return std::nullopt;
}

inline void AddClamped(roles::Role r, FixedList<roles::Role, 8>* list) {
  if (!list->contains(r)) list->push_back(r);
}

// v / |v| when |v| > min_norm, else `fallback`.
inline Vec3 NormalizedOr(const Vec3& v, const Vec3& fallback, double min_norm = kTiny) {
  const double n = v.norm();
  return n > min_norm ? Vec3(v / n) : fallback;
}

// Shared constructor check: throws InputError("", 0, 0, "joint limits: ...") when invalid.
inline void CheckLimits(const JointLimits& limits) {
  if (const std::string msg = limits.Validate(); !msg.empty()) {
    throw InputError("", 0, 0, "joint limits: " + msg);
  }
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

// True when `ancestor` is j or one of its ancestors.
inline bool IsAncestor(const skeleton::Skeleton& s, int ancestor, int j) {
  for (; j != kNoParent; j = s.joint(j).parent) {
    if (j == ancestor) return true;
  }
  return false;
}

// Shared constructor checks of the chains: every role mapped, three rotation channels, each joint
// below the previous one (`allow_repeats`: or the same joint, as the arm has always accepted).
// `what` names the chain in the messages ("arm", "leg", "head").
template <std::size_t N>
std::array<int, N> MapChain(const skeleton::Skeleton& s, const roles::RoleMap& roles,
                            const std::array<roles::Role, N>& chain_roles, const char* what,
                            bool allow_repeats = false) {
  std::array<int, N> chain{};
  for (std::size_t k = 0; k < N; ++k) {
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
  for (std::size_t k = 1; k < N; ++k) {
    if ((!allow_repeats && chain[k] == chain[k - 1]) || !IsAncestor(s, chain[k - 1], chain[k])) {
      throw InputError("", 0, 0,
                       std::string(what) + " IK: " + s.joint(chain[k]).name + " is not below " +
                           s.joint(chain[k - 1]).name);
    }
  }
  return chain;
}

// The orthonormal anatomical axes of a chest or pelvis from a unit `up` and a rough "right"
// direction (made perpendicular to up; any perpendicular if that leaves nothing):
// forward = up x right, and up re-derived as right x forward.
inline void AnatomicalAxes(const Vec3& up, Vec3 right_dir, Vec3* right, Vec3* forward,
                           Vec3* up_out) {
  right_dir -= right_dir.dot(up) * up;
  *right = NormalizedOr(right_dir, AnyPerpendicular(up));
  *forward = up.cross(*right).normalized();
  *up_out = right->cross(*forward);
}

// A limit direction given in right-limb coordinates (x lateral, y up, z forward; x negated by
// `mirror` = -1 for the left side) in the frame of the anatomical axes. Unit.
inline Vec3 AnatomicalDirection(const Vec3& c, double mirror, const Vec3& right, const Vec3& up,
                                const Vec3& forward) {
  return (mirror * c.x() * right + c.y() * up + c.z() * forward).normalized();
}

// Offset of the bone beyond `joint` at the reference frame, in the joint's frame: its first child
// joint with a non-zero offset (toe, head top), else its End Site; zero if it has neither.
inline Vec3 EndBoneOffset(const skeleton::Skeleton& s, int joint,
                          std::span<const double> reference) {
  const skeleton::Joint& jt = s.joint(joint);
  Vec3 end = Vec3::Zero();
  for (int c : jt.children) {
    end = s.LocalTranslation(c, reference);
    if (end.norm() > kTiny) break;
  }
  if (end.norm() < kTiny && jt.has_end_site) end = jt.end_site_offset;
  return end;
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

// FK of the path root -> chain[N-1]: the chain joints' captured local rotations, their relative
// transforms (k = 0 gives identity / zero), world pose, the world orientation of chain[0]'s
// parent (identity at the root), and of `extra` (a joint on the path, -1 for none).
template <std::size_t N>
void PrepareChain(const skeleton::Skeleton& s, const std::array<int, N>& chain,
                  std::span<const double> frame, Mat3* world_R_first_parent,
                  Mat3 (&parent_R_joint)[N], Mat3 (&prev_R_parent)[N], Vec3 (&prev_p_joint)[N],
                  Mat3 (&world_R_joint)[N], Vec3 (&p_world_joint)[N], int extra = -1,
                  Mat3* world_R_extra = nullptr) {
  int path[256];
  int n = 0;
  for (int j = chain[N - 1]; j != kNoParent; j = s.joint(j).parent) {
    MWARP_ASSERT(n < 256, "chain deeper than 256 joints");
    path[n++] = j;
  }
  Mat3 world_R[256];
  Vec3 p_world[256];
  Mat3 parent_R = Mat3::Identity();
  Vec3 parent_p = Vec3::Zero();
  int slot_of[N];
  std::fill(slot_of, slot_of + N, -1);
  if (world_R_extra != nullptr) *world_R_extra = Mat3::Identity();
  for (int i = n - 1, slot = 0; i >= 0; --i, ++slot) {
    const int j = path[i];
    p_world[slot] = parent_p + parent_R * s.LocalTranslation(j, frame);
    world_R[slot] = parent_R * s.LocalRotation(j, frame);
    parent_R = world_R[slot];
    parent_p = p_world[slot];
    for (std::size_t k = 0; k < N; ++k) {
      if (chain[k] == j) slot_of[k] = slot;
    }
    if (j == extra && world_R_extra != nullptr) *world_R_extra = world_R[slot];
  }
  for (std::size_t k = 0; k < N; ++k) {
    const int slot = slot_of[k];
    parent_R_joint[k] = s.LocalRotation(chain[k], frame);
    world_R_joint[k] = world_R[slot];
    p_world_joint[k] = p_world[slot];
    if (k == 0) {
      *world_R_first_parent = slot > 0 ? world_R[slot - 1] : Mat3::Identity();
      prev_R_parent[0] = Mat3::Identity();
      prev_p_joint[0] = Vec3::Zero();
      continue;
    }
    const int prev = slot_of[k - 1];
    const Mat3& prev_R = world_R[prev];
    prev_R_parent[k] =
        slot - 1 == prev ? Mat3::Identity() : Mat3(prev_R.transpose() * world_R[slot - 1]);
    prev_p_joint[k] = prev_R.transpose() * (p_world[slot] - p_world[prev]);
  }
}

// World transforms of the N chain joints for given local rotations.
template <std::size_t N>
struct ChainPose {
  Mat3 world_R[N];
  Vec3 p_world[N];
};

// The captured pose of a prepared frame.
template <std::size_t N, typename Frame>
ChainPose<N> CapturedPose(const Frame& f) {
  ChainPose<N> c;
  for (std::size_t k = 0; k < N; ++k) {
    c.world_R[k] = f.world_R_joint[k];
    c.p_world[k] = f.p_world_joint[k];
  }
  return c;
}

// Recomputes joints first..N-1 of `c` from the local rotations (joints above `first` must
// already be in c). The first joint's origin is p_world_first: nothing above the chain moves.
template <std::size_t N, typename Frame>
void ChainFk(const Frame& f, const Mat3& world_R_first_parent, const Vec3& p_world_first,
             const Mat3 (&local)[N], ChainPose<N>* c, std::size_t first = 0) {
  if (first == 0) {
    c->p_world[0] = p_world_first;
    c->world_R[0] = world_R_first_parent * local[0];
    first = 1;
  }
  for (std::size_t k = first; k < N; ++k) {
    c->p_world[k] = c->p_world[k - 1] + c->world_R[k - 1] * f.prev_p_joint[k];
    c->world_R[k] = c->world_R[k - 1] * f.prev_R_parent[k] * local[k];
  }
}

// The two-bone core (two_bone.h) of chain joints mid-1 (root, at the given world pose), mid
// (hinge, captured rotation) and mid+1 (end).
template <typename Frame>
TwoBoneChain TwoBoneAt(const Frame& f, std::size_t mid, const Vec3& p_world_root,
                       const Mat3& world_R_root) {
  TwoBoneChain tb;
  tb.p_world_root = p_world_root;
  tb.world_R_root = world_R_root;
  tb.root_p_mid = f.prev_p_joint[mid];
  tb.root_R_mid = f.prev_R_parent[mid] * f.parent_R_joint[mid];
  tb.mid_p_end = f.prev_p_joint[mid + 1];
  return tb;
}

// A bone of (relative) zero length: the chain cannot be solved (status `degenerate`).
inline bool IsDegenerate(double lu, double ll) {
  const double scale = lu + ll;
  return !(lu > 1e-9 * std::max(scale, 1e-300)) || !(ll > 1e-9 * std::max(scale, 1e-300));
}

// The wanted world orientation of the end joint: the goal's, else the captured one.
inline Mat3 TargetRotation(const std::optional<Quat>& goal, const Mat3& captured) {
  return goal ? goal->normalized().toRotationMatrix() : captured;
}

// Gives a joint (parent's world orientation `world_R_parent`) the world orientation `want`.
inline void OrientJoint(const Mat3& world_R_parent, const Mat3& want, Mat3* local, Mat3* world_R) {
  *local = world_R_parent.transpose() * want;
  *world_R = world_R_parent * *local;
}

// Orientation error of the achieved end joint against the wanted orientation, degrees.
inline double OrientationErrorDeg(const Mat3& world_R, const Mat3& target_R) {
  return RotationAngle(world_R.transpose() * target_R) * kRadToDeg;
}

// Goal met (ik.h); the orientation counts only when the goal gives one.
inline bool GoalMet(double position_error, double scale, bool orientation_goal,
                    double orientation_error_deg) {
  return position_error <= kPositionTolerance * scale &&
         (!orientation_goal || orientation_error_deg <= kOrientationToleranceDeg);
}

// Status of a solve that needed no collar or chest adjustment.
inline SolveStatus StatusOf(bool unreachable, bool met) {
  if (unreachable) return SolveStatus::kUnreachable;
  if (!met) return SolveStatus::kLimited;
  return SolveStatus::kReached;
}

// Sorts a clamped list into role order.
inline void SortClamped(FixedList<roles::Role, 8>* list) { std::sort(list->begin(), list->end()); }

}  // namespace mwarp::ik::internal
