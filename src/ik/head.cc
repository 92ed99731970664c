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

// One HeadSolver::Solve (head.h), over a prepared frame: the chain's local rotations and world
// pose as its steps change them. Allocates nothing.
class HeadSolve {
 public:
  HeadSolve(const figure::Anatomy& anatomy, const HeadFrame& f, const HeadGoal& goal,
            ChainResult* out)
      : local{f.parent_R_joint[0], f.parent_R_joint[1], f.parent_R_joint[2]},
        cur(internal::CapturedPose<3>(f)),
        anatomy_(anatomy),
        f_(f),
        goal_(goal),
        out_(out),
        target_R_(internal::TargetRotation(goal.world_R_head, f.world_R_joint[kHead])) {}

  // Steps 1-3 of head.h for a head goal away from the captured head (bones lu, ll); returns
  // whether it was out of reach.
  bool PlaceChestAndNeck(double lu, double ll);
  // Step 4: the wanted head orientation, held within its swing / twist relative to the chest.
  void OrientHead();
  // The result's errors of the current pose.
  void FinishErrors();

  Mat3 local[3];
  internal::ChainPose<3> cur;

 private:
  void Fk() {
    internal::ChainFk(f_, f_.world_R_chest_parent, f_.p_world_joint[kChest], local, &cur);
  }
  Vec3 NeckPole(const Vec3& u, double moved, double scale) const;
  void HoldNeckBend(double scale);

  const figure::Anatomy& anatomy_;
  const HeadFrame& f_;
  const HeadGoal& goal_;
  ChainResult* out_;
  Mat3 target_R_;
};

bool HeadSolve::PlaceChestAndNeck(double lu, double ll) {
  const Vec3& goal_p = goal_.p_world_head;
  const figure::JointLimits& lim = f_.limits;
  const double scale = lu + ll;
  const Vec3& C = f_.p_world_joint[kChest];
  const Vec3& H0 = f_.p_world_joint[kHead];
  const double moved = (goal_p - H0).norm();
  bool unreachable = false;
  // Step 1: the neck's place.
  const Vec3 ch = goal_p - C;
  const Vec3 ch0 = H0 - C;
  const Vec3 u =
      NormalizedOr(ch, NormalizedOr(ch0, f_.world_R_joint[kChest] * anatomy_.chest_up()));
  const Vec3 pole = NeckPole(u, moved, scale);
  // The neck's bend limit as an interior angle (widened by the captured bend, less 1e-9 rad so
  // that a goal at the captured distance is not lost to rounding at the boundary).
  const double interior_min =
      std::max(0.0, anatomy_.neck_rest_interior() - lim.neck_bend_max - 1e-9);
  const double d_min = internal::MinReach(lu, ll, std::cos(interior_min));
  const double dist = ch.norm();
  if (dist > scale * (1.0 + 1e-12) || dist < d_min * (1.0 - 1e-12)) unreachable = true;
  const double d = std::clamp(dist, d_min, scale);
  const double cos_a =
      d > kTiny * scale ? std::clamp((lu * lu + d * d - ll * ll) / (2.0 * lu * d), -1.0, 1.0) : 1.0;
  const Vec3 n_new = C + lu * (cos_a * u + std::sqrt(std::max(0.0, 1.0 - cos_a * cos_a)) * pole);
  // Step 2: the chest bends (least rotation of C -> N), within the spine's limits.
  Mat3 chest_R = MinimalRotation(f_.p_world_joint[kNeck] - C, n_new - C) * f_.world_R_joint[kChest];
  if (f_.angles.spine.present && anatomy_.ClampSpine(lim, f_.world_R_hips, &chest_R)) {
    AddClamped(figure::Role::kChest, &out_->clamped);
  }
  local[kChest] = f_.world_R_chest_parent.transpose() * chest_R;
  Fk();
  // Step 3: the neck turns N -> H onto N -> H* (least rotation).
  const Vec3 nh = cur.p_world[kHead] - cur.p_world[kNeck];
  const Vec3 nh_goal = goal_p - cur.p_world[kNeck];
  if (nh_goal.norm() > kTiny * scale) {
    const Mat3 neck_R = MinimalRotation(nh, nh_goal) * cur.world_R[kNeck];
    local[kNeck] = (cur.world_R[kChest] * f_.prev_R_parent[kNeck]).transpose() * neck_R;
    Fk();
  }
  HoldNeckBend(scale);
  if (unreachable && dist < scale) AddClamped(figure::Role::kNeck, &out_->clamped);
  return unreachable;
}

