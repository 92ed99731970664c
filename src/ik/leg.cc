// Analytic 7-DOF leg IK (hip 3, knee 1, ankle 3). Conventions: leg.h.
#include "ik/leg.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "ik/chain3.h"
#include "ik/geometry.h"
#include "ik/swivel.h"
#include "ik/two_bone.h"

namespace mwarp::ik {

using internal::AddClamped;
using internal::AngleBetween;
using internal::ClampToCone;
using internal::IsAncestor;
using internal::kLimitSlack;
using internal::kTiny;
using internal::MapChain;
using internal::MinimalRotation;
using internal::NormalizedOr;

namespace {

constexpr int kHip = 0;
constexpr int kKnee = 1;
constexpr int kAnkle = 2;

// The knee limit widened by the captured knee, less 1e-9 rad so that a goal at the captured
// distance is not lost to rounding at the boundary.
double KneeInteriorMin(const figure::JointLimits& widened, const LegFrame& f) {
  const Vec3* p = f.p_world_joint;
  return std::min(widened.knee_interior_min,
                  AngleBetween(p[kHip] - p[kKnee], p[kAnkle] - p[kKnee]) - 1e-9);
}

// Step 3 of leg.h: the knee rotation (the knee's local one) a solve bends on top of. `tb` is the
// captured chain with the rig's hinge set.
Mat3 KneeBase(const TwoBoneChain& tb, const Mat3& prev_R_parent, const Mat3& parent_R_knee) {
  const Vec3 a = tb.root_p_mid;
  const Vec3 b = tb.root_R_mid * tb.mid_p_end;
  const double bend = AngleBetween(a, b);  // 0: straight
  const double straight = kStraightKneeDeg * kDegToRad;
  const double settled = kSettledKneeDeg * kDegToRad;
  const Vec3 ua = NormalizedOr(a, Vec3::UnitX());
  const Vec3 hinge = tb.rig_hinge - tb.rig_hinge.dot(ua) * ua;
  if (bend >= settled || hinge.norm() < 1e-6 || b.norm() <= 0.0) return parent_R_knee;
  // The lower bone's direction at the rig's hinge bent by max(bend, straight) ("turning about n
  // opens the angle", two_bone.h), then blended towards the captured one with a smoothstep.
  const Vec3 on_hinge = Eigen::AngleAxisd(std::max(bend, straight), hinge.normalized()) * ua;
  const double t = std::clamp((bend - straight) / (settled - straight), 0.0, 1.0);
  const double w = t * t * (3.0 - 2.0 * t);
  const Vec3 want = NormalizedOr((1.0 - w) * on_hinge + w * b.normalized(), on_hinge);
  const Mat3 swing = MinimalRotation(b.normalized(), want);  // root frame, about the knee
  return prev_R_parent.transpose() * swing * prev_R_parent * parent_R_knee;
}

// The captured chain with the knee at its base rotation.
TwoBoneChain BaseChain(TwoBoneChain tb, const LegFrame& f) {
  tb.root_R_mid = f.prev_R_parent[kKnee] * f.knee_base;
  return tb;
}

// One LegSolver::Solve (leg.h), over a prepared frame: the chain's local rotations and world
// pose as its steps change them, the solver's constants by reference. Allocates nothing.
class LegSolve {
 public:
  LegSolve(const figure::Anatomy& anatomy, figure::Side side, double mirror,
           const std::array<figure::Role, 3>& roles, const Vec3& hip_axis_p, const LegFrame& f,
           const LegGoal& goal, ChainResult* out)
      : local{f.parent_R_joint[0], f.parent_R_joint[1], f.parent_R_joint[2]},
        cur(internal::CapturedPose<3>(f)),
        anatomy_(anatomy),
        side_(side),
        mirror_(mirror),
        roles_(roles),
        hip_axis_p_(hip_axis_p),
        f_(f),
        goal_(goal),
        out_(out),
        target_R_(internal::TargetRotation(goal.world_R_ankle, f.world_R_joint[kAnkle])) {}

  // Hip and knee for the ankle goal (`goal_p`, softened here by soft_reach), within the hip's
  // twist limit and cone; returns whether the goal was out of reach.
  bool PlaceHipAndKnee(double scale, Vec3* goal_p);
  // The ankle: the wanted foot orientation, within the ankle's flexion range.
  void OrientAnkle();
  // The result's errors of the current pose.
  void FinishErrors();

