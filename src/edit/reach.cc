// Layer 2's body reach (edit.h): hand and head goals beyond their chains' reach are reached by
// moving the hips (lowered, shifted, the pelvis pitched towards the goal) while the legs keep the
// feet where they were, as a person crouches to pick something off the floor or steps the body
// towards a head goal. The move is found here; AdjustHips applies it as its first round's point.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <set>
#include <span>
#include <utility>
#include <vector>

#include "contacts/contacts.h"
#include "edit/pipeline.h"

namespace mwarp::edit::internal {

using constraints::Chain;
using constraints::Constraint;
using constraints::Effector;
using figure::Role;

namespace {

// The body move's four parameters: the hips moved along up (negative: lowered), towards the goal
// and sideways, as shares of the figure's height, and the pelvis pitched towards the goal
// (radians, about `side`), with their bounds: a deep squat lowers the hips by about half the
// height; a bow pitches the pelvis by about 90 degrees.
struct Frame3 {
  Vec3 up, forward, side;  // side = up x forward
};
constexpr std::array<double, 4> kLow = {-0.6, -0.4, -0.3, -0.35};
constexpr std::array<double, 4> kHigh = {0.1, 0.4, 0.3, 1.6};
// The goal is reached with this share of its chain to spare (it is sought this much farther
// from the chain's root), so the arm is not left locked straight at the edge of its reach.
constexpr double kReachMargin = 0.02;
// A move is kept when it meets every goal, or takes at least a quarter off what the goals miss.
constexpr double kWorthKeeping = 0.75;

ik::RootAdjustment MoveOf(const std::array<double, 4>& x, double height, const Frame3& axes,
                          const Vec3& pivot) {
  ik::RootAdjustment a;
  a.needed = true;
  a.feasible = true;
  a.pivot = pivot;
  a.translation = height * (x[0] * axes.up + x[1] * axes.forward + x[2] * axes.side);
  a.world_R_turn = Mat3(Eigen::AngleAxisd(x[3], axes.side));
  return a;
}

}  // namespace

// Whether the capture has the foot (0 left, 1 right) planted at frame f (contacts.h, default
// options), found on first use.
bool Pipeline::FootPlanted(std::size_t side, std::int64_t f) {
  if (planted_[0].empty()) {
    const contacts::Result found = contacts::Find(figure_, contacts::Options{});
    planted_[0] = contacts::Mask(found, contacts::Part::kLeftFoot, static_cast<int>(nf_));
    planted_[1] = contacts::Mask(found, contacts::Part::kRightFoot, static_cast<int>(nf_));
  }
  return planted_[side][static_cast<std::size_t>(f)] != 0;
}

// How far the goals stay out of reach after `move` on `base` (the sum of their solves' position
// errors, each sought kReachMargin of its chain farther out than its target, away from its
// chain's root joint `roots[i]`, over the figure's height); +inf where a leg could no longer keep
// its ankle (`ankles`, left and right).
double Pipeline::ReachShortfall(const std::vector<Solved*>& goals, std::span<const int> roots,
                                std::span<const KeptAnkle> ankles, std::span<const double> base,
                                const ik::RootAdjustment& move, std::vector<double>* scratch) {
  scratch->assign(base.begin(), base.end());
  if (!ik::ApplyRootAdjustment(skeleton_, HipsJoint(), move, base, *scratch)) {
    return std::numeric_limits<double>::infinity();
  }
  skeleton::Pose pose;
  skeleton::ComputePose(skeleton_, *scratch, &pose);
  for (std::size_t side = 0; side < ankles.size(); ++side) {
    const Role hip = side == 0 ? Role::kLeftHip : Role::kRightHip;
    const double d = (ankles[side].p - pose.p_world[static_cast<std::size_t>(roles_[hip])]).norm();
    if (d > ankles[side].hi || d < ankles[side].lo) return std::numeric_limits<double>::infinity();
  }
  double shortfall = 0.0;
  for (std::size_t i = 0; i < goals.size(); ++i) {
    const Solved* s = goals[i];
    Vec3 out = s->target - pose.p_world[static_cast<std::size_t>(roots[i])];
    const double n = out.norm();
    if (n > 0.0) out *= kReachMargin * s->result.chain_length / n;
    const ik::ChainResult r = TrySolve(*s, false, *scratch, s->target + out);
    shortfall += std::max(0.0, r.position_error - kPositionTolerance * r.chain_length);
  }
  return shortfall / figure_.measures().height;
}

// The least body move (pattern search over the four parameters of MoveOf, the move's size a
// thousandth of the shortfall's weight) that brings the frame's hand and head goals into reach
// (`goals`: the frame's, a missed one first: the move goes towards it)
// with the feet kept; false when no move is worth keeping (kWorthKeeping).
bool Pipeline::FindBodyMove(int m, const std::vector<Solved*>& goals, ik::RootAdjustment* move) {
  const figure::BodyMeasures& body = figure_.measures();
  const double height = body.height;
  if (!(height > 0.0)) return false;
  const std::vector<double> base(Current(m).begin(), Current(m).end());
  skeleton::Pose pose;
  skeleton::ComputePose(skeleton_, base, &pose);
  auto at = [&](Role r) { return pose.p_world[static_cast<std::size_t>(roles_[r])]; };
  // The legs keep the ankles the capture has planted (contacts.h) where they are: within their
  // reach (LegSolver::Reach, a billionth inside), or no farther out of it than the capture has
  // them (a stance leg captured straight). Both legs must be mapped.
  for (const Role r : {Role::kLeftAnkle, Role::kRightAnkle, Role::kLeftHip, Role::kRightHip,
                       Role::kLeftKnee, Role::kRightKnee}) {
    if (roles_[r] < 0) return false;
  }
  std::array<KeptAnkle, 2> ankles;
  for (std::size_t side = 0; side < 2; ++side) {
    const ik::LegSolver& leg = Leg(side == 0 ? figure::Side::kLeft : figure::Side::kRight);
    ik::LegFrame lf;
    leg.Prepare(base, &lf);
    Vec3 hip;
    double d_min = 0.0, d_max = 0.0;
    leg.Reach(lf, &hip, &d_min, &d_max);
    KeptAnkle& a = ankles[side];
    a.p = at(side == 0 ? Role::kLeftAnkle : Role::kRightAnkle);
    if (!FootPlanted(side, m)) {
      a.hi = std::numeric_limits<double>::infinity();  // in the air: it goes with the hips
      continue;
    }
    const double d0 = (a.p - hip).norm();
    a.lo = std::min(d_min * (1.0 + 1e-9), d0);
    a.hi = std::max(d_max * (1.0 - 1e-9), d0);
  }
  const Vec3 hips = pose.p_world[static_cast<std::size_t>(HipsJoint())];
  Frame3 axes;
  axes.up = body.up;
  Vec3 towards = goals.front()->target - hips;
  towards -= towards.dot(axes.up) * axes.up;
  if (towards.norm() < 1e-6 * height) {
    // Straight above or below: forward is the figure's (up x right, right from the hips).
    Vec3 right = at(Role::kRightHip) - at(Role::kLeftHip);
    right -= right.dot(axes.up) * axes.up;
    if (right.norm() < 1e-9 * height) return false;
    towards = axes.up.cross(right);
  }
  axes.forward = towards.normalized();
  axes.side = axes.up.cross(axes.forward).normalized();

  std::vector<int> roots;
  for (const Solved* s : goals) roots.push_back(ChainJoints(*s->constraint).front());
  std::vector<double> scratch;
  std::array<double, 4> x = {0, 0, 0, 0};
  auto cost = [&](const std::array<double, 4>& p, double* shortfall) {
    *shortfall =
        ReachShortfall(goals, roots, ankles, base, MoveOf(p, height, axes, hips), &scratch);
    const double size = std::abs(p[0]) + std::abs(p[1]) + std::abs(p[2]) + 0.3 * std::abs(p[3]);
    return *shortfall + 1e-3 * size;
  };
  double start = 0.0;
  double best = cost(x, &start);
  if (start == 0.0 || !std::isfinite(start)) return false;
  double short_best = start;
  std::array<double, 4> step = {0.1, 0.1, 0.1, 0.35};
  for (int evals = 0; step[0] > 1e-6 && evals < 600;) {
    bool improved = false;
    for (std::size_t i = 0; i < 4; ++i) {
      for (const double sign : {1.0, -1.0}) {
        std::array<double, 4> y = x;
        y[i] = std::clamp(y[i] + sign * step[i], kLow[i], kHigh[i]);
        if (y[i] == x[i]) continue;
        double shortfall = 0.0;
        const double c = cost(y, &shortfall);
        ++evals;
        if (c < best) {
          best = c;
          short_best = shortfall;
          x = y;
          improved = true;
        }
      }
    }
    if (!improved) {
      for (double& s : step) s /= 2.0;
    }
  }
  if (!(short_best == 0.0 || short_best <= kWorthKeeping * start)) return false;
  *move = MoveOf(x, height, axes, hips);
  return true;
}

// After AdjustHips: foot holds at every frame of each hips window (the frames its curves wrote)
// that holds a body move, where the capture has that foot planted and it has no goal of its own:
// the ankle where layer 1 left it (kept_ankles_), its world orientation kept (LegGoal::free_foot).
void Pipeline::KeepFeet() {
  if (body_moves_.empty()) return;
  for (const auto& [a, b] : hips_windows_) {
    int k = -1;
    for (auto it = body_moves_.lower_bound(static_cast<int>(a));
         it != body_moves_.end() && it->first <= b; ++it) {
      k = std::max(k, it->second.k);
    }
    if (k < 0) continue;
    for (std::int64_t f = a; f <= b; ++f) {
      const int frame = static_cast<int>(f);
      const auto ankles = kept_ankles_.find(frame);
      if (ankles == kept_ankles_.end()) continue;
      std::vector<Solved*>& list = by_frame_[frame];
      for (const Effector foot : {Effector::kLeftFoot, Effector::kRightFoot}) {
        const bool held = std::any_of(list.begin(), list.end(), [&](const Solved* s) {
          return s->constraint->effector == foot;
        });
        if (held || !FootPlanted(foot == Effector::kLeftFoot ? 0 : 1, frame)) continue;
        Constraint& c = kept_feet_.emplace_back();
        c.index = -1;
        c.frame = frame;
        c.effector = foot;
        c.k = std::max(k, 1);
        Solved& s = kept_solved_.emplace_back();
        s.constraint = &c;
        s.target = ankles->second[foot == Effector::kLeftFoot ? 0 : 1];
        list.insert(list.begin(), &s);
      }
    }
  }
}

// Layer 2's body reach: at each frame whose hand or head goals are out of reach (and no foot goal
// of the file places the legs), the move FindBodyMove finds, with the feet kept over the window.
void Pipeline::ReachWithBody() {
  if (!options_.body_reach) return;
  std::vector<std::pair<int, std::vector<Solved*>>> todo;
  for (auto& [m, list] : by_frame_) {
    // The frame's hand and head goals, those missed first: the move must not cost the others.
    // A frame with a foot goal is layer 2's foot rule's: no probe solves there.
    const bool feet = std::any_of(list.begin(), list.end(),
                                  [](const Solved* s) { return IsFoot(s->constraint->effector); });
    if (feet) continue;
    std::vector<Solved*> missed, met;
    for (Solved* s : list) {
      const Chain chain = ChainOf(s->constraint->effector);
      if (chain == Chain::kArm || chain == Chain::kHead) {
        // The solve's chain length is what ReachShortfall's margin is a share of; layer 3
        // solves again.
        s->result = TrySolve(*s, false, Current(m), s->target);
        const ik::ChainResult& r = s->result;
        const bool miss = r.position_error > kPositionTolerance * r.chain_length + r.soft_shortfall;
        (miss ? missed : met).push_back(s);
      }
    }
    if (missed.empty()) continue;
    missed.insert(missed.end(), met.begin(), met.end());
    todo.emplace_back(m, std::move(missed));
  }
  for (auto& [m, goals] : todo) {
    BodyMove& b = body_moves_[m];
    if (!FindBodyMove(m, goals, &b.move)) {
      body_moves_.erase(m);
      continue;
    }
    for (Solved* s : by_frame_[m]) {
      b.k = std::max(b.k, s->constraint->k);
      s->body_reach = true;
    }
    // The ankles where layer 1 leaves them, over twice the move's radius (its curve's window
    // lies within it), for KeepFeet.
    skeleton::Pose pose;
    const int reach = 2 * std::max(b.k, 1);
    for (int f = std::max(0, m - reach); f <= std::min<std::int64_t>(nf_ - 1, m + reach); ++f) {
      if (kept_ankles_.contains(f)) continue;
      skeleton::ComputePose(skeleton_, Current(f), &pose);
      kept_ankles_[f] = {pose.p_world[static_cast<std::size_t>(roles_[Role::kLeftAnkle])],
                         pose.p_world[static_cast<std::size_t>(roles_[Role::kRightAnkle])]};
    }
  }
}

}  // namespace mwarp::edit::internal
