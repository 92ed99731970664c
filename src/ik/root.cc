// The root (hips) adjustment. Conventions: root.h.
#include "ik/root.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "ik/geometry.h"

namespace mwarp::ik {

using internal::AnyPerpendicular;
using internal::kTiny;
using internal::MinimalRotation;
using internal::RotationAngle;

namespace {

struct Shell {
  Vec3 c;  // goal - hip (after the turn): the translation t must satisfy d_min <= |c - t| <= d_max
  double d_min, d_max;
};

// Relative slack of "in reach", as in SolveTwoBone, and the inward margin candidates aim for: the
// hips' move reaches the written frame through a displacement curve fitted to 1e-9 (warp.h), so
// the goal is put 1e-9 of the leg inside its shell, not on it.
constexpr double kReachSlack = 1e-12;
constexpr double kMargin = 1e-9;

double Violation(const std::vector<Shell>& shells, const Vec3& t) {
  double v = 0.0;
  for (const Shell& s : shells) {
    const double d = (s.c - t).norm();
    const double slack = kReachSlack * s.d_max;
    v += std::max(0.0, d - s.d_max - slack) + std::max(0.0, s.d_min - slack - d);
  }
  return v;
}

// Shortest t in every shell; `best_effort` gets the least-violating candidate when none is.
bool FindTranslation(const std::vector<Shell>& shells, Vec3* t_out) {
  std::vector<Vec3> cands;
  cands.push_back(Vec3::Zero());
  for (const Shell& s : shells) {
    const double n = s.c.norm();
    const Vec3 dir = n > kTiny * s.d_max ? Vec3(s.c / n) : Vec3::UnitX();
    const double r = std::clamp(n, s.d_min * (1.0 + kMargin), s.d_max * (1.0 - kMargin));
    cands.push_back(s.c - r * dir);
  }
  for (std::size_t i = 0; i < shells.size(); ++i) {
    for (std::size_t j = i + 1; j < shells.size(); ++j) {
      const Vec3 cij = shells[j].c - shells[i].c;
      const double dist = cij.norm();
      if (dist < kTiny * (shells[i].d_max + shells[j].d_max)) continue;
      const Vec3 e = cij / dist;
      for (double ri : {shells[i].d_min * (1.0 + kMargin), shells[i].d_max * (1.0 - kMargin)}) {
        for (double rj : {shells[j].d_min * (1.0 + kMargin), shells[j].d_max * (1.0 - kMargin)}) {
          if (ri <= 0.0 || rj <= 0.0) continue;
          const double a = (dist * dist + ri * ri - rj * rj) / (2.0 * dist);
          const double h2 = ri * ri - a * a;
          if (h2 < 0.0) continue;
          const Vec3 m = shells[i].c + a * e;
          Vec3 w = -m - (-m).dot(e) * e;
          w = w.norm() > kTiny * ri ? Vec3(w.normalized()) : AnyPerpendicular(e);
          cands.push_back(m + std::sqrt(h2) * w);
        }
      }
    }
  }
  double best_norm = std::numeric_limits<double>::infinity();
  bool found = false;
  for (const Vec3& t : cands) {
    if (Violation(shells, t) == 0.0 && t.norm() < best_norm) {
      best_norm = t.norm();
      *t_out = t;
      found = true;
    }
  }
  if (found) return true;
  double best_v = std::numeric_limits<double>::infinity();
  for (const Vec3& t : cands) {
    const double v = Violation(shells, t);
    if (v < best_v) {
      best_v = v;
      *t_out = t;
    }
  }
  return false;
}

std::vector<Shell> Shells(std::span<const LegReach> legs, const Mat3& turn, const Vec3& pivot) {
  std::vector<Shell> shells;
  for (const LegReach& l : legs) {
    const Vec3 hip = pivot + turn * (l.p_world_hip - pivot);
    shells.push_back({l.p_world_goal - hip, l.d_min, l.d_max});
  }
  return shells;
}

}  // namespace

RootAdjustment SolveRootAdjustment(std::span<const LegReach> legs, const Vec3& pivot) {
  RootAdjustment out;
  out.pivot = pivot;
  std::vector<Shell> shells = Shells(legs, Mat3::Identity(), pivot);
  if (Violation(shells, Vec3::Zero()) == 0.0) {
    out.feasible = true;
    return out;
  }
  out.needed = true;
  Vec3 t = Vec3::Zero();
  if (FindTranslation(shells, &t)) {
    out.translation = t;
    out.feasible = true;
    return out;
  }
  Vec3 best_t = t;
  if (legs.size() >= 2) {
    const Vec3 a = legs[1].p_world_hip - legs[0].p_world_hip;
    const Vec3 b = legs[1].p_world_goal - legs[0].p_world_goal;
    if (a.norm() > kTiny && b.norm() > kTiny) {
      const Mat3 turn = MinimalRotation(a, b);
      shells = Shells(legs, turn, pivot);
      if (FindTranslation(shells, &t)) {
        out.world_R_turn = turn;
        out.translation = t;
        out.feasible = true;
        return out;
      }
    }
  }
  out.translation = best_t;  // best effort, no turn
  return out;
}

bool ApplyRootAdjustment(const skeleton::Skeleton& s, int hips, const RootAdjustment& adj,
                         std::span<const double> reference, std::span<double> frame) {
  const skeleton::Joint& jt = s.joint(hips);
  const bool turns = RotationAngle(adj.world_R_turn) > 0.0;
  const bool moves = adj.translation.norm() > 0.0 || turns;
  for (int ch : jt.position_channel) {
    if (moves && ch < 0) return false;
  }
  if (turns && !jt.euler_order) return false;
  skeleton::Pose pose;
  skeleton::ComputePose(s, frame, &pose);
  const auto j = static_cast<std::size_t>(hips);
  const Vec3 p = pose.p_world[j];
  const Mat3 r = pose.world_R_joint[j];
  Mat3 parent_R = Mat3::Identity();
  Vec3 parent_p = Vec3::Zero();
  if (jt.parent != kNoParent) {
    parent_R = pose.world_R_joint[static_cast<std::size_t>(jt.parent)];
    parent_p = pose.p_world[static_cast<std::size_t>(jt.parent)];
  }
  const Vec3 p_new = adj.pivot + adj.world_R_turn * (p - adj.pivot) + adj.translation;
  if (moves) s.SetLocalTranslation(hips, parent_R.transpose() * (p_new - parent_p), frame);
  if (turns)
    s.SetLocalRotation(hips, parent_R.transpose() * adj.world_R_turn * r, reference, frame);
  return true;
}

}  // namespace mwarp::ik
