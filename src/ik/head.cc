// Analytic 7-DOF head IK (chest 3, neck 1, head 3), the paper's section 4.8 planar construction.
// Conventions: ik.h.
#include <algorithm>
#include <cmath>
#include <string>

#include "ik/chain3.h"
#include "ik/euler_fast.h"
#include "ik/geometry.h"
#include "ik/ik.h"
#include "ik/two_bone.h"

namespace mwarp::ik {

using internal::AddClamped;
using internal::AngleBetween;
using internal::ClampSwingTwist;
using internal::kLimitSlack;
using internal::kTiny;
using internal::MapChain;
using internal::NormalizedOr;
using internal::RestPositions;
using internal::SignedAngleAbout;
using internal::SwingTwist;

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

HeadSolver::HeadSolver(const skeleton::Skeleton& skeleton, const roles::RoleMap& roles,
                       const JointLimits& limits, std::span<const double> reference_frame)
    : skeleton_(&skeleton), limits_(limits) {
  using roles::Role;
  internal::CheckLimits(limits);
  chain_ = MapChain<3>(skeleton, roles, {Role::kChest, Role::kNeck, Role::kHead}, "head");
  MWARP_ASSERT(reference_frame.size() >= static_cast<std::size_t>(skeleton.num_channels()),
               "reference frame too short");
  const std::vector<Vec3> rest = RestPositions(skeleton, reference_frame);
  auto at = [&](int j) { return rest[static_cast<std::size_t>(j)]; };
  // A neck joint at the chest's origin (CMU's Neck, OFFSET 0 0 0, with Neck1 above) cannot bend
  // the chain: the hinge is the first joint between neck and head that lies off the chest.
  const double reach = (at(chain_[kHead]) - at(chain_[kChest])).norm();
  if ((at(chain_[kNeck]) - at(chain_[kChest])).norm() <= 1e-6 * reach) {
    int path[256];
    int n = 0;
    for (int j = skeleton.joint(chain_[kHead]).parent;
         j != chain_[kNeck] && j != kNoParent && n < 256; j = skeleton.joint(j).parent) {
      path[n++] = j;
    }
    for (int i = n - 1; i >= 0; --i) {
      if ((at(path[i]) - at(chain_[kChest])).norm() > 1e-6 * reach &&
          skeleton.joint(path[i]).euler_order) {
        chain_[kNeck] = path[i];
        break;
      }
    }
  }
  up_ = NormalizedOr(at(chain_[kNeck]) - at(chain_[kChest]),
                     NormalizedOr(at(chain_[kHead]) - at(chain_[kChest]), Vec3::UnitY()));
  // Head end E: the head's first child joint with a non-zero offset, else its End Site.
  end_axis_ = NormalizedOr(internal::EndBoneOffset(skeleton, chain_[kHead], reference_frame), up_);
}

void HeadSolver::Prepare(std::span<const double> frame, HeadFrame* out) const {
  const skeleton::Skeleton& s = *skeleton_;
  internal::CopyFrame(s, frame, &out->values);
  internal::PrepareChain(s, chain_, frame, &out->world_R_chest_parent, out->parent_R_joint,
                         out->prev_R_parent, out->prev_p_joint, out->world_R_joint,
                         out->p_world_joint);
  const Vec3* p = out->p_world_joint;
  out->neck_interior = AngleBetween(p[kChest] - p[kNeck], p[kHead] - p[kNeck]);
  SwingTwist(up_, out->parent_R_joint[kChest], &out->chest_swing, &out->chest_twist);
  SwingTwist(up_, out->world_R_joint[kChest].transpose() * out->world_R_joint[kHead],
             &out->head_swing, &out->head_twist);
  out->plane_angle = 0.0;
  const Vec3 ch = p[kHead] - p[kChest];
  if (ch.norm() > kTiny) {
    const Vec3 u = ch.normalized();
    const Vec3 w = PerpendicularPart(out->world_R_joint[kHead] * end_axis_, u);
    const Vec3 n = PerpendicularPart(p[kNeck] - p[kChest], u);
    if (w.norm() > 0.5 && n.norm() > 0.5) out->plane_angle = SignedAngleAbout(w, n, u);
  }
}

HeadResult HeadSolver::Solve(std::span<const double> frame, const HeadGoal& goal) const {
  HeadFrame f;
  Prepare(frame, &f);
  HeadResult r;
  Solve(f, goal, &r);
  return r;
}

void HeadSolver::Solve(const HeadFrame& f, const HeadGoal& goal, HeadResult* out) const {
  out->frame.assign(f.values.begin(), f.values.end());
  out->clamped.clear();
  out->chest_moved = false;
  Mat3 local[3] = {f.parent_R_joint[0], f.parent_R_joint[1], f.parent_R_joint[2]};
  internal::ChainPose<3> cur = internal::CapturedPose<3>(f);
  const Vec3& goal_p = goal.p_world_head;
  const Mat3 target_R = internal::TargetRotation(goal.world_R_head, f.world_R_joint[kHead]);
  const double lu = f.prev_p_joint[kNeck].norm();
  const double ll = f.prev_p_joint[kHead].norm();
  const double scale = lu + ll;
  out->chain_length = scale;
  auto finish = [&]() {
    out->p_world_head = cur.p_world[kHead];
    out->position_error = (cur.p_world[kHead] - goal_p).norm();
    out->orientation_error_deg = internal::OrientationErrorDeg(cur.world_R[kHead], target_R);
  };
  if (internal::IsDegenerate(lu, ll)) {
    out->status = ChainStatus::kDegenerate;
    finish();
    return;
  }
  bool unreachable = false;
  bool chest_neck_changed = false;
  // The captured head position is met by the captured chest and neck (kept exactly).
  if ((goal_p - f.p_world_joint[kHead]).norm() > 1e-12 * scale) {
    const TwoBoneChain tb =
        internal::TwoBoneAt(f, kNeck, f.p_world_joint[kChest], f.world_R_joint[kChest]);
    // The plane (E, H, C): E = H + |EH| * (target_R * end axis). The neck goes on the circle at
    // the captured angle from that plane (0 for the paper's planar neck).
    // When E lies almost on the C -> H line (an upright head on a straight neck) that plane is
    // ill-defined, so the pole blends, by the sine s of the angle between H -> E and C -> H, from
    // the captured pole carried by the least rotation of C -> H (s <= 0.1) to the plane's (s >=
    // 0.4). Both agree on the captured goal.
    const Vec3 ch = goal_p - f.p_world_joint[kChest];
    const Vec3 ch0 = f.p_world_joint[kHead] - f.p_world_joint[kChest];
    Vec3 pole = CapturedPole(tb);
    if (ch.norm() > kTiny * scale) {
      const Vec3 u = ch.normalized();
      if (pole.norm() > 0.5 && ch0.norm() > kTiny * scale) {
        pole = internal::MinimalRotation(ch0, ch) * pole;
      }
      const Vec3 e = target_R * end_axis_;
      const double sine = (e - e.dot(u) * u).norm();
      const Vec3 w = PerpendicularPart(e, u);
      if (w.norm() > 0.5) {
        const Vec3 plane_pole = Eigen::AngleAxisd(f.plane_angle, u) * w;
        const double weight = pole.norm() > 0.5 ? std::clamp((sine - 0.1) / 0.3, 0.0, 1.0) : 1.0;
        const Vec3 mixed = weight * plane_pole + (1.0 - weight) * pole;
        if (mixed.norm() > 1e-6) pole = mixed.normalized();
      }
    }
    if (pole.norm() < 0.5) pole = f.world_R_joint[kChest] * internal::AnyPerpendicular(up_);
    // Widened by the captured angle, less 1e-9 rad so that a goal at the captured distance is not
    // lost to rounding at the boundary.
    const double min_interior = std::min(limits_.neck_interior_min, f.neck_interior - 1e-9);
    const TwoBoneSolution sol = SolveTwoBone(tb, goal_p, pole, min_interior);
    local[kChest] = f.world_R_chest_parent.transpose() * sol.world_R_root;
    local[kNeck] = f.parent_R_joint[kNeck] * sol.mid_R_bend;
    chest_neck_changed = true;
    if (!sol.in_reach) {
      unreachable = true;
      if (ch.norm() < scale) AddClamped(roles::Role::kNeck, &out->clamped);
    }
    // Chest limits (relative to its parent, about the chest's up axis, as for the arm).
    if (ClampSwingTwist(up_, std::max(limits_.chest_swing_max, f.chest_swing),
                        std::min(limits_.chest_twist_min, f.chest_twist),
                        std::max(limits_.chest_twist_max, f.chest_twist), kLimitSlack,
                        &local[kChest])) {
      AddClamped(roles::Role::kChest, &out->clamped);
    }
    internal::ChainFk(f, f.world_R_chest_parent, f.p_world_joint[kChest], local, &cur);
  }
  // Head: the wanted orientation, held within its swing / twist relative to the chest.
  const bool keep_head = !chest_neck_changed && !goal.world_R_head;
  if (!keep_head) {
    Mat3 rel = cur.world_R[kChest].transpose() * target_R;
    if (ClampSwingTwist(up_, std::max(limits_.head_swing_max, f.head_swing),
                        std::min(limits_.head_twist_min, f.head_twist),
                        std::max(limits_.head_twist_max, f.head_twist), kLimitSlack, &rel)) {
      AddClamped(roles::Role::kHead, &out->clamped);
    }
    const Mat3 want = cur.world_R[kChest] * rel;
    internal::OrientJoint(cur.world_R[kNeck] * f.prev_R_parent[kHead], want, &local[kHead],
                          &cur.world_R[kHead]);
  }
  const skeleton::Skeleton& s = *skeleton_;
  std::span<double> dst(out->frame);
  const std::span<const double> ref(f.values);
  if (chest_neck_changed) {
    internal::SetLocalRotationFast(s, chain_[kChest], local[kChest], ref, dst);
    internal::SetLocalRotationFast(s, chain_[kNeck], local[kNeck], ref, dst);
    out->chest_moved = true;
  }
  if (!keep_head) internal::SetLocalRotationFast(s, chain_[kHead], local[kHead], ref, dst);
  finish();
  out->status = internal::ChainStatusOf(
      unreachable, internal::GoalMet(out->position_error, scale, goal.world_R_head.has_value(),
                                     out->orientation_error_deg));
  std::sort(out->clamped.begin(), out->clamped.end());
}

}  // namespace mwarp::ik
