#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "core/error.h"
#include "ik/chain3.h"
#include "ik/euler_fast.h"
#include "ik/geometry.h"
#include "ik/ik.h"
#include "ik/swivel.h"
#include "ik/two_bone.h"

namespace mwarp::ik {

using internal::AddClamped;
using internal::AngleBetween;
using internal::AnyPerpendicular;
using internal::ClampSwingTwist;
using internal::ClampToCone;
using internal::kLimitSlack;
using internal::kTiny;
using internal::MinimalRotation;
using internal::NormalizedOr;
using internal::RotationAngle;

namespace {

constexpr int kChest = 0;
constexpr int kCollar = 1;
constexpr int kShoulder = 2;
constexpr int kElbow = 3;
constexpr int kWrist = 4;

using ChainPose = internal::ChainPose<5>;

// Recomputes joints first..4 (the ones above `first` must already be in c).
void ChainFk(const ArmFrame& f, const Mat3 (&local)[5], ChainPose* c, std::size_t first = 0) {
  internal::ChainFk(f, f.world_R_chest_parent, f.p_world_chest, local, c, first);
}

}  // namespace

std::string_view SideName(Side s) { return s == Side::kLeft ? "left" : "right"; }

std::string_view SwivelModeName(SwivelMode m) {
  return m == SwivelMode::kRelative ? "relative" : "table";
}

std::string_view StatusName(ArmStatus s) {
  switch (s) {
    case ArmStatus::kReached:
      return "reached";
    case ArmStatus::kReachedWithCollar:
      return "reached_with_collar";
    case ArmStatus::kReachedWithChest:
      return "reached_with_chest";
    case ArmStatus::kLimited:
      return "limited";
    case ArmStatus::kUnreachable:
      return "unreachable";
    case ArmStatus::kDegenerate:
      return "degenerate";
  }
  return "degenerate";
}

ArmSolver::ArmSolver(const skeleton::Skeleton& skeleton, const roles::RoleMap& roles, Side side,
                     const JointLimits& limits, std::span<const double> reference_frame)
    : skeleton_(&skeleton),
      side_(side),
      mirror_(side == Side::kRight ? 1.0 : -1.0),
      limits_(limits) {
  using roles::Role;
  const bool right = side == Side::kRight;
  chain_roles_ = {Role::kChest, right ? Role::kRightCollar : Role::kLeftCollar,
                  right ? Role::kRightShoulder : Role::kLeftShoulder,
                  right ? Role::kRightElbow : Role::kLeftElbow,
                  right ? Role::kRightWrist : Role::kLeftWrist};
  internal::CheckLimits(limits);
  chain_ = internal::MapChain(skeleton, roles, chain_roles_, "arm", /*allow_repeats=*/true);
  MWARP_ASSERT(reference_frame.size() >= static_cast<std::size_t>(skeleton.num_channels()),
               "reference frame too short");

  // Rest pose (rotations zero): every joint frame has the root's orientation, so positions
  // summed from translations are chest-frame (and wrist-frame) vectors directly.
  const std::vector<Vec3> rest = internal::RestPositions(skeleton, reference_frame);
  auto at = [&](int j) { return rest[static_cast<std::size_t>(j)]; };
  const Vec3 chest = at(chain_[kChest]);
  const int ls = roles[Role::kLeftShoulder];
  const int rs = roles[Role::kRightShoulder];
  Vec3 right_dir = Vec3::Zero();
  if (ls >= 0 && rs >= 0) right_dir = at(rs) - at(ls);
  if (right_dir.norm() < kTiny) right_dir = mirror_ * (at(chain_[kShoulder]) - chest);
  Vec3 up = Vec3::Zero();
  for (Role r : {Role::kNeck, Role::kHead}) {
    if (roles[r] >= 0 && up.norm() < kTiny) up = at(roles[r]) - chest;
  }
  if (up.norm() < kTiny) up = Vec3::UnitY();
  up.normalize();
  internal::AnatomicalAxes(up, right_dir, &chest_right_, &chest_forward_, &chest_up_);
  hand_axis_ = NormalizedOr(
      at(chain_[kWrist]) - at(chain_[kElbow]),
      NormalizedOr(at(chain_[kElbow]) - at(chain_[kShoulder]), chest_right_, 0.0), 0.0);
  Vec3 side_dir = chest_forward_ - chest_forward_.dot(hand_axis_) * hand_axis_;
  if (side_dir.norm() < 1e-6) side_dir = chest_up_ - chest_up_.dot(hand_axis_) * hand_axis_;
  hand_side_ = NormalizedOr(side_dir, AnyPerpendicular(hand_axis_));
  collar_axis_c_ = AnatomicalToChest(limits_.collar.axis);
  shoulder_axis_c_ = AnatomicalToChest(limits_.shoulder.axis);
}

Vec3 ArmSolver::AnatomicalToChest(const Vec3& c) const {
  return internal::AnatomicalDirection(c, mirror_, chest_right_, chest_up_, chest_forward_);
}

double ArmSolver::HandRollOf(const Mat3& world_R_wrist, const Mat3& world_R_chest) const {
  return HandRoll(world_R_wrist * hand_axis_, world_R_wrist * hand_side_, world_R_chest * chest_up_,
                  world_R_chest * chest_forward_, mirror_);
}

void ArmSolver::Prepare(std::span<const double> frame, ArmFrame* out) const {
  const skeleton::Skeleton& s = *skeleton_;
  internal::CopyFrame(s, frame, &out->values);
  // World transforms along the path root -> wrist only. The captured world pose is then
  // recomposed from the chain's relative transforms, as Solve composes it.
  internal::PrepareChain(s, chain_, frame, &out->world_R_chest_parent, out->parent_R_joint,
                         out->prev_R_parent, out->prev_p_joint, out->world_R_joint,
                         out->p_world_joint);
  out->p_world_chest = out->p_world_joint[kChest];
  ChainPose cap;
  ChainFk(*out, out->parent_R_joint, &cap);
  for (int k = 0; k < 5; ++k) {
    out->world_R_joint[k] = cap.world_R[k];
    out->p_world_joint[k] = cap.p_world[k];
  }
  const Vec3 up = cap.world_R[kChest] * chest_up_;
  const Vec3 fwd = cap.world_R[kChest] * chest_forward_;
  const Vec3 upper = cap.p_world[kElbow] - cap.p_world[kShoulder];
  const Vec3 lower = cap.p_world[kWrist] - cap.p_world[kElbow];
  out->beta = HandRollOf(cap.world_R[kWrist], cap.world_R[kChest]);
  out->phi = TablePhi(out->beta);
  const Vec3 axis = upper + lower;
  const double lu = upper.norm();
  if (axis.norm() > kTiny * (lu + lower.norm())) {
    const Vec3 u = axis.normalized();
    const Vec3 perp = upper - upper.dot(u) * u;
    if (perp.norm() > 1e-9 * lu) out->phi = SwivelAngle(MakeSwivelFrame(u, up, fwd, mirror_), perp);
  }
  out->elbow_interior = AngleBetween(-upper, lower);
  const Mat3 chest_inv = cap.world_R[kChest].transpose();
  out->collar_swing = AngleBetween(chest_inv * (cap.p_world[kShoulder] - cap.p_world[kCollar]),
                                   AnatomicalToChest(limits_.collar.axis));
  out->shoulder_swing = AngleBetween(chest_inv * upper, AnatomicalToChest(limits_.shoulder.axis));
  out->wrist_swing = AngleBetween(cap.world_R[kWrist] * hand_axis_, lower);
  internal::SwingTwist(chest_up_, out->parent_R_joint[kChest], &out->chest_swing,
                       &out->chest_twist);
}

ArmResult ArmSolver::Solve(std::span<const double> frame, const ArmGoal& goal) const {
  ArmFrame f;
  Prepare(frame, &f);
  ArmResult r;
  Solve(f, goal, &r);
  return r;
}

void ArmSolver::Solve(const ArmFrame& f, const ArmGoal& goal, ArmResult* out) const {
  out->frame.assign(f.values.begin(), f.values.end());
  out->clamped.clear();
  out->elbow_from_goal = false;
  out->collar_moved = false;
  out->chest_moved = false;

  Mat3 local[5];
  for (int k = 0; k < 5; ++k) local[k] = f.parent_R_joint[k];
  const ChainPose cap = internal::CapturedPose<5>(f);
  ChainPose cur = cap;

  const Vec3& goal_p = goal.p_world_wrist;
  const Mat3 target_R = internal::TargetRotation(goal.world_R_wrist, cap.world_R[kWrist]);
  const double lu = f.prev_p_joint[kElbow].norm();
  const double ll = f.prev_p_joint[kWrist].norm();
  const double scale = lu + ll;
  out->arm_length = scale;

  // beta: the achieved hand's roll; `known_beta` when the hand is the target on this chest.
  auto finish_errors = [&](std::optional<double> known_beta) {
    out->p_world_wrist = cur.p_world[kWrist];
    out->position_error = (cur.p_world[kWrist] - goal_p).norm();
    out->orientation_error_deg = internal::OrientationErrorDeg(cur.world_R[kWrist], target_R);
    out->beta_deg =
        (known_beta ? *known_beta : HandRollOf(cur.world_R[kWrist], cur.world_R[kChest])) *
        kRadToDeg;
  };

  if (internal::IsDegenerate(lu, ll)) {
    out->status = ArmStatus::kDegenerate;
    out->phi_deg = 0.0;
    finish_errors(std::nullopt);
    return;
  }

  // Captured quantities (Prepare) and the limits widened by them.
  const double beta_cap = f.beta;
  const double phi_cap = f.phi;
  const Vec3 upper_cap = cap.p_world[kElbow] - cap.p_world[kShoulder];
  const Vec3 lower_cap = cap.p_world[kWrist] - cap.p_world[kElbow];
  const double min_interior = std::min(limits_.elbow_interior_min, f.elbow_interior);
  const Vec3& collar_axis_c = collar_axis_c_;
  const Vec3& shoulder_axis_c = shoulder_axis_c_;
  const double collar_max = std::max(limits_.collar.swing_max, f.collar_swing);
  const double shoulder_max = std::max(limits_.shoulder.swing_max, f.shoulder_swing);
  const double wrist_max = std::max(limits_.wrist_swing_max, f.wrist_swing);
  const double chest_swing_max = std::max(limits_.chest_swing_max, f.chest_swing);
  const double chest_twist_min = std::min(limits_.chest_twist_min, f.chest_twist);
  const double chest_twist_max = std::max(limits_.chest_twist_max, f.chest_twist);

  bool unreachable = false;
  const double cos_min = std::cos(min_interior);
  const double d_min = internal::MinReach(lu, ll, cos_min);
  const double d_max = lu + ll;
  const double slack = 1e-12 * scale;
  auto out_of_range = [&](double r) { return r > d_max + slack || r < d_min - slack; };

  // Turns the chest by world rotation q about its joint, within its limits. Returns false if
  // the chest had to be clamped.
  auto turn_chest = [&](const Mat3& q) {
    if (goal.hold_chest) return false;  // another chain of this frame owns the chest
    Mat3 new_local = f.world_R_chest_parent.transpose() * q * cur.world_R[kChest];
    const bool clamped = ClampSwingTwist(chest_up_, chest_swing_max, chest_twist_min,
                                         chest_twist_max, kLimitSlack, &new_local);
    local[kChest] = new_local;
    out->chest_moved = true;
    if (clamped) AddClamped(chain_roles_[kChest], &out->clamped);
    ChainFk(f, local, &cur);
    return !clamped;
  };

  // Step 1: collar / chest adjustment when the goal is out of reach or too close.
  double reach = (goal_p - cur.p_world[kShoulder]).norm();
  // The paper's "restart": a turned chest moves the collar joint, so the collar is aimed again
  // from there. At most eight closed-form passes, stopping as soon as the goal is in reach (a
  // bounded restart, not an optimiser); with fewer than eight, a few T-pose goals that the
  // numerical 12-DOF reference reaches were missed (tests/ik/reference_test.cc).
  const bool far = reach > d_max;
  for (int pass = 0; pass < 8 && out_of_range(reach); ++pass) {
    const double target = far ? d_max : d_min;
    // (a) Collar: least swing of the clavicle that puts the shoulder at `target` from the goal.
    const Vec3 clav = cur.p_world[kShoulder] - cur.p_world[kCollar];
    const double lc = clav.norm();
    const Vec3 gk = goal_p - cur.p_world[kCollar];
    const double dk = gk.norm();
    if (lc > 1e-9 * scale && dk > 1e-9 * scale) {
      const double cos_psi = (dk * dk + lc * lc - target * target) / (2.0 * lc * dk);
      const double psi = std::acos(std::clamp(cos_psi, -1.0, 1.0));
      Vec3 axis = gk.cross(clav);  // turning gk about it towards clav opens the angle
      if (axis.norm() < kTiny * dk * lc) axis = AnyPerpendicular(gk);
      Vec3 dir = Eigen::AngleAxisd(psi, axis.normalized()) * (gk / dk);
      const Vec3 cone_w = cur.world_R[kChest] * collar_axis_c;
      const Vec3 clamped_dir = ClampToCone(dir, cone_w, collar_max);
      if ((clamped_dir - dir).norm() > 1e-12) AddClamped(chain_roles_[kCollar], &out->clamped);
      const Mat3 q = MinimalRotation(clav, clamped_dir);
      if (RotationAngle(q) > 0.0) {
        local[kCollar] =
            (cur.world_R[kChest] * f.prev_R_parent[kCollar]).transpose() * q * cur.world_R[kCollar];
        out->collar_moved = true;
        ChainFk(f, local, &cur);
        reach = (goal_p - cur.p_world[kShoulder]).norm();
      }
    }
    // (b) Chest: intersect the circle around the chest through the shoulder with the circle of
    // radius `target` around the goal, in the plane (chest, shoulder, goal).
    if (out_of_range(reach) && !goal.hold_chest) {
      const Vec3 ch = cur.p_world[kChest];
      const Vec3 sv = cur.p_world[kShoulder] - ch;
      const double rho = sv.norm();
      const Vec3 cg = goal_p - ch;
      const double dcg = cg.norm();
      if (rho > 1e-9 * scale && dcg > 1e-9 * scale) {
        const Vec3 ucg = cg / dcg;
        Vec3 w = sv - sv.dot(ucg) * ucg;
        if (w.norm() < 1e-9 * rho) {
          const Vec3 up = cur.world_R[kChest] * chest_up_;
          w = up - up.dot(ucg) * ucg;
        }
        w = w.norm() > kTiny ? Vec3(w.normalized()) : AnyPerpendicular(ucg);
        // x: distance of the new shoulder from the chest along ucg; clamped to [-rho, rho]
        // (no intersection: the nearest / farthest point, best effort).
        const double x_raw = (rho * rho - target * target + dcg * dcg) / (2.0 * dcg);
        const double x = std::clamp(x_raw, -rho, rho);
        const double h = std::sqrt(std::max(0.0, rho * rho - x * x));
        const Vec3 s_new = x * ucg + h * w;
        turn_chest(MinimalRotation(sv, s_new));
      }
      reach = (goal_p - cur.p_world[kShoulder]).norm();
    }
  }
  if (out_of_range(reach)) unreachable = true;

  // Steps 2-4: swivel, elbow bend, shoulder rotation, from the current chest and collar.
  double phi = 0.0;
  double last_beta = 0.0;  // beta of the target hand on the chest of the last arm solve
  TwoBoneSolution sol;
  auto solve_arm = [&]() {
    local[kShoulder] = f.parent_R_joint[kShoulder];
    local[kElbow] = f.parent_R_joint[kElbow];
    if (out->chest_moved || out->collar_moved) {
      ChainFk(f, local, &cur);
    } else {
      cur = cap;
    }
    const TwoBoneChain tb =
        internal::TwoBoneAt(f, kElbow, cur.p_world[kShoulder], cur.world_R[kShoulder]);
    const Vec3 up = cur.world_R[kChest] * chest_up_;
    const Vec3 fwd = cur.world_R[kChest] * chest_forward_;
    const Vec3 g = goal_p - cur.p_world[kShoulder];
    const Vec3 axis = g.norm() > kTiny * scale
                          ? Vec3(g.normalized())
                          : NormalizedOr(cur.p_world[kWrist] - cur.p_world[kShoulder], up, 0.0);
    const SwivelFrame sf = MakeSwivelFrame(axis, up, fwd, mirror_);
    const double beta_new =
        HandRoll(target_R * hand_axis_, target_R * hand_side_, up, fwd, mirror_);
    last_beta = beta_new;
    bool have_phi = false;
    if (goal.p_world_elbow) {
      Vec3 v = *goal.p_world_elbow - cur.p_world[kShoulder];
      v -= v.dot(axis) * axis;
      if (v.norm() > 1e-9 * scale) {
        phi = SwivelAngle(sf, v);
        have_phi = true;
        out->elbow_from_goal = true;
      }
    }
    if (!have_phi) {
      phi = goal.swivel == SwivelMode::kTable ? TablePhi(beta_new)
                                              : phi_cap + TablePhi(beta_new) - TablePhi(beta_cap);
    }
    // The captured wrist with the captured swivel is the captured arm. Near a straight elbow the
    // law of cosines turns rounding of |goal - shoulder| (1e-16) into bends of sqrt(1e-16), so
    // that case keeps the captured shoulder and elbow exactly instead of re-deriving them.
    if (!out->chest_moved && !out->collar_moved &&
        (goal_p - cap.p_world[kWrist]).norm() <= 1e-12 * scale &&
        std::abs(std::remainder(phi - phi_cap, 2.0 * kPi)) <= 1e-12) {
      sol = TwoBoneSolution{};
      sol.world_R_root = cur.world_R[kShoulder];
      sol.in_reach = true;
      sol.p_world_mid = cur.p_world[kElbow];
      sol.p_world_end = cur.p_world[kWrist];
      sol.interior_angle = AngleBetween(-upper_cap, lower_cap);
      return;
    }
    sol = SolveTwoBone(tb, goal_p, SwivelDirection(sf, phi), min_interior);
    local[kShoulder] =
        (cur.world_R[kCollar] * f.prev_R_parent[kShoulder]).transpose() * sol.world_R_root;
    local[kElbow] = f.parent_R_joint[kElbow] * sol.mid_R_bend;
    ChainFk(f, local, &cur, kShoulder);
  };
  solve_arm();

  // Step 6: shoulder cone. Turn the chest so the cone comes back around the arm, then clamp.
  auto shoulder_excess = [&](Vec3* cone_w, Vec3* hum) {
    *cone_w = cur.world_R[kChest] * shoulder_axis_c;
    *hum = (cur.p_world[kElbow] - cur.p_world[kShoulder]).normalized();
    return AngleBetween(*hum, *cone_w) - shoulder_max;
  };
  Vec3 cone_w;
  Vec3 hum;
  double excess = shoulder_excess(&cone_w, &hum);
  if (excess > kLimitSlack) {
    Vec3 axis = cone_w.cross(hum);
    axis = axis.norm() > kTiny ? Vec3(axis.normalized()) : AnyPerpendicular(cone_w);
    if (!turn_chest(Eigen::AngleAxisd(excess, axis).toRotationMatrix())) unreachable = true;
    solve_arm();
    if (!sol.in_reach) unreachable = true;
    excess = shoulder_excess(&cone_w, &hum);
    if (excess > kLimitSlack) {
      // Hold the humerus on the cone's boundary (the wrist misses the goal).
      const Vec3 on_cone = ClampToCone(hum, cone_w, shoulder_max);
      const Mat3 q = MinimalRotation(hum, on_cone);
      local[kShoulder] = (cur.world_R[kCollar] * f.prev_R_parent[kShoulder]).transpose() * q *
                         cur.world_R[kShoulder];
      AddClamped(chain_roles_[kShoulder], &out->clamped);
      ChainFk(f, local, &cur);
    }
  }
  if (!sol.in_reach) {
    unreachable = true;
    const double d_goal = (goal_p - cur.p_world[kShoulder]).norm();
    if (d_goal < d_min) AddClamped(chain_roles_[kElbow], &out->clamped);
  }

  // Step 5: wrist, exact orientation unless the hand would leave its cone around the forearm.
  {
    Mat3 want = target_R;
    const Vec3 forearm = (cur.p_world[kWrist] - cur.p_world[kElbow]).normalized();
    const Vec3 h = want * hand_axis_;
    // Cheap test first: cos of the angle against cos of the limit (both unit vectors).
    if (h.dot(forearm) < std::cos(wrist_max) + 1e-6 &&
        AngleBetween(h, forearm) > wrist_max + kLimitSlack) {
      want = MinimalRotation(h, ClampToCone(h, forearm, wrist_max)) * want;
      AddClamped(chain_roles_[kWrist], &out->clamped);
    }
    internal::OrientJoint(cur.world_R[kElbow] * f.prev_R_parent[kWrist], want, &local[kWrist],
                          &cur.world_R[kWrist]);
  }

  // Channels: chest and collar only when they moved, so untouched joints stay bit-identical.
  const skeleton::Skeleton& s = *skeleton_;
  std::span<double> dst(out->frame);
  const std::span<const double> ref(f.values);
  if (out->chest_moved) internal::SetLocalRotationFast(s, chain_[kChest], local[kChest], ref, dst);
  if (out->collar_moved) {
    internal::SetLocalRotationFast(s, chain_[kCollar], local[kCollar], ref, dst);
  }
  for (int k = kShoulder; k <= kWrist; ++k) {
    internal::SetLocalRotationFast(s, chain_[static_cast<std::size_t>(k)], local[k], ref, dst);
  }

  out->phi_deg = phi * kRadToDeg;
  const bool wrist_clamped = std::find(out->clamped.begin(), out->clamped.end(),
                                       chain_roles_[kWrist]) != out->clamped.end();
  finish_errors(wrist_clamped ? std::optional<double>() : std::optional<double>(last_beta));
  // Without an orientation goal, keeping the captured hand orientation is a preference, not a
  // goal: a wrist held at its limit then is reported in `clamped` but does not make the goal unmet.
  const bool met = internal::GoalMet(out->position_error, scale, goal.world_R_wrist.has_value(),
                                     out->orientation_error_deg);
  if (unreachable) {
    out->status = ArmStatus::kUnreachable;
  } else if (!met) {
    out->status = ArmStatus::kLimited;
  } else if (out->chest_moved) {
    out->status = ArmStatus::kReachedWithChest;
  } else if (out->collar_moved) {
    out->status = ArmStatus::kReachedWithCollar;
  } else {
    out->status = ArmStatus::kReached;
  }
  // Chain order for the clamped list.
  std::sort(out->clamped.begin(), out->clamped.end());
}

}  // namespace mwarp::ik