// Step 1's bend plane: the captured neck's side of the chest -> goal axis `u`, turned towards the
// plane the wanted head orientation's end axis gives (as much as the head's tilt off the axis
// and the goal's distance `moved` say); any perpendicular when neither exists.
Vec3 HeadSolve::NeckPole(const Vec3& u, double moved, double scale) const {
  const Vec3& C = f_.p_world_joint[kChest];
  const Vec3& up_c = anatomy_.chest_up();
  const Vec3 u0 = NormalizedOr(f_.p_world_joint[kHead] - C, u);
  const Vec3 captured_pole = PerpendicularPart(f_.p_world_joint[kNeck] - C, u0);
  Vec3 pole = captured_pole.norm() > 0.5 ? CarryPole(u0, u, captured_pole) : Vec3::Zero();
  const Vec3 e = target_R_ * anatomy_.head_end_axis();
  const double sine = (e - e.dot(u) * u).norm();
  const Vec3 w = PerpendicularPart(e, u);
  if (w.norm() > 0.5) {
    const Vec3 plane_pole = Eigen::AngleAxisd(f_.plane_angle, u) * w;
    const double weight = pole.norm() > 0.5 ? std::clamp((sine - 0.1) / 0.3, 0.0, 1.0) *
                                                  std::min(1.0, moved / (0.25 * scale))
                                            : 1.0;
    const Vec3 mixed = weight * plane_pole + (1.0 - weight) * pole;
    if (mixed.norm() > 1e-6) pole = mixed.normalized();
  }
  if (pole.norm() < 0.5) {
    pole = PerpendicularPart(f_.world_R_joint[kChest] * internal::AnyPerpendicular(up_c), u);
    if (pole.norm() < 0.5) pole = internal::AnyPerpendicular(u);
  }
  return pole;
}

// The neck's bend limit (reached when the spine's limit held the chest short of its place).
void HeadSolve::HoldNeckBend(double scale) {
  const figure::JointLimits& lim = f_.limits;
  const Vec3& C = f_.p_world_joint[kChest];
  const double bend = anatomy_.NeckBend(C, cur.p_world[kNeck], cur.p_world[kHead]);
  if (bend > lim.neck_bend_max + internal::kLimitSlack) {
    const Vec3 a = cur.p_world[kNeck] - C;
    const Vec3 b = cur.p_world[kHead] - cur.p_world[kNeck];
    const Vec3 n = a.cross(b);
    if (n.norm() > kTiny * scale * scale) {
      const Mat3 neck_R =
          Eigen::AngleAxisd(-(bend - lim.neck_bend_max), n.normalized()).toRotationMatrix() *
          cur.world_R[kNeck];
      local[kNeck] = (cur.world_R[kChest] * f_.prev_R_parent[kNeck]).transpose() * neck_R;
      Fk();
    }
    AddClamped(figure::Role::kNeck, &out_->clamped);
  }
}

void HeadSolve::OrientHead() {
  Mat3 want = target_R_;
  if (anatomy_.ClampHead(f_.limits, cur.world_R[kChest], &want)) {
    AddClamped(figure::Role::kHead, &out_->clamped);
  }
  internal::OrientJoint(cur.world_R[kNeck] * f_.prev_R_parent[kHead], want, &local[kHead],
                        &cur.world_R[kHead]);
}

void HeadSolve::FinishErrors() {
  out_->p_world_end = cur.p_world[kHead];
  out_->position_error = (cur.p_world[kHead] - goal_.p_world_head).norm();
  out_->orientation_error_deg = internal::OrientationErrorDeg(cur.world_R[kHead], target_R_);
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
  HeadSolve head(*anatomy_, f, goal, out);
  const double lu = f.prev_p_joint[kNeck].norm();
  const double ll = f.prev_p_joint[kHead].norm();
  const double scale = lu + ll;
  out->chain_length = scale;
  if (internal::IsDegenerate(lu, ll)) {
    out->status = SolveStatus::kDegenerate;
    head.FinishErrors();
    return;
  }
  bool unreachable = false;
  bool chest_neck_changed = false;
  // The captured head position is met by the captured chest and neck (kept exactly).
  if ((goal.p_world_head - f.p_world_joint[kHead]).norm() > 1e-12 * scale) {
    unreachable = head.PlaceChestAndNeck(lu, ll);
    chest_neck_changed = true;
  }
  const bool keep_head =
      !goal.world_R_head && (!chest_neck_changed || goal.free_head == FreeEnd::kParent);
  if (!keep_head) head.OrientHead();
  if (chest_neck_changed) {
    out->rotations.push_back({chain_[kChest], head.local[kChest]});
    out->rotations.push_back({chain_[kNeck], head.local[kNeck]});
    out->chest_moved = true;
  }
  if (!keep_head) out->rotations.push_back({chain_[kHead], head.local[kHead]});
  head.FinishErrors();
  out->status = internal::StatusOf(
      unreachable, internal::GoalMet(out->position_error, scale, goal.world_R_head.has_value(),
                                     out->orientation_error_deg));
  internal::SortClamped(&out->clamped);
}

}  // namespace mwarp::ik
