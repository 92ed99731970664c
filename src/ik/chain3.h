// Internal to src/ik: helpers of the chain solvers (arm.cc, leg.cc, head.cc), not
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
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/types.h"
#include "figure/limits.h"
#include "figure/roles.h"
#include "ik/chain.h"
#include "ik/geometry.h"
#include "ik/two_bone.h"
#include "skeleton/skeleton.h"

namespace mwarp::ik::internal {

using figure::kLimitSlack;
using skeleton::IsAncestor;
using skeleton::RestPositions;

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

inline void AddClamped(figure::Role r, FixedList<figure::Role, 8>* list) {
  if (!list->contains(r)) list->push_back(r);
}

// Shared constructor check: throws InputError("", 0, 0, "joint limits: ...") when invalid.
inline void CheckLimits(const figure::JointLimits& limits) {
  if (const std::string msg = limits.Validate(); !msg.empty()) {
    throw InputError("", 0, 0, "joint limits: " + msg);
  }
}

// Shared constructor checks of the chains: every role mapped, three rotation channels, each joint
// below the previous one (`allow_repeats`: or the same joint, as the arm has always accepted).
// `what` names the chain in the messages ("arm", "leg", "head").
template <std::size_t N>
std::array<int, N> MapChain(const skeleton::Skeleton& s, const figure::RoleMap& roles,
                            const std::array<figure::Role, N>& chain_roles, const char* what,
                            bool allow_repeats = false) {
  std::array<int, N> chain{};
  for (std::size_t k = 0; k < N; ++k) {
    const int j = roles[chain_roles[k]];
    if (j < 0) {
      throw InputError("", 0, 0,
                       std::string(what) + " IK needs role " +
                           std::string(figure::RoleKey(chain_roles[k])) + ", which is not mapped");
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

// Soft reach (arm.h step 2, leg.h): a goal farther than reach - band from `p_world_root`, band =
// soft_reach x reach, is pulled towards the root to knee + band (1 - exp(-(d - knee) / band)),
// knee = reach - band, so the chain approaches full reach smoothly and never snaps straight.
// Nothing for soft_reach = 0 or a goal within `min_distance` of the root. Returns whether the goal
// was pulled (`shortfall`: by how much; set only then).
inline bool SoftenGoal(const Vec3& p_world_root, double soft_reach, double reach,
                       double min_distance, Vec3* p_world_goal, double* shortfall) {
  const Vec3 g = *p_world_goal - p_world_root;
  const double d = g.norm();
  if (!(soft_reach > 0.0 && d > min_distance)) return false;
  const double band = soft_reach * reach;
  const double knee = reach - band;
  if (!(d > knee)) return false;
  const double soft = knee + band * (1.0 - std::exp(-(d - knee) / band));
  *p_world_goal = p_world_root + g * (soft / d);
  *shortfall = d - soft;
  return true;
}

// Sorts a clamped list into role order.
inline void SortClamped(FixedList<figure::Role, 8>* list) { std::sort(list->begin(), list->end()); }

}  // namespace mwarp::ik::internal
