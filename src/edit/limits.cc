// Layer 5 of edit.h: joint limits held on every frame the edit changed.
#include <cstdint>
#include <map>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "edit/pipeline.h"

namespace mwarp::edit::internal {

// Layer 5.
void Pipeline::HoldLimits() {
  const std::vector<std::int64_t> frames = ChangedFrames();
  if (frames.empty()) return;
  // The channel -> joint map, for the limit groups a frame's changed channels can move.
  std::vector<int> joint_of(nc_, -1);
  for (int j = 0; j < skeleton_.size(); ++j) {
    const skeleton::Joint& jt = skeleton_.joint(j);
    for (int c : jt.position_channel) {
      if (c >= 0) joint_of[static_cast<std::size_t>(c)] = j;
    }
    for (const auto& rc : jt.rotation_channels) joint_of[static_cast<std::size_t>(rc[1])] = j;
  }
  auto moved_groups = [&](std::int64_t f) {
    unsigned groups = 0;
    const std::span<const double> a = Original(f);
    const std::span<double> b = Current(f);
    for (std::size_t c = 0; c < nc_; ++c) {
      if (joint_of[c] >= 0 && !SameBits(a[c], b[c])) {
        groups |= anatomy_.GroupsMovedBy(joint_of[c]);
      }
    }
    return groups;
  };
  const figure::JointLimits& limits = limits_;
  const double tol = kLimitToleranceDeg * kDegToRad;
  skeleton::Pose pose;
  // The original frame's angles, measured for the groups asked for so far.
  struct Measured {
    unsigned groups = 0;
    figure::LimitAngles angles;
  };
  std::map<std::int64_t, Measured> original;
  std::map<unsigned, std::vector<int>> joints_measured;  // per group mask
  auto fk = [&](std::span<const double> frame, unsigned groups) {
    auto it = joints_measured.find(groups);
    if (it == joints_measured.end()) {
      it = joints_measured.emplace(groups, anatomy_.JointsMeasured(groups)).first;
    }
    skeleton::ComputePose(skeleton_, frame, it->second, &pose);
  };
  auto original_angles = [&](std::int64_t f, unsigned groups) -> const figure::LimitAngles& {
    Measured& m = original[f];
    if (const unsigned missing = groups & ~m.groups; missing != 0) {
      fk(Original(f), missing);
      const figure::LimitAngles a = anatomy_.Measure(pose, limits, missing);
      if (a.spine.present) m.angles.spine = a.spine;
      if (a.head.present) m.angles.head = a.head;
      for (int s = 0; s < 2; ++s) {
        if (a.arm[s].present) m.angles.arm[s] = a.arm[s];
        if (a.leg[s].present) m.angles.leg[s] = a.leg[s];
      }
      m.groups |= missing;
    }
    return m.angles;
  };
  auto violations = [&](std::int64_t f) {
    const unsigned groups = moved_groups(f);
    if (groups == 0) return std::vector<figure::LimitViolation>{};
    const figure::LimitAngles& o = original_angles(f, groups);
    fk(Current(f), groups);
    return figure::CheckLimits(limits, o, anatomy_.Measure(pose, limits, groups), tol);
  };
  // Writes a correction of frame f's pose into `frame` (nearest branch to its current values).
  auto hold = [&](std::int64_t f, const figure::LimitViolation& v, std::span<double> frame) {
    const figure::JointLimits widened =
        figure::WidenedLimits(limits, original_angles(f, figure::Anatomy::kAllGroups), v.side);
    skeleton::ComputePose(skeleton_, frame, &pose);
    const figure::Anatomy::Correction c = anatomy_.HoldLimit(widened, v.angle, v.side, pose);
    if (c.joint < 0 || !skeleton_.joint(c.joint).euler_order) return -1;
    const int parent = skeleton_.joint(c.joint).parent;
    const Mat3 parent_R = parent == kNoParent
                              ? Mat3::Identity()
                              : pose.world_R_joint[static_cast<std::size_t>(parent)];
    const std::vector<double> ref(frame.begin(), frame.end());
    skeleton_.SetLocalRotation(c.joint, parent_R.transpose() * c.world_R_joint, ref, frame);
    return c.joint;
  };
  auto note = [&](std::int64_t f, const figure::LimitViolation& v) {
    std::string what = std::string(v.angle);
    corrected_[f].insert(what + (v.side < 0 ? "" : (v.side == 0 ? " left" : " right")));
  };
  for (int round = 0; round < 4; ++round) {
    // The worst frame of each run of frames breaking one limit.
    struct Worst {
      std::int64_t frame = -1;
      std::int64_t last = -2;
      figure::LimitViolation v;
    };
    std::map<std::pair<std::string_view, int>, Worst> runs;
    std::vector<std::pair<std::int64_t, figure::LimitViolation>> picks;
    for (std::int64_t f : frames) {
      for (const figure::LimitViolation& v : violations(f)) {
        note(f, v);
        Worst& w = runs[{v.angle, v.side}];
        if (w.last != f - 1 && w.frame >= 0) picks.emplace_back(w.frame, w.v);
        if (w.last != f - 1 || v.excess > w.v.excess) {
          w.frame = f;
          w.v = v;
        }
        w.last = f;
      }
    }
    for (const auto& [key, w] : runs) picks.emplace_back(w.frame, w.v);
    if (picks.empty()) return;
    std::set<int> joints;
    for (const auto& [f, v] : picks) {
      std::vector<double> frame(Current(f).begin(), Current(f).end());
      const int joint = hold(f, v, frame);
      if (joint < 0) continue;
      RotationTrack(joint).points[f] = RotationPoint(joint, frame, f, 0);
      joints.insert(joint);
    }
    for (int j : joints) Fit(&RotationTrack(j));
  }
  // What four rounds of curves left: held frame by frame.
  for (std::int64_t f : frames) {
    for (int pass = 0; pass < 3; ++pass) {
      const std::vector<figure::LimitViolation> v = violations(f);
      if (v.empty()) break;
      for (const figure::LimitViolation& x : v) {
        note(f, x);
        hold(f, x, Current(f));
      }
    }
  }
}

}  // namespace mwarp::edit::internal
