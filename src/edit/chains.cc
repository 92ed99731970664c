// Layers 3 and 4 of edit.h: the chains solved at each constrained frame, and solved again on top
// of the curves of other keys.
#include <algorithm>
#include <cstddef>
#include <map>
#include <set>
#include <span>
#include <vector>

#include "edit/pipeline.h"

namespace mwarp::edit::internal {

using constraints::Chain;
using constraints::Constraint;
using constraints::Effector;
using figure::Role;

// The solve the effector table names for the constraint on `frame`, not applied.
ik::ChainResult Pipeline::TrySolve(const Solved& s, bool hold_chest, std::span<const double> frame,
                                   const Vec3& target) {
  const Constraint& c = *s.constraint;
  switch (ChainOf(c.effector)) {
    case Chain::kArm: {
      ik::ArmGoal goal;
      goal.p_world_wrist = target;
      goal.world_R_wrist = c.orientation;
      goal.p_world_elbow = c.elbow;
      goal.swivel = options_.swivel;
      goal.hold_chest = hold_chest;
      goal.soft_reach = options_.soft_reach;
      goal.free_hand = options_.free_hand;
      return Arm(SideOf(c.effector)).Solve(frame, goal);
    }
    case Chain::kLeg: {
      ik::LegGoal goal;
      goal.p_world_ankle = target;
      goal.world_R_ankle = c.orientation;
      goal.soft_reach = options_.soft_reach;
      goal.free_foot = options_.free_foot;
      return Leg(SideOf(c.effector)).Solve(frame, goal);
    }
    case Chain::kHead: {
      ik::HeadGoal goal;
      goal.p_world_head = target;
      goal.world_R_head = c.orientation;
      goal.free_head = options_.free_head;
      return Head().Solve(frame, goal);
    }
    case Chain::kRoot:
      break;
  }
  MWARP_ASSERT(false, "root constraints are not solved per chain");
  return {};
}

// Solves constraint s on `frame` and writes the rotations into it (nearest Euler branch to `ref`).
void Pipeline::SolveOne(Solved* s, bool hold_chest, std::span<const double> ref,
                        std::span<double> frame) {
  s->result = TrySolve(*s, hold_chest, frame, s->target);
  ik::ApplyRotations(skeleton_, s->result, ref, frame);
  s->solved_error = s->result.position_error;
  s->solved_orientation = s->result.orientation_error_deg;
}

// Solves every chain at frame m on the current values and records the points of the joints the
// solves changed. `on_top`: layer 4 (see edit.h); returns the joints whose points changed.
std::set<int> Pipeline::SolveFrame(int m, bool on_top) {
  std::vector<double> frame(Current(m).begin(), Current(m).end());
  const std::vector<int> joints = SolveFrameChains(m, on_top, frame);
  std::map<int, int> radius = ChangedJointRadii(m);
  if (on_top) {
    PinChainJoints(m, joints, frame, &radius);
  } else {
    // What layer 3 changed at m is m's own: layer 4 does not hold it (SolveFrameChains).
    owned_[m].clear();
    for (const auto& [j, k] : radius) owned_[m].insert(j);
  }
  std::set<int> changed;
  for (const auto& [j, k] : radius) {
    RotationTrack(j).points[m] = RotationPoint(j, frame, m, k);
    changed.insert(j);
  }
  return changed;
}

// SolveFrame's solves, in file order, into `frame`; returns the joints of the frame's chains.
std::vector<int> Pipeline::SolveFrameChains(int m, bool on_top, std::span<double> frame) {
  std::vector<Solved*>& list = by_frame_[m];
  std::vector<int> joints;
  bool has_head = false;
  for (Solved* s : list) {
    for (int j : ChainJoints(*s->constraint)) joints.push_back(j);
    has_head = has_head || ChainOf(s->constraint->effector) == Chain::kHead;
  }
  // Solves write into the frame on the branch of its current values; the points take only the
  // rotations.
  const std::vector<double> ref(frame.begin(), frame.end());
  const int chest = roles_[Role::kChest];
  // Layer 4 holds the chest for hands unless a chain of this frame moved it in layer 3.
  const bool chest_owned = owned_[m].contains(chest);
  const bool hold = has_head || (on_top && !chest_owned);
  for (std::size_t i = 0; i < list.size(); ++i) {
    // With a head goal at this frame the head chain owns the chest (its 3-DOF root); hands
    // keep the chest as the head leaves it and adjust with the collar only.
    SolveOne(list[i], hold, ref, frame);
    // A later chain that moved the chest shared with earlier hands: solve those again with the
    // chest held (every goal of the frame holds together).
    if (i > 0 && list[i]->result.chest_moved) {
      for (std::size_t j = 0; j < i; ++j) {
        if (IsHand(list[j]->constraint->effector)) SolveOne(list[j], true, ref, frame);
      }
    }
  }
  return joints;
}

// The joints the solves at m changed, each with the largest k of the constraints that changed it.
std::map<int, int> Pipeline::ChangedJointRadii(int m) {
  const int chest = roles_[Role::kChest];
  std::map<int, int> radius;
  for (const Solved* s : by_frame_[m]) {
    const Constraint& c = *s->constraint;
    const std::vector<const Constraint*> same =
        ConstraintsOn([&](Effector e) { return e == c.effector; });
    for (const ik::JointRotation& r : s->result.rotations) {
      // The arm's reach adjustment (collar, chest) spans the hand's keys (SpanRadius).
      const bool adjustment =
          IsHand(c.effector) && (r.joint == chest || r.joint == Arm(SideOf(c.effector)).chain()[1]);
      int& k = radius[r.joint];
      k = std::max(k, adjustment ? SpanRadius(m, c.k, same) : c.k);
    }
  }
  return radius;
}

// Layer 4: pins the frame's other chain joints where other keys' curves put them, since the
// solves stand on them. A pin has radius 0: it holds its frame inside the curve's existing window
// and widens it nowhere (a wider pin would carry the change onto the next key, and so on).
void Pipeline::PinChainJoints(int m, const std::vector<int>& joints, std::span<const double> frame,
                              std::map<int, int>* radius) {
  for (int j : joints) {
    if (radius->contains(j)) continue;
    bool moved = false;
    for (const auto& [axis, ch] : skeleton_.joint(j).rotation_channels) {
      (void)axis;
      moved = moved || !SameBits(frame[static_cast<std::size_t>(ch)],
                                 Original(m)[static_cast<std::size_t>(ch)]);
    }
    if (moved) radius->emplace(j, 0);
  }
}

// Layer 3.
void Pipeline::SolveChains() {
  std::set<int> joints;
  for (const auto& [m, list] : by_frame_) {
    const std::set<int> j = SolveFrame(m, /*on_top=*/false);
    joints.insert(j.begin(), j.end());
  }
  for (int j : joints) Fit(&RotationTrack(j));
}

// Whether FK of the current values meets constraint s as well as its own solve did.
bool Pipeline::HoldsAsSolved(const Solved& s, const skeleton::Pose& pose) {
  const Constraint& c = *s.constraint;
  const auto j = static_cast<std::size_t>(roles_[TargetRole(c.effector)]);
  const double scale = std::max(s.result.chain_length, 1e-300);
  const double slack = kPositionTolerance * scale;
  const double error = (pose.p_world[j] - s.target).norm();
  if (error > s.solved_error + slack) return false;
  if (c.orientation) {
    const double o = AngleBetweenDeg(c.orientation->toRotationMatrix(), pose.world_R_joint[j]);
    if (o > s.solved_orientation + kOrientationToleranceDeg) return false;
  }
  return true;
}

// Layer 4.
void Pipeline::SolveOnTop() {
  skeleton::Pose pose;
  for (int round = 0; round < 3; ++round) {
    std::set<int> joints;
    for (const auto& [m, list] : by_frame_) {
      skeleton::ComputePose(skeleton_, Current(m), &pose);
      bool holds = true;
      for (const Solved* s : list) holds = holds && HoldsAsSolved(*s, pose);
      if (holds) continue;
      const std::set<int> j = SolveFrame(m, /*on_top=*/true);
      joints.insert(j.begin(), j.end());
    }
    if (joints.empty()) break;
    for (int j : joints) Fit(&RotationTrack(j));
  }
}

}  // namespace mwarp::edit::internal