  Mat3 local[3];
  internal::ChainPose<3> cur;

 private:
  void Fk() { internal::ChainFk(f_, f_.world_R_hip_parent, f_.p_world_joint[kHip], local, &cur); }
  double HipTwist() const {
    return anatomy_.HipTwist(side_, f_.world_R_hips, cur.world_R[kHip], cur.p_world[kHip],
                             cur.p_world[kKnee]);
  }
  // The two-bone solve of hip and knee with the knee towards `pole_world`; returns the hip's
  // twist there.
  double SolveWith(const TwoBoneChain& tb, const Vec3& goal_p, const Vec3& pole_world,
                   double min_interior, TwoBoneSolution* sol);
  void HoldHipCone();
  void HoldHipTwist();

  const figure::Anatomy& anatomy_;
  figure::Side side_;
  double mirror_;
  const std::array<figure::Role, 3>& roles_;
  const Vec3& hip_axis_p_;
  const LegFrame& f_;
  const LegGoal& goal_;
  ChainResult* out_;
  Mat3 target_R_;
};

bool LegSolve::PlaceHipAndKnee(double scale, Vec3* goal_p) {
  const figure::JointLimits& lim = f_.limits;
  const double min_interior = KneeInteriorMin(lim, f_);
  TwoBoneChain tb = internal::TwoBoneAt(f_, kKnee, f_.p_world_joint[kHip], f_.world_R_joint[kHip]);
  tb.rig_hinge = anatomy_.knee_hinge(side_);
  tb = BaseChain(tb, f_);
  if (internal::SoftenGoal(f_.p_world_joint[kHip], goal_.soft_reach, scale, kTiny * scale, goal_p,
                           &out_->soft_shortfall)) {
    out_->warnings.push_back(SolveWarning::kSoftReach);
  }
  const Vec3 u = NormalizedOr(*goal_p - f_.p_world_joint[kHip], f_.axis);
  Vec3 pole = CarryPole(f_.axis, u, f_.pole);
  if (pole.norm() < 0.5) pole = f_.pole;
  TwoBoneSolution sol;
  // The hip's twist limit: swivel the knee about the hip -> ankle axis by the least angle that
  // brings the twist within it (the ankle stays on its goal), as the arm does for the upper
  // arm (arm.h step 4); the hip is turned about the femur below only when no swivel can.
  auto excess = [&](double t) { return std::max(t - lim.hip_twist_max, lim.hip_twist_min - t); };
  if (excess(SolveWith(tb, *goal_p, pole, min_interior, &sol)) > kLimitSlack) {
    auto turned = [&](double delta) { return Vec3(Eigen::AngleAxisd(-mirror_ * delta, u) * pole); };
    const std::optional<double> delta = internal::LeastAdmissibleSwivel([&](double t) {
      return excess(SolveWith(tb, *goal_p, turned(t), min_interior, &sol)) <= 0.0;
    });
    if (delta) {
      pole = turned(*delta);
      AddClamped(roles_[kHip], &out_->clamped);
    }
    SolveWith(tb, *goal_p, pole, min_interior, &sol);
  }
  bool unreachable = false;
  if (!sol.in_reach) {
    unreachable = true;
    if ((*goal_p - f_.p_world_joint[kHip]).norm() < scale * 0.5) {
      AddClamped(roles_[kKnee], &out_->clamped);
    }
  }
  HoldHipCone();
  HoldHipTwist();
  return unreachable;
}

double LegSolve::SolveWith(const TwoBoneChain& tb, const Vec3& goal_p, const Vec3& pole_world,
                           double min_interior, TwoBoneSolution* sol) {
  *sol = SolveTwoBone(tb, goal_p, pole_world, min_interior);
  local[kHip] = f_.world_R_hip_parent.transpose() * sol->world_R_root;
  local[kKnee] = f_.knee_base * sol->mid_R_bend;
  Fk();
  return HipTwist();
}

// Hip cone: hold the femur on the cone's boundary (the ankle then misses the goal).
void LegSolve::HoldHipCone() {
  const figure::JointLimits& lim = f_.limits;
  const Vec3 cone_w = f_.world_R_hips * hip_axis_p_;
  const Vec3 femur = cur.p_world[kKnee] - cur.p_world[kHip];
  if (AngleBetween(femur, cone_w) > lim.hip.swing_max + kLimitSlack) {
    const Vec3 on_cone = ClampToCone(femur.normalized(), cone_w, lim.hip.swing_max);
    local[kHip] =
        f_.world_R_hip_parent.transpose() * MinimalRotation(femur, on_cone) * cur.world_R[kHip];
    AddClamped(roles_[kHip], &out_->clamped);
    Fk();
  }
}

// Hip twist about the femur: turn the thigh about it back to the limit.
void LegSolve::HoldHipTwist() {
  const figure::JointLimits& lim = f_.limits;
  const double twist = HipTwist();
  const double t = std::clamp(twist, lim.hip_twist_min, lim.hip_twist_max);
  if (std::abs(t - twist) > kLimitSlack) {
    const Vec3 axis = (cur.p_world[kKnee] - cur.p_world[kHip]).normalized();
    local[kHip] = f_.world_R_hip_parent.transpose() *
                  Eigen::AngleAxisd(mirror_ * (t - twist), axis).toRotationMatrix() *
                  cur.world_R[kHip];
    AddClamped(roles_[kHip], &out_->clamped);
    Fk();
  }
}

void LegSolve::OrientAnkle() {
  const figure::JointLimits& lim = f_.limits;
  Mat3 want = target_R_;
  const double dorsi =
      anatomy_.AnkleDorsiflexion(side_, cur.world_R[kHip], cur.world_R[kKnee], want);
  const double clamped_dorsi =
      std::clamp(dorsi, -lim.ankle_plantarflexion_max, lim.ankle_dorsiflexion_max);
  if (std::abs(clamped_dorsi - dorsi) > kLimitSlack) {
    const Vec3 axis_w =
        cur.world_R[kKnee] * anatomy_.AnkleAxis(side_, cur.world_R[kHip], cur.world_R[kKnee]);
    want = Eigen::AngleAxisd(dorsi - clamped_dorsi, axis_w).toRotationMatrix() * want;
    AddClamped(roles_[kAnkle], &out_->clamped);
  }
  internal::OrientJoint(cur.world_R[kKnee] * f_.prev_R_parent[kAnkle], want, &local[kAnkle],
                        &cur.world_R[kAnkle]);
}

void LegSolve::FinishErrors() {
  out_->p_world_end = cur.p_world[kAnkle];
  out_->position_error = (cur.p_world[kAnkle] - goal_.p_world_ankle).norm();
  out_->orientation_error_deg = internal::OrientationErrorDeg(cur.world_R[kAnkle], target_R_);
  out_->knee_interior_deg = AngleBetween(cur.p_world[kHip] - cur.p_world[kKnee],
                                         cur.p_world[kAnkle] - cur.p_world[kKnee]) *
                            kRadToDeg;
}

}  // namespace

LegSolver::LegSolver(const figure::Figure& figure, figure::Side side)
    : anatomy_(&figure.anatomy()),
      side_(side),
      mirror_(figure::Mirror(side)),
      limits_(figure.limits()) {
  using figure::Role;
  const bool right = side == figure::Side::kRight;
  chain_roles_ = {right ? Role::kRightHip : Role::kLeftHip,
                  right ? Role::kRightKnee : Role::kLeftKnee,
                  right ? Role::kRightAnkle : Role::kLeftAnkle};
  internal::CheckLimits(limits_);
  const skeleton::Skeleton& s = anatomy_->skeleton();
  chain_ = MapChain(s, anatomy_->roles(), chain_roles_, "leg");
  hips_ = anatomy_->hips_joint();
  if (hips_ == chain_[kHip] || !IsAncestor(s, hips_, chain_[kHip])) {
    hips_ = s.joint(chain_[kHip]).parent;
    if (hips_ == kNoParent) hips_ = chain_[kHip];
  }
  hip_axis_p_ = anatomy_->PelvisDirection(limits_.hip.axis, side);
}

void LegSolver::Prepare(std::span<const double> frame, LegFrame* out) const {
  const skeleton::Skeleton& s = anatomy_->skeleton();
  MWARP_ASSERT(frame.size() >= static_cast<std::size_t>(s.num_channels()), "frame too short");
  internal::PrepareChain(s, chain_, frame, &out->world_R_hip_parent, out->parent_R_joint,
                         out->prev_R_parent, out->prev_p_joint, out->world_R_joint,
                         out->p_world_joint, hips_, &out->world_R_hips);
  const Vec3* p = out->p_world_joint;
  const Mat3* r = out->world_R_joint;
  const Vec3 upper = p[kKnee] - p[kHip];
  const Vec3 lower = p[kAnkle] - p[kKnee];
  out->axis =
      NormalizedOr(upper + lower, NormalizedOr(upper, out->world_R_hips * -anatomy_->pelvis_up()));
  TwoBoneChain tb = internal::TwoBoneAt(*out, kKnee, p[kHip], r[kHip]);
  tb.rig_hinge = anatomy_->knee_hinge(side_);
  out->knee_base = KneeBase(tb, out->prev_R_parent[kKnee], out->parent_R_joint[kKnee]);
  tb = BaseChain(tb, *out);
  Vec3 pole = CapturedPole(tb);
  if (pole.norm() < 0.5) {
    pole = NormalizedOr(
        out->world_R_hips * anatomy_->pelvis_forward() -
            (out->world_R_hips * anatomy_->pelvis_forward()).dot(out->axis) * out->axis,
        internal::AnyPerpendicular(out->axis));
  }
  out->pole = pole;
  out->angles = figure::LimitAngles{};
  figure::LegAngles& a = out->angles.leg[figure::SideIndex(side_)];
  a.present = true;
  a.hip_swing = AngleBetween(out->world_R_hips.transpose() * upper, hip_axis_p_);
  a.hip_twist = anatomy_->HipTwist(side_, out->world_R_hips, r[kHip], p[kHip], p[kKnee]);
  a.knee_interior = AngleBetween(-upper, lower);
  a.ankle_dorsiflexion = anatomy_->AnkleDorsiflexion(side_, r[kHip], r[kKnee], r[kAnkle]);
  out->limits = figure::WidenedLimits(limits_, out->angles, figure::SideIndex(side_));
}

void LegSolver::Reach(const LegFrame& f, Vec3* p_world_hip, double* d_min, double* d_max) const {
  const double lu = f.prev_p_joint[kKnee].norm();
  const double ll = f.prev_p_joint[kAnkle].norm();
  *p_world_hip = f.p_world_joint[kHip];
  *d_min = internal::MinReach(lu, ll, std::cos(KneeInteriorMin(f.limits, f)));
  *d_max = lu + ll;
}

ChainResult LegSolver::Solve(std::span<const double> frame, const LegGoal& goal) const {
  LegFrame f;
  Prepare(frame, &f);
  ChainResult r;
  Solve(f, goal, &r);
  return r;
}

void LegSolver::Solve(const LegFrame& f, const LegGoal& goal, ChainResult* out) const {
  *out = ChainResult{};
  LegSolve leg(*anatomy_, side_, mirror_, chain_roles_, hip_axis_p_, f, goal, out);
  const double lu = f.prev_p_joint[kKnee].norm();
  const double ll = f.prev_p_joint[kAnkle].norm();
  const double scale = lu + ll;
  out->chain_length = scale;
  if (internal::IsDegenerate(lu, ll)) {
    out->status = SolveStatus::kDegenerate;
    leg.FinishErrors();
    return;
  }
  bool unreachable = false;
  bool hip_knee_changed = false;
  Vec3 goal_p = goal.p_world_ankle;  // softened by soft_reach
  // The captured ankle is the captured leg: keep hip and knee exactly (re-deriving them near a
  // straight knee would turn rounding into sqrt(eps) bends).
  if ((goal.p_world_ankle - f.p_world_joint[kAnkle]).norm() > 1e-12 * scale) {
    unreachable = leg.PlaceHipAndKnee(scale, &goal_p);
    hip_knee_changed = true;
  }
  const bool keep_ankle =
      !goal.world_R_ankle && (!hip_knee_changed || goal.free_foot == FreeEnd::kParent);
  if (!keep_ankle) leg.OrientAnkle();
  if (hip_knee_changed) {
    out->rotations.push_back({chain_[kHip], leg.local[kHip]});
    out->rotations.push_back({chain_[kKnee], leg.local[kKnee]});
  }
  if (!keep_ankle) out->rotations.push_back({chain_[kAnkle], leg.local[kAnkle]});
  leg.FinishErrors();
  const double error = (leg.cur.p_world[kAnkle] - goal_p).norm();
  out->status = internal::StatusOf(
      unreachable,
      internal::GoalMet(error, scale, goal.world_R_ankle.has_value(), out->orientation_error_deg));
  internal::SortClamped(&out->clamped);
}

}  // namespace mwarp::ik
