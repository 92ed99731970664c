// Analytic 7-DOF leg IK (hip 3, knee 1, ankle 3) and the root (hips) adjustment that brings leg
// goals into reach. Conventions: ik.h.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "ik/chain3.h"
#include "ik/euler_fast.h"
#include "ik/geometry.h"
#include "ik/ik.h"
#include "ik/two_bone.h"

namespace mwarp::ik {

using internal::AddClamped;
using internal::AngleBetween;
using internal::AnyPerpendicular;
using internal::ClampToCone;
using internal::IsAncestor;
using internal::kLimitSlack;
using internal::kTiny;
using internal::MapChain;
using internal::MinimalRotation;
using internal::NormalizedOr;
using internal::RestPositions;
using internal::RotationAngle;

namespace {

constexpr int kHip = 0;
constexpr int kKnee = 1;
constexpr int kAnkle = 2;

// The knee limit widened by the captured knee, less 1e-9 rad so that a goal at the captured
// distance is not lost to rounding at the boundary.
double KneeInteriorMin(const JointLimits& limits, const LegFrame& f) {
  return std::min(limits.knee_interior_min, f.knee_interior - 1e-9);
}

}  // namespace

std::string_view StatusName(ChainStatus s) {
  switch (s) {
    case ChainStatus::kReached:
      return "reached";
    case ChainStatus::kLimited:
      return "limited";
    case ChainStatus::kUnreachable:
      return "unreachable";
    case ChainStatus::kDegenerate:
      return "degenerate";
  }
  return "degenerate";
}

LegSolver::LegSolver(const skeleton::Skeleton& skeleton, const roles::RoleMap& roles, Side side,
                     const JointLimits& limits, std::span<const double> reference_frame)
    : skeleton_(&skeleton),
      side_(side),
      mirror_(side == Side::kRight ? 1.0 : -1.0),
      limits_(limits) {
  using roles::Role;
  const bool right = side == Side::kRight;
  chain_roles_ = {right ? Role::kRightHip : Role::kLeftHip,
                  right ? Role::kRightKnee : Role::kLeftKnee,
                  right ? Role::kRightAnkle : Role::kLeftAnkle};
  internal::CheckLimits(limits);
  chain_ = MapChain(skeleton, roles, chain_roles_, "leg");
  MWARP_ASSERT(reference_frame.size() >= static_cast<std::size_t>(skeleton.num_channels()),
               "reference frame too short");
  hips_ = roles[Role::kHips];
  if (hips_ < 0 || hips_ == chain_[kHip] || !IsAncestor(skeleton, hips_, chain_[kHip])) {
    hips_ = skeleton.joint(chain_[kHip]).parent;
    if (hips_ == kNoParent) hips_ = chain_[kHip];
  }
  const std::vector<Vec3> rest = RestPositions(skeleton, reference_frame);
  auto at = [&](int j) { return rest[static_cast<std::size_t>(j)]; };
  const Vec3 hips = at(hips_);
  Vec3 up = Vec3::Zero();
  for (Role r : {Role::kChest, Role::kNeck, Role::kHead}) {
    if (roles[r] >= 0 && up.norm() < kTiny) up = at(roles[r]) - hips;
  }
  if (up.norm() < kTiny) up = at(chain_[kHip]) - at(chain_[kKnee]);
  up = NormalizedOr(up, Vec3::UnitY());
  const int lh = roles[Role::kLeftHip];
  const int rh = roles[Role::kRightHip];
  Vec3 right_dir = Vec3::Zero();
  if (lh >= 0 && rh >= 0) right_dir = at(rh) - at(lh);
  if (right_dir.norm() < kTiny) right_dir = mirror_ * (at(chain_[kHip]) - hips);
  internal::AnatomicalAxes(up, right_dir, &right_, &forward_, &up_);
  femur_axis_ = NormalizedOr(at(chain_[kKnee]) - at(chain_[kHip]), -up_);
  // Foot axis: towards the ankle's first child joint (the toe), else its End Site.
  foot_axis_ =
      NormalizedOr(internal::EndBoneOffset(skeleton, chain_[kAnkle], reference_frame), forward_);
  hip_axis_p_ = AnatomicalToPelvis(limits_.hip.axis);
}

Vec3 LegSolver::AnatomicalToPelvis(const Vec3& c) const {
  return internal::AnatomicalDirection(c, mirror_, right_, up_, forward_);
}

double LegSolver::HipTwistOf(const Mat3& hips_R_hip) const {
  return internal::TwistAfterSwing(femur_axis_, hips_R_hip);
}

void LegSolver::Prepare(std::span<const double> frame, LegFrame* out) const {
  const skeleton::Skeleton& s = *skeleton_;
  internal::CopyFrame(s, frame, &out->values);
  internal::PrepareChain(s, chain_, frame, &out->world_R_hip_parent, out->parent_R_joint,
                         out->prev_R_parent, out->prev_p_joint, out->world_R_joint,
                         out->p_world_joint, hips_, &out->world_R_hips);
  const Vec3* p = out->p_world_joint;
  out->knee_interior = AngleBetween(p[kHip] - p[kKnee], p[kAnkle] - p[kKnee]);
  out->hip_swing = AngleBetween(out->world_R_hips.transpose() * (p[kKnee] - p[kHip]), hip_axis_p_);
  out->hip_twist = HipTwistOf(out->world_R_hips.transpose() * out->world_R_joint[kHip]);
  out->ankle_angle = AngleBetween(out->world_R_joint[kAnkle] * foot_axis_, p[kAnkle] - p[kKnee]);
}

void LegSolver::Reach(const LegFrame& f, Vec3* p_world_hip, double* d_min, double* d_max) const {
  const double lu = f.prev_p_joint[kKnee].norm();
  const double ll = f.prev_p_joint[kAnkle].norm();
  const double min_interior = KneeInteriorMin(limits_, f);
  *p_world_hip = f.p_world_joint[kHip];
  *d_min = internal::MinReach(lu, ll, std::cos(min_interior));
  *d_max = lu + ll;
}

LegResult LegSolver::Solve(std::span<const double> frame, const LegGoal& goal) const {
  LegFrame f;
  Prepare(frame, &f);
  LegResult r;
  Solve(f, goal, &r);
  return r;
}

void LegSolver::Solve(const LegFrame& f, const LegGoal& goal, LegResult* out) const {
  out->frame.assign(f.values.begin(), f.values.end());
  out->clamped.clear();
  Mat3 local[3] = {f.parent_R_joint[0], f.parent_R_joint[1], f.parent_R_joint[2]};
  internal::ChainPose<3> cur = internal::CapturedPose<3>(f);
  auto fk = [&]() {
    internal::ChainFk(f, f.world_R_hip_parent, f.p_world_joint[kHip], local, &cur);
  };
  const Vec3& goal_p = goal.p_world_ankle;
  const Mat3 target_R = internal::TargetRotation(goal.world_R_ankle, f.world_R_joint[kAnkle]);
  const double lu = f.prev_p_joint[kKnee].norm();
  const double ll = f.prev_p_joint[kAnkle].norm();
  const double scale = lu + ll;
  out->leg_length = scale;
  auto finish = [&]() {
    out->p_world_ankle = cur.p_world[kAnkle];
    out->position_error = (cur.p_world[kAnkle] - goal_p).norm();
    out->orientation_error_deg = internal::OrientationErrorDeg(cur.world_R[kAnkle], target_R);
    out->knee_interior_deg = AngleBetween(cur.p_world[kHip] - cur.p_world[kKnee],
                                          cur.p_world[kAnkle] - cur.p_world[kKnee]) *
                             kRadToDeg;
  };
  if (internal::IsDegenerate(lu, ll)) {
    out->status = ChainStatus::kDegenerate;
    finish();
    return;
  }
  const double min_interior = KneeInteriorMin(limits_, f);
  bool unreachable = false;
  bool hip_knee_changed = false;
  // The captured ankle is the captured leg: keep hip and knee exactly (re-deriving them near a
  // straight knee would turn rounding into sqrt(eps) bends).
  if ((goal_p - f.p_world_joint[kAnkle]).norm() > 1e-12 * scale) {
    const TwoBoneChain tb =
        internal::TwoBoneAt(f, kKnee, f.p_world_joint[kHip], f.world_R_joint[kHip]);
    Vec3 pole = CapturedPole(tb);
    if (pole.norm() < 0.5) pole = f.world_R_hips * forward_;
    const TwoBoneSolution sol = SolveTwoBone(tb, goal_p, pole, min_interior);
    local[kHip] = f.world_R_hip_parent.transpose() * sol.world_R_root;
    local[kKnee] = f.parent_R_joint[kKnee] * sol.mid_R_bend;
    hip_knee_changed = true;
    fk();
    if (!sol.in_reach) {
      unreachable = true;
      if ((goal_p - f.p_world_joint[kHip]).norm() < scale * 0.5) {
        AddClamped(chain_roles_[kKnee], &out->clamped);
      }
    }
    // Hip cone: hold the femur on the cone's boundary (the ankle then misses the goal).
    const Vec3 cone_w = f.world_R_hips * hip_axis_p_;
    const Vec3 femur = cur.p_world[kKnee] - cur.p_world[kHip];
    const double cone_max = std::max(limits_.hip.swing_max, f.hip_swing);
    if (AngleBetween(femur, cone_w) > cone_max + kLimitSlack) {
      const Vec3 on_cone = ClampToCone(femur.normalized(), cone_w, cone_max);
      local[kHip] =
          f.world_R_hip_parent.transpose() * MinimalRotation(femur, on_cone) * cur.world_R[kHip];
      AddClamped(chain_roles_[kHip], &out->clamped);
      fk();
    }
    // Hip twist about the femur, relative to the pelvis.
    const double twist = HipTwistOf(f.world_R_hips.transpose() * cur.world_R[kHip]);
    const double tmin = std::min(limits_.hip_twist_min, f.hip_twist);
    const double tmax = std::max(limits_.hip_twist_max, f.hip_twist);
    if (twist < tmin - kLimitSlack || twist > tmax + kLimitSlack) {
      const double delta = std::clamp(twist, tmin, tmax) - twist;
      local[kHip] = local[kHip] * Eigen::AngleAxisd(delta, femur_axis_).toRotationMatrix();
      AddClamped(chain_roles_[kHip], &out->clamped);
      fk();
    }
  }
  // Ankle: the wanted foot orientation, unless the foot would leave its range against the shank.
  const bool keep_ankle = !hip_knee_changed && !goal.world_R_ankle;
  if (!keep_ankle) {
    Mat3 want = target_R;
    const Vec3 shank = cur.p_world[kAnkle] - cur.p_world[kKnee];
    const Vec3 foot = want * foot_axis_;
    const double angle = AngleBetween(foot, shank);
    const double lo = std::min(limits_.ankle_min, f.ankle_angle);
    const double hi = std::max(limits_.ankle_max, f.ankle_angle);
    if (angle < lo - kLimitSlack || angle > hi + kLimitSlack) {
      Vec3 axis = shank.cross(foot);  // turning the foot about it by +t opens the angle by t
      axis = axis.norm() > kTiny * scale ? Vec3(axis.normalized()) : AnyPerpendicular(shank);
      want = Eigen::AngleAxisd(std::clamp(angle, lo, hi) - angle, axis).toRotationMatrix() * want;
      AddClamped(chain_roles_[kAnkle], &out->clamped);
    }
    internal::OrientJoint(cur.world_R[kKnee] * f.prev_R_parent[kAnkle], want, &local[kAnkle],
                          &cur.world_R[kAnkle]);
  }
  const skeleton::Skeleton& s = *skeleton_;
  std::span<double> dst(out->frame);
  const std::span<const double> ref(f.values);
  if (hip_knee_changed) {
    internal::SetLocalRotationFast(s, chain_[kHip], local[kHip], ref, dst);
    internal::SetLocalRotationFast(s, chain_[kKnee], local[kKnee], ref, dst);
  }
  if (!keep_ankle) internal::SetLocalRotationFast(s, chain_[kAnkle], local[kAnkle], ref, dst);
  finish();
  out->status = internal::ChainStatusOf(
      unreachable, internal::GoalMet(out->position_error, scale, goal.world_R_ankle.has_value(),
                                     out->orientation_error_deg));
  std::sort(out->clamped.begin(), out->clamped.end());
}

// ---- Root adjustment -----------------------------------------------------------------------

namespace {

struct Shell {
  Vec3 c;  // goal - hip (after the turn): the translation t must satisfy d_min <= |c - t| <= d_max
  double d_min, d_max;
};

// Relative slack of "in reach", as in SolveTwoBone, and the inward margin candidates aim for.
constexpr double kReachSlack = 1e-12;
constexpr double kMargin = 1e-13;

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
