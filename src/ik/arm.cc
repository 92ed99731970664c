#include "ik/arm.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "core/error.h"
#include "ik/chain3.h"
#include "ik/geometry.h"
#include "ik/swivel_model.h"
#include "ik/two_bone.h"

namespace mwarp::ik {

using internal::AddClamped;
using internal::AngleBetween;
using internal::AnyPerpendicular;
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
  internal::ChainFk(f, f.world_R_chest_parent, f.p_world_joint[kChest], local, c, first);
}

// Step 3 (arm.h): the elbow's direction from the shoulder-wrist axis (unit, perpendicular to
// it): towards the goal's elbow when it lies off the axis (`from_goal`; on it, `ignored`), else
// by the swivel mode, on the current chest and collar `cur`.
Vec3 ElbowPole(const ArmSolver& solver, const ArmFrame& f, const ArmGoal& goal,
               const ChainPose& cur, const Mat3& target_R, const Vec3& axis, const SwivelFrame& sf,
               const Vec3& captured_pole, double scale, bool* from_goal, bool* ignored) {
  const Vec3& S = cur.p_world[kShoulder];
  // The table's swivel for the target hand's roll on the current chest (only when asked for).
  auto table_phi = [&] { return TablePhi(solver.HandRollOf(target_R, cur.world_R[kChest])); };
  Vec3 pole = Vec3::Zero();
  if (goal.p_world_elbow) {
    Vec3 v = *goal.p_world_elbow - S;
    v -= v.dot(axis) * axis;
    if (v.norm() > 1e-9 * scale) {
      pole = v.normalized();
      *from_goal = true;
    } else {
      *ignored = true;
    }
  }
  if (!*from_goal) {
    if (goal.swivel == SwivelMode::kTable) {
      pole = SwivelDirection(sf, table_phi());
    } else {
      pole = CarryPole(cur.world_R[kCollar] * f.collar_axis, axis, captured_pole);
      if (pole.norm() < 0.5) pole = SwivelDirection(sf, table_phi());
      if (goal.swivel == SwivelMode::kRelative) {
        const double delta = table_phi() - TablePhi(f.beta);
        pole = SwivelDirection(sf, SwivelAngle(sf, pole) + delta);
      } else if (goal.swivel == SwivelMode::kLearned) {
        const double delta =
            LearnedSwivelChange(solver, f, goal, S, cur.world_R[kChest], target_R, axis, pole);
        pole = SwivelDirection(sf, SwivelAngle(sf, pole) + delta);
      }
    }
  }
  return pole;
}

// Step 4 (arm.h) for one elbow direction: the shoulder and elbow rotations that put the wrist on
// the goal with the elbow towards `pole_world`, into the chain's local rotations and pose (from
// the shoulder down); returns the upper arm's twist there (limits.h, humeral twist).
struct ShoulderSolve {
  const ArmFrame& f;
  const figure::Anatomy& anatomy;
  figure::Side side;
  const TwoBoneChain& tb;
  const Vec3& goal_p;
  double min_interior;
  Mat3 (&local)[5];
  ChainPose& cur;
  TwoBoneSolution& sol;

  double operator()(const Vec3& pole_world) const {
    sol = SolveTwoBone(tb, goal_p, pole_world, min_interior);
    local[kShoulder] =
        (cur.world_R[kCollar] * f.prev_R_parent[kShoulder]).transpose() * sol.world_R_root;
    local[kElbow] = f.parent_R_joint[kElbow] * sol.mid_R_bend;
    ChainFk(f, local, &cur, kShoulder);
    return anatomy.HumeralTwist(side, cur.world_R[kChest], cur.world_R[kShoulder],
                                cur.p_world[kShoulder], cur.p_world[kElbow]);
  }
};

