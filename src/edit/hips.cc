// Layer 2 of edit.h: hips moves where foot goals are out of their legs' reach.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "edit/pipeline.h"

namespace mwarp::edit::internal {

using constraints::Constraint;

std::vector<int> Pipeline::HipsPositionChannels() const {
  std::vector<int> out;
  for (int ch : skeleton_.joint(HipsJoint()).position_channel) {
    if (ch >= 0) out.push_back(ch);
  }
  return out;
}

// The least hips move that brings every foot goal of frame m into reach, applied to `frame`.
bool Pipeline::AdjustFrame(int m, std::span<double> frame) {
  std::vector<ik::LegReach> reach;
  ik::LegFrame lf;
  for (const Solved* s : by_frame_[m]) {
    if (!IsFoot(s->constraint->effector)) continue;
    const ik::LegSolver& leg = Leg(SideOf(s->constraint->effector));
    leg.Prepare(frame, &lf);
    ik::LegReach r;
    leg.Reach(lf, &r.p_world_hip, &r.d_min, &r.d_max);
    r.p_world_goal = s->target;
    reach.push_back(r);
  }
  if (reach.empty()) return false;
  skeleton::Pose pose;
  skeleton::ComputePose(skeleton_, frame, &pose);
  const int hips = HipsJoint();
  const ik::RootAdjustment adj =
      ik::SolveRootAdjustment(reach, pose.p_world[static_cast<std::size_t>(hips)]);
  if (!adj.needed) return false;
  const std::vector<double> reference(frame.begin(), frame.end());
  return ik::ApplyRootAdjustment(skeleton_, hips, adj, reference, frame);
}

// Layer 2. Hips adjustments where foot goals are out of reach: one smooth displacement.
void Pipeline::AdjustHips() {
  HipsTracks hips = StartHipsTracks();
  const std::vector<const Constraint*> foot_keys = ConstraintsOn(IsFoot);
  bool any = false;
  // Rounds: the curves through this round's points may carry other foot goals out of reach.
  for (int round = 0; round < 4; ++round) {
    bool added = false;
    for (const auto& [m, list] : by_frame_) {
      if (AddHipsPoints(m, list, foot_keys, round == 0, &hips)) added = any = true;
    }
    if (!added) break;
    for (int ch : hips.channels) Fit(&hips.moves[ch], &hips.base[ch]);
    if (hips.turn.joint >= 0) Fit(&hips.turn);
  }
  // The frames the hips' curves changed, for WarnMovedFeet.
  hips_windows_.clear();
  if (any && !hips.moves.empty()) hips_windows_ = hips.moves.begin()->second.written;
  if (any && hips_windows_.empty()) hips_windows_ = hips.turn.written;
}

// Layer 2's tracks, empty, on top of layer 1: its position channels' values at the frames it may
// have changed (the frames the store holds; the others are the original's).
HipsTracks Pipeline::StartHipsTracks() {
  HipsTracks t;
  t.channels = HipsPositionChannels();
  const std::vector<std::int64_t> held = store_.Frames();
  for (int ch : t.channels) {
    std::map<std::int64_t, double>& col = t.base[ch];
    for (const std::int64_t f : held) col[f] = Value(f, static_cast<std::size_t>(ch));
    t.moves[ch].channel = static_cast<std::size_t>(ch);
  }
  // The hips' rotation (layer 1 turns nothing: its base is the original).
  const int hips = HipsJoint();
  t.turn.joint = skeleton_.joint(hips).euler_order ? hips : -1;
  return t;
}

// The points of frame m when a foot goal there is out of reach, or (first round) the body reach
// moved the hips there: the hips' move that brings every foot goal of m into reach, with the
// widest radius the foot keys' windows allow (one smooth displacement over their span), or the
// body move's radius. Returns whether m got points.
bool Pipeline::AddHipsPoints(int m, const std::vector<Solved*>& list,
                             const std::vector<const Constraint*>& foot_keys, bool first_round,
                             HipsTracks* hips) {
  int k = 0;
  bool feet = false;
  for (const Solved* s : list) {
    k = std::max(k, s->constraint->k);
    feet = feet || IsFoot(s->constraint->effector);
  }
  // The body reach's move (reach.cc), once: later rounds stand on the curve through it.
  const auto body = body_moves_.find(m);
  if (!feet && body == body_moves_.end()) return false;
  std::vector<double> frame(Current(m).begin(), Current(m).end());
  bool moved = false;
  if (first_round && body != body_moves_.end()) {
    const std::vector<double> reference = frame;
    moved = ik::ApplyRootAdjustment(skeleton_, HipsJoint(), body->second.move, reference, frame);
  }
  if (feet && AdjustFrame(m, frame)) moved = true;
  if (!moved) return false;
  k = body != body_moves_.end() ? std::max(k, body->second.k) : SpanRadius(m, k, foot_keys);
  for (int ch : hips->channels) {
    const std::size_t c = static_cast<std::size_t>(ch);
    hips->moves[ch].points[m] = {Vec3(frame[c] - BaseAt(&hips->base[ch], m, c), 0, 0), k};
  }
  if (hips->turn.joint >= 0) hips->turn.points[m] = RotationPoint(HipsJoint(), frame, m, k);
  for (Solved* s : list) s->hips_adjusted = true;
  return true;
}

}  // namespace mwarp::edit::internal
