// Analytic 7-DOF head IK (chest 3, neck 1, head 3). Conventions: head.h.
#include "ik/head.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "ik/chain3.h"
#include "ik/geometry.h"
#include "ik/swivel.h"

namespace mwarp::ik {

using internal::AddClamped;
using internal::AngleBetween;
using internal::kTiny;
using internal::MinimalRotation;
using internal::NormalizedOr;
using internal::SignedAngleAbout;

namespace {

constexpr int kChest = 0;
constexpr int kNeck = 1;
constexpr int kHead = 2;

// Unit component of v perpendicular to unit u; zero when v is (almost) along u.
Vec3 PerpendicularPart(const Vec3& v, const Vec3& u) {
  const Vec3 w = v - v.dot(u) * u;
  return w.norm() > 1e-9 * std::max(1.0, v.norm()) ? Vec3(w.normalized()) : Vec3::Zero();
}

}  // namespace

HeadSolver::HeadSolver(const figure::Figure& figure)
    : anatomy_(&figure.anatomy()), limits_(figure.limits()) {
  using figure::Role;
  internal::CheckLimits(limits_);
  chain_ = internal::MapChain<3>(anatomy_->skeleton(), anatomy_->roles(),
                                 {Role::kChest, Role::kNeck, Role::kHead}, "head");
  if (anatomy_->neck_joint() >= 0) chain_[kNeck] = anatomy_->neck_joint();
}

void HeadSolver::Prepare(std::span<const double> frame, HeadFrame* out) const {
  const skeleton::Skeleton& s = anatomy_->skeleton();
  MWARP_ASSERT(frame.size() >= static_cast<std::size_t>(s.num_channels()), "frame too short");
  const int hips = anatomy_->hips_joint();
  const bool spine = hips != chain_[kChest] && internal::IsAncestor(s, hips, chain_[kChest]);
  internal::PrepareChain(s, chain_, frame, &out->world_R_chest_parent, out->parent_R_joint,
                         out->prev_R_parent, out->prev_p_joint, out->world_R_joint,
                         out->p_world_joint, spine ? hips : -1, &out->world_R_hips);
  const Vec3* p = out->p_world_joint;
  const Mat3* r = out->world_R_joint;
  out->angles = figure::LimitAngles{};
  if (spine) out->angles.spine = anatomy_->MeasureSpine(out->world_R_hips, r[kChest]);
  figure::HeadAngles& h = out->angles.head;
  h.present = true;
  h.neck_bend = anatomy_->NeckBend(p[kChest], p[kNeck], p[kHead]);
  anatomy_->HeadSwingTwist(r[kChest], r[kHead], &h.head_swing, &h.head_twist);
  out->limits = figure::WidenedLimits(limits_, out->angles, -1);
  out->plane_angle = 0.0;
  const Vec3 ch = p[kHead] - p[kChest];
  if (ch.norm() > kTiny) {
    const Vec3 u = ch.normalized();
    const Vec3 w = PerpendicularPart(r[kHead] * anatomy_->head_end_axis(), u);
    const Vec3 n = PerpendicularPart(p[kNeck] - p[kChest], u);
    if (w.norm() > 0.5 && n.norm() > 0.5) out->plane_angle = SignedAngleAbout(w, n, u);
  }
}

ChainResult HeadSolver::Solve(std::span<const double> frame, const HeadGoal& goal) const {
  HeadFrame f;
  Prepare(frame, &f);
  ChainResult r;
  Solve(f, goal, &r);
  return r;
}

void HeadSolver::Solve(const HeadFrame& f, const HeadGoal& goal, ChainResult* out) const {
  *out = ChainResult{};
  Mat3 local[3] = {f.parent_R_joint[0], f.parent_R_joint[1], f.parent_R_joint[2]};
  internal::ChainPose<3> cur = internal::CapturedPose<3>(f);
  const Vec3& goal_p = goal.p_world_head;
  const Mat3 target_R = internal::TargetRotation(goal.world_R_head, f.world_R_joint[kHead]);
  const double lu = f.prev_p_joint[kNeck].norm();
  const double ll = f.prev_p_joint[kHead].norm();
  const double scale = lu + ll;
  out->chain_length = scale;
  auto finish_errors = [&]() {
    out->p_world_end = cur.p_world[kHead];
    out->position_error = (cur.p_world[kHead] - goal_p).norm();
    out->orientation_error_deg = internal::OrientationErrorDeg(cur.world_R[kHead], target_R);
  };
  if (internal::IsDegenerate(lu, ll)) {
    out->status = SolveStatus::kDegenerate;
    finish_errors();
    return;
  }
  const figure::JointLimits& lim = f.limits;
  const Vec3& up_c = anatomy_->chest_up();
  FixedList<figure::Role, 8>& clamped = out->clamped;
  bool unreachable = false;
  bool chest_neck_changed = false;
  const Vec3& C = f.p_world_joint[kChest];
  const Vec3& N0 = f.p_world_joint[kNeck];
  const Vec3& H0 = f.p_world_joint[kHead];
  const double moved = (goal_p - H0).norm();
  // The captured head position is met by the captured chest and neck (kept exactly).
  if (moved > 1e-12 * scale) {
    // Step 1: the neck's place.
    const Vec3 ch = goal_p - C;
    const Vec3 ch0 = H0 - C;
    const Vec3 u = NormalizedOr(ch, NormalizedOr(ch0, f.world_R_joint[kChest] * up_c));
    const Vec3 u0 = NormalizedOr(ch0, u);
    const Vec3 captured_pole = PerpendicularPart(N0 - C, u0);
    Vec3 pole = captured_pole.norm() > 0.5 ? CarryPole(u0, u, captured_pole) : Vec3::Zero();
    {
      const Vec3 e = target_R * anatomy_->head_end_axis();
      const double sine = (e - e.dot(u) * u).norm();
      const Vec3 w = PerpendicularPart(e, u);
      if (w.norm() > 0.5) {
        const Vec3 plane_pole = Eigen::AngleAxisd(f.plane_angle, u) * w;
        const double weight = pole.norm() > 0.5 ? std::clamp((sine - 0.1) / 0.3, 0.0, 1.0) *
                                                      std::min(1.0, moved / (0.25 * scale))
                                                : 1.0;
        const Vec3 mixed = weight * plane_pole + (1.0 - weight) * pole;
        if (mixed.norm() > 1e-6) pole = mixed.normalized();
      }
    }
    if (pole.norm() < 0.5) {
      pole = PerpendicularPart(f.world_R_joint[kChest] * internal::AnyPerpendicular(up_c), u);
      if (pole.norm() < 0.5) pole = internal::AnyPerpendicular(u);
    }
    // The neck's bend limit as an interior angle (widened by the captured bend, less 1e-9 rad so
    // that a goal at the captured distance is not lost to rounding at the boundary).
    const double interior_min =
        std::max(0.0, anatomy_->neck_rest_interior() - lim.neck_bend_max - 1e-9);
    const double d_min = internal::MinReach(lu, ll, std::cos(interior_min));
    const double dist = ch.norm();
    if (dist > scale * (1.0 + 1e-12) || dist < d_min * (1.0 - 1e-12)) unreachable = true;
    const double d = std::clamp(dist, d_min, scale);
    const double cos_a = d > kTiny * scale
                             ? std::clamp((lu * lu + d * d - ll * ll) / (2.0 * lu * d), -1.0, 1.0)
                             : 1.0;
    const Vec3 n_new = C + lu * (cos_a * u + std::sqrt(std::max(0.0, 1.0 - cos_a * cos_a)) * pole);
    // Step 2: the chest bends (least rotation of C -> N), within the spine's limits.
    Mat3 chest_R = MinimalRotation(N0 - C, n_new - C) * f.world_R_joint[kChest];
    if (f.angles.spine.present && anatomy_->ClampSpine(lim, f.world_R_hips, &chest_R)) {
      AddClamped(figure::Role::kChest, &clamped);
    }
    local[kChest] = f.world_R_chest_parent.transpose() * chest_R;
    internal::ChainFk(f, f.world_R_chest_parent, C, local, &cur);
    // Step 3: the neck turns N -> H onto N -> H* (least rotation).
    const Vec3 nh = cur.p_world[kHead] - cur.p_world[kNeck];
    const Vec3 nh_goal = goal_p - cur.p_world[kNeck];
    if (nh_goal.norm() > kTiny * scale) {
      const Mat3 neck_R = MinimalRotation(nh, nh_goal) * cur.world_R[kNeck];
      local[kNeck] = (cur.world_R[kChest] * f.prev_R_parent[kNeck]).transpose() * neck_R;
      internal::ChainFk(f, f.world_R_chest_parent, C, local, &cur);
    }
    // The neck's bend limit (reached when the spine's limit held the chest short of its place).
    const double bend = anatomy_->NeckBend(C, cur.p_world[kNeck], cur.p_world[kHead]);
    if (bend > lim.neck_bend_max + internal::kLimitSlack) {
      const Vec3 a = cur.p_world[kNeck] - C;
      const Vec3 b = cur.p_world[kHead] - cur.p_world[kNeck];
      const Vec3 n = a.cross(b);
      if (n.norm() > kTiny * scale * scale) {
        const Mat3 neck_R =
            Eigen::AngleAxisd(-(bend - lim.neck_bend_max), n.normalized()).toRotationMatrix() *
            cur.world_R[kNeck];
        local[kNeck] = (cur.world_R[kChest] * f.prev_R_parent[kNeck]).transpose() * neck_R;
        internal::ChainFk(f, f.world_R_chest_parent, C, local, &cur);
      }
      AddClamped(figure::Role::kNeck, &clamped);
    }
    if (unreachable && dist < scale) AddClamped(figure::Role::kNeck, &clamped);
    chest_neck_changed = true;
  }
  // Step 4: the wanted head orientation, held within its swing / twist relative to the chest.
  const bool keep_head = !chest_neck_changed && !goal.world_R_head;
  if (!keep_head) {
    Mat3 want = target_R;
    if (anatomy_->ClampHead(lim, cur.world_R[kChest], &want)) {
      AddClamped(figure::Role::kHead, &clamped);
    }
    internal::OrientJoint(cur.world_R[kNeck] * f.prev_R_parent[kHead], want, &local[kHead],
                          &cur.world_R[kHead]);
  }
  if (chest_neck_changed) {
    out->rotations.push_back({chain_[kChest], local[kChest]});
    out->rotations.push_back({chain_[kNeck], local[kNeck]});
    out->chest_moved = true;
  }
  if (!keep_head) out->rotations.push_back({chain_[kHead], local[kHead]});
  finish_errors();
  out->status = internal::StatusOf(
      unreachable, internal::GoalMet(out->position_error, scale, goal.world_R_head.has_value(),
                                     out->orientation_error_deg));
  internal::SortClamped(&clamped);
}

}  // namespace mwarp::ik