// Step 4 within the upper arm's twist limit: solves with `pole`; if the twist leaves its limit,
// swivels the elbow back by the least angle that brings it within (the wrist stays exact), or,
// when no swivel can, holds the upper arm at the limit by turning it about its own axis (the
// wrist then misses the goal). `pole` becomes the elbow direction used; returns whether the
// twist had left its limit.
bool HoldHumeralTwist(const ShoulderSolve& solve, const figure::JointLimits& limits, double mirror,
                      const Vec3& axis, Vec3* pole) {
  // excess > 0 when the twist is outside.
  const double lo = limits.humeral_twist_min;
  const double hi = limits.humeral_twist_max;
  auto excess = [&](double t) { return std::max(t - hi, lo - t); };
  double twist = solve(*pole);
  if (!(excess(twist) > kLimitSlack)) return false;
  const Vec3 p0 = *pole;
  // delta in the swivel's sense (swivel.h: +phi turns about the axis by -mirror * phi), so the
  // left arm searches the mirror image of the right arm's path.
  auto turned = [&](double delta) { return Vec3(Eigen::AngleAxisd(-mirror * delta, axis) * p0); };
  const std::optional<double> delta =
      internal::LeastAdmissibleSwivel([&](double t) { return excess(solve(turned(t))) <= 0.0; });
  if (delta) {
    *pole = turned(*delta);
    solve(*pole);
    return true;
  }
  twist = solve(p0);
  *pole = p0;
  const double t = std::clamp(twist, lo, hi);
  ChainPose& cur = solve.cur;
  const Vec3 hum = (cur.p_world[kElbow] - cur.p_world[kShoulder]).normalized();
  const Mat3 turn = Eigen::AngleAxisd(-mirror * (twist - t), hum).toRotationMatrix();
  solve.local[kShoulder] = (cur.world_R[kCollar] * solve.f.prev_R_parent[kShoulder]).transpose() *
                           turn * cur.world_R[kShoulder];
  ChainFk(solve.f, solve.local, &cur, kShoulder);
  return true;
}

}  // namespace

struct ArmSolver::State {
  Mat3 local[5];
  ChainPose cap, cur;
  Mat3 target_R;          // wanted hand orientation (before the wrist's limits)
  double lu = 0, ll = 0;  // upper and lower arm
  double scale = 0;       // lu + ll
  double d_min = 0, d_max = 0;
  bool unreachable = false;
  bool collar_moved = false;
  bool chest_moved = false;
  bool arm_changed = false;  // shoulder and elbow were re-derived (not the captured arm)
  bool hand_changed = false;
  bool elbow_from_goal = false;
  bool elbow_ignored = false;
  double soft_shortfall = 0.0;    // distance the soft reach leaves between wrist and goal
  Vec3 soft_goal = Vec3::Zero();  // the wrist target after soft reach
  double phi = 0.0;
  TwoBoneSolution sol;
  FixedList<figure::Role, 8> clamped;
};

ArmSolver::ArmSolver(const figure::Figure& figure, figure::Side side)
    : anatomy_(&figure.anatomy()),
      side_(side),
      mirror_(figure::Mirror(side)),
      limits_(figure.limits()) {
  using figure::Role;
  const bool right = side == figure::Side::kRight;
  chain_roles_ = {Role::kChest, right ? Role::kRightCollar : Role::kLeftCollar,
                  right ? Role::kRightShoulder : Role::kLeftShoulder,
                  right ? Role::kRightElbow : Role::kLeftElbow,
                  right ? Role::kRightWrist : Role::kLeftWrist};
  internal::CheckLimits(limits_);
  chain_ = internal::MapChain(anatomy_->skeleton(), anatomy_->roles(), chain_roles_, "arm",
                              /*allow_repeats=*/true);
  collar_axis_c_ = anatomy_->ChestDirection(limits_.collar.axis, side);
  shoulder_axis_c_ = anatomy_->ChestDirection(limits_.shoulder.axis, side);
  swivel_reference_c_ = anatomy_->SwivelReference(side);
}

SwivelBasis ArmSolver::Basis(const Mat3& world_R_chest) const {
  return SwivelBasis{world_R_chest * anatomy_->chest_up(), world_R_chest * swivel_reference_c_,
                     mirror_};
}

double ArmSolver::HandRollOf(const Mat3& world_R_wrist, const Mat3& world_R_chest) const {
  return HandRoll(world_R_wrist * anatomy_->hand_axis(side_),
                  world_R_wrist * anatomy_->hand_side(side_), Basis(world_R_chest));
}

