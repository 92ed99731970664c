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
  const int hips = HipsJoint();
  const std::vector<int> channels = HipsPositionChannels();
  // The position channels after layer 1, at the frames it may have changed (the others are
  // the original's).
  std::map<int, std::map<std::int64_t, double>> base;
  std::map<int, Track> moves;
  const std::vector<std::int64_t> held = store_.Frames();
  for (int ch : channels) {
    std::map<std::int64_t, double>& col = base[ch];
    for (const std::int64_t f : held) col[f] = Value(f, static_cast<std::size_t>(ch));
    moves[ch].channel = static_cast<std::size_t>(ch);
  }
  auto base_at = [&](int ch, std::int64_t f) {
    const auto it = base[ch].find(f);
    return it != base[ch].end() ? it->second : Original(f)[static_cast<std::size_t>(ch)];
  };
  Track turn;  // the hips' rotation (layer 1 turns nothing: its base is the original)
  turn.joint = skeleton_.joint(hips).euler_order ? hips : -1;
  const std::vector<const Constraint*> foot_keys = ConstraintsOn(IsFoot);
  bool any = false;
  for (int round = 0; round < 4; ++round) {
    bool added = false;
    for (const auto& [m, list] : by_frame_) {
      int k = 0;
      bool feet = false;
      for (const Solved* s : list) {
        k = std::max(k, s->constraint->k);
        feet = feet || IsFoot(s->constraint->effector);
      }
      if (!feet) continue;
      std::vector<double> frame(Current(m).begin(), Current(m).end());
      if (!AdjustFrame(m, frame)) continue;
      k = SpanRadius(m, k, foot_keys);
      for (int ch : channels) {
        const std::size_t c = static_cast<std::size_t>(ch);
        moves[ch].points[m] = {Vec3(frame[c] - base_at(ch, m), 0, 0), k};
      }
      if (turn.joint >= 0) turn.points[m] = RotationPoint(hips, frame, m, k);
      for (Solved* s : by_frame_[m]) s->hips_adjusted = true;
      added = any = true;
    }
    if (!added) break;
    for (int ch : channels) Fit(&moves[ch], &base[ch]);
    if (turn.joint >= 0) Fit(&turn);
  }
  hips_windows_.clear();
  if (any && !moves.empty()) hips_windows_ = moves.begin()->second.written;
  if (any && hips_windows_.empty()) hips_windows_ = turn.written;
}

}  // namespace mwarp::edit::internal