void ArmSolver::Prepare(std::span<const double> frame, ArmFrame* out) const {
  const skeleton::Skeleton& s = anatomy_->skeleton();
  MWARP_ASSERT(frame.size() >= static_cast<std::size_t>(s.num_channels()), "frame too short");
  const int hips = anatomy_->hips_joint();
  const bool spine = hips != chain_[kChest] && internal::IsAncestor(s, hips, chain_[kChest]);
  internal::PrepareChain(s, chain_, frame, &out->world_R_chest_parent, out->parent_R_joint,
                         out->prev_R_parent, out->prev_p_joint, out->world_R_joint,
                         out->p_world_joint, spine ? hips : -1, &out->world_R_hips);
  // The captured world pose recomposed from the chain's relative transforms, as Solve does.
  ChainPose cap;
  ChainFk(*out, out->parent_R_joint, &cap);
  for (int k = 0; k < 5; ++k) {
    out->world_R_joint[k] = cap.world_R[k];
    out->p_world_joint[k] = cap.p_world[k];
  }
  const Vec3* p = cap.p_world;
  const Mat3* r = cap.world_R;
  const Vec3 upper = p[kElbow] - p[kShoulder];
  const Vec3 lower = p[kWrist] - p[kElbow];
  const Vec3 axis =
      NormalizedOr(upper + lower, NormalizedOr(upper, r[kChest] * -anatomy_->chest_up()));
  // Elbow direction: the captured one, blended near a straight arm with the rig hinge's.
  TwoBoneChain tb = internal::TwoBoneAt(*out, kElbow, p[kShoulder], r[kShoulder]);
  tb.rig_hinge = anatomy_->elbow_hinge(side_);
  Vec3 pole = CapturedPole(tb);
  if (pole.norm() < 0.5) {
    pole = SwivelDirection(MakeSwivelFrame(axis, Basis(r[kChest])), TablePhi(0.0));
  }
  const Mat3 collar_inv = r[kCollar].transpose();
  out->collar_axis = collar_inv * axis;
  out->collar_pole = collar_inv * pole;
  out->beta = HandRollOf(r[kWrist], r[kChest]);
  out->phi = SwivelAngle(MakeSwivelFrame(axis, Basis(r[kChest])), pole);
  out->angles = figure::LimitAngles{};
  if (spine) out->angles.spine = anatomy_->MeasureSpine(out->world_R_hips, r[kChest]);
  figure::ArmAngles& a = out->angles.arm[figure::SideIndex(side_)];
  a.present = true;
  const Mat3 chest_inv = r[kChest].transpose();
  a.collar_swing = AngleBetween(chest_inv * (p[kShoulder] - p[kCollar]), collar_axis_c_);
  a.shoulder_swing = AngleBetween(chest_inv * upper, shoulder_axis_c_);
  a.humeral_twist = anatomy_->HumeralTwist(side_, r[kChest], r[kShoulder], p[kShoulder], p[kElbow]);
  a.elbow_interior = AngleBetween(-upper, lower);
  a.forearm_twist =
      anatomy_->ForearmTwist(side_, r[kShoulder], r[kWrist], p[kShoulder], p[kElbow], p[kWrist]);
  a.wrist_swing = AngleBetween(r[kWrist] * anatomy_->hand_axis(side_), lower);
  out->limits = figure::WidenedLimits(limits_, out->angles, figure::SideIndex(side_));
}

ChainResult ArmSolver::Solve(std::span<const double> frame, const ArmGoal& goal) const {
  ArmFrame f;
  Prepare(frame, &f);
  ChainResult r;
  Solve(f, goal, &r);
  return r;
}

// Turns the chest by world rotation q about its joint, within the spine's limits. Returns false
// if the chest is held (another chain owns it) or had to be clamped.
bool ArmSolver::TurnChest(const ArmFrame& f, const ArmGoal& goal, const Mat3& q, State* st) const {
  if (goal.hold_chest) return false;
  Mat3 world = q * st->cur.world_R[kChest];
  const bool clamped =
      f.angles.spine.present && anatomy_->ClampSpine(f.limits, f.world_R_hips, &world);
  st->local[kChest] = f.world_R_chest_parent.transpose() * world;
  st->chest_moved = true;
  if (clamped) AddClamped(chain_roles_[kChest], &st->clamped);
  ChainFk(f, st->local, &st->cur);
  return !clamped;
}

// Step 1: collar / chest adjustment when the goal is out of reach or too close.
void ArmSolver::Reach(const ArmFrame& f, const ArmGoal& goal, State* st) const {
  const Vec3& goal_p = goal.p_world_wrist;
  const double slack = 1e-12 * st->scale;
  auto out_of_range = [&](double r) { return r > st->d_max + slack || r < st->d_min - slack; };
  double reach = (goal_p - st->cur.p_world[kShoulder]).norm();
  // The paper's "restart": a turned chest moves the collar joint, so the collar is aimed again
  // from there. At most eight closed-form passes, stopping as soon as the goal is in reach (a
  // bounded restart, not an optimiser); with fewer than eight, a few T-pose goals that the
  // numerical 12-DOF reference reaches were missed (tests/ik/reference_test.cc).
  const bool far = reach > st->d_max;
  const double collar_max = f.limits.collar.swing_max;
  for (int pass = 0; pass < 8 && out_of_range(reach); ++pass) {
    const double target = far ? st->d_max : st->d_min;
    // (a) Collar: least swing of the clavicle that puts the shoulder at `target` from the goal.
    ChainPose& cur = st->cur;
    const Vec3 clav = cur.p_world[kShoulder] - cur.p_world[kCollar];
    const double lc = clav.norm();
    const Vec3 gk = goal_p - cur.p_world[kCollar];
    const double dk = gk.norm();
    if (lc > 1e-9 * st->scale && dk > 1e-9 * st->scale) {
      const double cos_psi = (dk * dk + lc * lc - target * target) / (2.0 * lc * dk);
      const double psi = std::acos(std::clamp(cos_psi, -1.0, 1.0));
      Vec3 axis = gk.cross(clav);  // turning gk about it towards clav opens the angle
      if (axis.norm() < kTiny * dk * lc) axis = AnyPerpendicular(gk);
      const Vec3 dir = Eigen::AngleAxisd(psi, axis.normalized()) * (gk / dk);
      const Vec3 cone_w = cur.world_R[kChest] * collar_axis_c_;
      const Vec3 clamped_dir = ClampToCone(dir, cone_w, collar_max);
      if ((clamped_dir - dir).norm() > 1e-12) AddClamped(chain_roles_[kCollar], &st->clamped);
      const Mat3 q = MinimalRotation(clav, clamped_dir);
      if (RotationAngle(q) > 0.0) {
        st->local[kCollar] =
            (cur.world_R[kChest] * f.prev_R_parent[kCollar]).transpose() * q * cur.world_R[kCollar];
        st->collar_moved = true;
        ChainFk(f, st->local, &cur);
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
      if (rho > 1e-9 * st->scale && dcg > 1e-9 * st->scale) {
        const Vec3 ucg = cg / dcg;
        Vec3 w = sv - sv.dot(ucg) * ucg;
        if (w.norm() < 1e-9 * rho) {
          const Vec3 up = cur.world_R[kChest] * anatomy_->chest_up();
          w = up - up.dot(ucg) * ucg;
        }
        w = w.norm() > kTiny ? Vec3(w.normalized()) : AnyPerpendicular(ucg);
        // x: distance of the new shoulder from the chest along ucg; clamped to [-rho, rho]
        // (no intersection: the nearest / farthest point, best effort).
        const double x_raw = (rho * rho - target * target + dcg * dcg) / (2.0 * dcg);
        const double x = std::clamp(x_raw, -rho, rho);
        const double h = std::sqrt(std::max(0.0, rho * rho - x * x));
        TurnChest(f, goal, MinimalRotation(sv, x * ucg + h * w), st);
      }
      reach = (goal_p - cur.p_world[kShoulder]).norm();
    }
  }
  if (out_of_range(reach)) st->unreachable = true;
}

// Steps 2-4: elbow angle, swivel and shoulder from the current chest and collar.
void ArmSolver::PlaceElbow(const ArmFrame& f, const ArmGoal& goal, State* st) const {
  ChainPose& cur = st->cur;
  st->local[kShoulder] = f.parent_R_joint[kShoulder];
  st->local[kElbow] = f.parent_R_joint[kElbow];
  if (st->chest_moved || st->collar_moved) {
    ChainFk(f, st->local, &cur);
  } else {
    cur = st->cap;
  }
  TwoBoneChain tb = internal::TwoBoneAt(f, kElbow, cur.p_world[kShoulder], cur.world_R[kShoulder]);
  tb.rig_hinge = anatomy_->elbow_hinge(side_);
  const Vec3& S = cur.p_world[kShoulder];
  const SwivelBasis basis = Basis(cur.world_R[kChest]);

  // Step 2's soft reach: the target distance d approaches Lmax without reaching it.
  Vec3 goal_p = goal.p_world_wrist;
  st->soft_shortfall = 0.0;
  internal::SoftenGoal(S, goal.soft_reach, st->d_max, kTiny * st->scale, &goal_p,
                       &st->soft_shortfall);
  const Vec3 g = goal_p - S;
  st->soft_goal = goal_p;
  const Vec3 axis = g.norm() > kTiny * st->scale
                        ? Vec3(g.normalized())
                        : NormalizedOr(cur.p_world[kWrist] - S, -basis.up, 0.0);

  // Step 3: the elbow's direction from the shoulder-wrist axis.
  const SwivelFrame sf = MakeSwivelFrame(axis, basis);
  const Vec3 captured_pole = cur.world_R[kCollar] * f.collar_pole;
  st->elbow_from_goal = false;
  Vec3 pole = ElbowPole(*this, f, goal, cur, st->target_R, axis, sf, captured_pole, st->scale,
                        &st->elbow_from_goal, &st->elbow_ignored);
  // The captured wrist with the captured elbow direction is the captured arm. Near a straight
  // elbow the law of cosines turns rounding of |goal - shoulder| (1e-16) into bends of
  // sqrt(1e-16), so that case keeps the captured shoulder and elbow exactly. (The elbow direction
  // of an almost straight arm is the rounding of a tiny offset: equal to 1e-9.)
  if (!st->chest_moved && !st->collar_moved && st->soft_shortfall == 0.0 &&
      (goal_p - st->cap.p_world[kWrist]).norm() <= 1e-12 * st->scale &&
      (pole - captured_pole).norm() <= 1e-9) {
    st->sol = TwoBoneSolution{};
    st->sol.world_R_root = cur.world_R[kShoulder];
    st->sol.in_reach = true;
    st->arm_changed = false;
    st->phi = f.phi;
    return;
  }
  st->arm_changed = true;
  // Step 4 with the upper arm's twist limit.
  const ShoulderSolve solve{f,         *anatomy_, side_,  tb, goal_p, f.limits.elbow_interior_min,
                            st->local, cur,       st->sol};
  if (HoldHumeralTwist(solve, f.limits, mirror_, axis, &pole)) {
    AddClamped(chain_roles_[kShoulder], &st->clamped);
  }
  st->phi = SwivelAngle(sf, pole);
}

// Step 6: shoulder cone. Turn the chest so the cone comes back around the arm, then clamp.
void ArmSolver::HoldShoulderCone(const ArmFrame& f, const ArmGoal& goal, State* st) const {
  const double shoulder_max = f.limits.shoulder.swing_max;
  auto shoulder_excess = [&](Vec3* cone_w, Vec3* hum) {
    *cone_w = st->cur.world_R[kChest] * shoulder_axis_c_;
    *hum = (st->cur.p_world[kElbow] - st->cur.p_world[kShoulder]).normalized();
    return AngleBetween(*hum, *cone_w) - shoulder_max;
  };
  Vec3 cone_w;
  Vec3 hum;
  double excess = shoulder_excess(&cone_w, &hum);
  if (excess <= kLimitSlack) return;
  Vec3 axis = cone_w.cross(hum);
  axis = axis.norm() > kTiny ? Vec3(axis.normalized()) : AnyPerpendicular(cone_w);
  if (!TurnChest(f, goal, Eigen::AngleAxisd(excess, axis).toRotationMatrix(), st)) {
    st->unreachable = true;
  }
  PlaceElbow(f, goal, st);
  if (!st->sol.in_reach) st->unreachable = true;
  excess = shoulder_excess(&cone_w, &hum);
  if (excess > kLimitSlack) {
    // Hold the humerus on the cone's boundary (the wrist misses the goal).
    const Vec3 on_cone = ClampToCone(hum, cone_w, shoulder_max);
    const Mat3 q = MinimalRotation(hum, on_cone);
    st->local[kShoulder] = (st->cur.world_R[kCollar] * f.prev_R_parent[kShoulder]).transpose() * q *
                           st->cur.world_R[kShoulder];
    st->arm_changed = true;
    AddClamped(chain_roles_[kShoulder], &st->clamped);
    ChainFk(f, st->local, &st->cur);
  }
}

// Step 5: wrist, exact orientation unless the hand would leave the forearm's twist limit or the
// wrist's cone around the forearm.
void ArmSolver::OrientHand(const ArmFrame& f, const ArmGoal& goal, State* st) const {
  ChainPose& cur = st->cur;
  // The captured arm keeping its captured hand: nothing to do (bit for bit). A free hand riding on
  // its forearm keeps its captured local rotation (bit for bit) unless a limit below holds it.
  if (!st->arm_changed && !goal.world_R_wrist) {
    st->hand_changed = false;
    return;
  }
  const bool ride = !goal.world_R_wrist && goal.free_hand == FreeEnd::kParent;
  if (ride) st->target_R = cur.world_R[kWrist];
  Mat3 want = st->target_R;
  const Vec3& S = cur.p_world[kShoulder];
  const Vec3& E = cur.p_world[kElbow];
  const Vec3& W = cur.p_world[kWrist];
  const Vec3 forearm = (W - E).normalized();
  bool clamped = false;
  // The wrist's cone around the forearm first; then the forearm's twist (limits.h: about the
  // upper arm, with the bend undone about the rig's hinge) by a turn of the hand about the
  // forearm, which keeps the cone. The twist moves by cos(gamma) of that turn, gamma the hinge's
  // tilt from the arm's plane's normal: secant steps find the turn to 1e-12 rad.
  const Vec3 h = want * anatomy_->hand_axis(side_);
  const double wrist_max = f.limits.wrist_swing_max;
  // Cheap test first: cos of the angle against cos of the limit (both unit vectors).
  if (h.dot(forearm) < std::cos(wrist_max) + 1e-6 &&
      AngleBetween(h, forearm) > wrist_max + kLimitSlack) {
    want = MinimalRotation(h, ClampToCone(h, forearm, wrist_max)) * want;
    clamped = true;
  }
  auto twist_of = [&](double theta) {
    return anatomy_->ForearmTwist(side_, cur.world_R[kShoulder],
                                  Eigen::AngleAxisd(theta, forearm).toRotationMatrix() * want, S, E,
                                  W);
  };
  const double twist0 = anatomy_->ForearmTwist(side_, cur.world_R[kShoulder], want, S, E, W);
  const double target = std::clamp(twist0, f.limits.forearm_twist_min, f.limits.forearm_twist_max);
  if (std::abs(target - twist0) > kLimitSlack) {
    double a = 0.0, fa = twist0 - target;
    double b = mirror_ * (target - twist0), fb = twist_of(b) - target;
    for (int i = 0; i < 12 && std::abs(fb) > 1e-12 && fb != fa; ++i) {
      const double c = b - fb * (b - a) / (fb - fa);
      a = b;
      fa = fb;
      b = c;
      fb = twist_of(b) - target;
    }
    want = Eigen::AngleAxisd(b, forearm).toRotationMatrix() * want;
    clamped = true;
  }
  if (ride && !clamped) {
    st->hand_changed = false;
    return;
  }
  if (clamped) AddClamped(chain_roles_[kWrist], &st->clamped);
  const Mat3 parent = cur.world_R[kElbow] * f.prev_R_parent[kWrist];
  internal::OrientJoint(parent, want, &st->local[kWrist], &cur.world_R[kWrist]);
  st->hand_changed = true;
}

void ArmSolver::Finish(const ArmFrame& f, const ArmGoal& goal, State* st, ChainResult* out) const {
  (void)f;
  const ChainPose& cur = st->cur;
  out->p_world_end = cur.p_world[kWrist];
  out->position_error = (cur.p_world[kWrist] - goal.p_world_wrist).norm();
  out->orientation_error_deg = internal::OrientationErrorDeg(cur.world_R[kWrist], st->target_R);
  out->beta_deg = HandRollOf(cur.world_R[kWrist], cur.world_R[kChest]) * kRadToDeg;
  out->phi_deg = st->phi * kRadToDeg;
  out->elbow_from_goal = st->elbow_from_goal;
  if (st->elbow_ignored) out->warnings.push_back(SolveWarning::kElbowGoalOnAxis);
  if (st->soft_shortfall > 0.0) out->warnings.push_back(SolveWarning::kSoftReach);
  out->soft_shortfall = st->soft_shortfall;
  out->collar_moved = st->collar_moved;
  out->chest_moved = st->chest_moved;
  // Rotations: chest and collar only when they moved, shoulder and elbow when re-derived, so
  // untouched joints stay bit-identical.
  if (st->chest_moved) out->rotations.push_back({chain_[kChest], st->local[kChest]});
  if (st->collar_moved) out->rotations.push_back({chain_[kCollar], st->local[kCollar]});
  if (st->arm_changed || st->collar_moved || st->chest_moved) {
    out->rotations.push_back({chain_[kShoulder], st->local[kShoulder]});
    out->rotations.push_back({chain_[kElbow], st->local[kElbow]});
  }
  if (st->hand_changed) out->rotations.push_back({chain_[kWrist], st->local[kWrist]});
  // Without an orientation goal, keeping the captured hand orientation is a preference, not a
  // goal: a wrist held at its limit then is reported in `clamped` but does not make it unmet.
  // With soft reach the wrist is measured against the softened target.
  const double error = (cur.p_world[kWrist] - st->soft_goal).norm();
  const bool met = internal::GoalMet(error, st->scale, goal.world_R_wrist.has_value(),
                                     out->orientation_error_deg);
  if (st->unreachable) {
    out->status = SolveStatus::kUnreachable;
  } else if (!met) {
    out->status = SolveStatus::kLimited;
  } else if (st->chest_moved) {
    out->status = SolveStatus::kReachedWithChest;
  } else if (st->collar_moved) {
    out->status = SolveStatus::kReachedWithCollar;
  } else {
    out->status = SolveStatus::kReached;
  }
  out->clamped = st->clamped;
  internal::SortClamped(&out->clamped);
}

void ArmSolver::Solve(const ArmFrame& f, const ArmGoal& goal, ChainResult* out) const {
  *out = ChainResult{};
  State st;
  for (int k = 0; k < 5; ++k) st.local[k] = f.parent_R_joint[k];
  st.cap = internal::CapturedPose<5>(f);
  st.cur = st.cap;
  st.target_R = internal::TargetRotation(goal.world_R_wrist, st.cap.world_R[kWrist]);
  st.lu = f.prev_p_joint[kElbow].norm();
  st.ll = f.prev_p_joint[kWrist].norm();
  st.scale = st.lu + st.ll;
  out->chain_length = st.scale;
  if (internal::IsDegenerate(st.lu, st.ll)) {
    out->status = SolveStatus::kDegenerate;
    out->p_world_end = st.cap.p_world[kWrist];
    out->position_error = (st.cap.p_world[kWrist] - goal.p_world_wrist).norm();
    out->orientation_error_deg = internal::OrientationErrorDeg(st.cap.world_R[kWrist], st.target_R);
    out->beta_deg = f.beta * kRadToDeg;
    return;
  }
  st.d_min = internal::MinReach(st.lu, st.ll, std::cos(f.limits.elbow_interior_min));
  st.d_max = st.lu + st.ll;
  Reach(f, goal, &st);
  PlaceElbow(f, goal, &st);
  HoldShoulderCone(f, goal, &st);
  if (!st.sol.in_reach) {
    st.unreachable = true;
    const double d_goal = (goal.p_world_wrist - st.cur.p_world[kShoulder]).norm();
    if (d_goal < st.d_min) AddClamped(chain_roles_[kElbow], &st.clamped);
  }
  OrientHand(f, goal, &st);
  Finish(f, goal, &st, out);
}

}  // namespace mwarp::ik
