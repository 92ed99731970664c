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

// Layer 5's measurements over the frame store: a frame's limit angles, original and current, for
// the limit groups its changed channels can move (the original's measured once per group and
// frame), and the correction that holds one angle at its limit. One scratch pose serves both.
class LimitCheck {
 public:
  LimitCheck(const skeleton::Skeleton& skeleton, const figure::Anatomy& anatomy,
             const figure::JointLimits& limits, FrameStore* store);

  // The limits frame f's current values break, each limit widened by the original frame, by more
  // than kLimitToleranceDeg.
  std::vector<figure::LimitViolation> Violations(std::int64_t f);
  // Writes a correction of frame f's pose that holds v's angle at its (widened) limit into
  // `frame` (on the branch nearest its values); returns the joint turned, -1 for none.
  int Hold(std::int64_t f, const figure::LimitViolation& v, std::span<double> frame);

 private:
  static constexpr double kTolerance = kLimitToleranceDeg * kDegToRad;
  struct Measured {
    unsigned groups = 0;
    figure::LimitAngles angles;
  };

  unsigned MovedGroups(std::int64_t f);
  void Fk(std::span<const double> frame, unsigned groups);
  const figure::LimitAngles& OriginalAngles(std::int64_t f, unsigned groups);

  const skeleton::Skeleton& skeleton_;
  const figure::Anatomy& anatomy_;
  const figure::JointLimits& limits_;
  FrameStore& store_;
  std::vector<int> joint_of_;  // per channel: its joint
  skeleton::Pose pose_;
  std::map<std::int64_t, Measured> original_;
  std::map<unsigned, std::vector<int>> joints_measured_;  // per group mask
};

LimitCheck::LimitCheck(const skeleton::Skeleton& skeleton, const figure::Anatomy& anatomy,
                       const figure::JointLimits& limits, FrameStore* store)
    : skeleton_(skeleton),
      anatomy_(anatomy),
      limits_(limits),
      store_(*store),
      joint_of_(static_cast<std::size_t>(skeleton.num_channels()), -1) {
  for (int j = 0; j < skeleton_.size(); ++j) {
    const skeleton::Joint& jt = skeleton_.joint(j);
    for (int c : jt.position_channel) {
      if (c >= 0) joint_of_[static_cast<std::size_t>(c)] = j;
    }
    for (const auto& rc : jt.rotation_channels) joint_of_[static_cast<std::size_t>(rc[1])] = j;
  }
}

std::vector<figure::LimitViolation> LimitCheck::Violations(std::int64_t f) {
  const unsigned groups = MovedGroups(f);
  if (groups == 0) return std::vector<figure::LimitViolation>{};
  const figure::LimitAngles& o = OriginalAngles(f, groups);
  Fk(store_.Current(f), groups);
  return figure::CheckLimits(limits_, o, anatomy_.Measure(pose_, limits_, groups), kTolerance);
}

int LimitCheck::Hold(std::int64_t f, const figure::LimitViolation& v, std::span<double> frame) {
  const figure::LimitAngles& original = OriginalAngles(f, figure::Anatomy::kAllGroups);
  const figure::JointLimits widened = figure::WidenedLimits(limits_, original, v.side);
  skeleton::ComputePose(skeleton_, frame, &pose_);
  const figure::Anatomy::Correction c =
      anatomy_.HoldLimit(widened, v.angle, v.side, pose_, original);
  if (c.joint < 0 || !skeleton_.joint(c.joint).euler_order) return -1;
  const int parent = skeleton_.joint(c.joint).parent;
  const Mat3 parent_R = parent == kNoParent ? Mat3::Identity()
                                            : pose_.world_R_joint[static_cast<std::size_t>(parent)];
  const std::vector<double> ref(frame.begin(), frame.end());
  skeleton_.SetLocalRotation(c.joint, parent_R.transpose() * c.world_R_joint, ref, frame);
  return c.joint;
}

// The limit groups frame f's changed channels can move (Anatomy::GroupsMovedBy).
unsigned LimitCheck::MovedGroups(std::int64_t f) {
  unsigned groups = 0;
  const std::span<const double> a = store_.Original(f);
  const std::span<double> b = store_.Current(f);
  for (std::size_t c = 0; c < joint_of_.size(); ++c) {
    if (joint_of_[c] >= 0 && !SameBits(a[c], b[c])) groups |= anatomy_.GroupsMovedBy(joint_of_[c]);
  }
  return groups;
}

// FK of the joints the groups' angles are measured on, into pose_.
void LimitCheck::Fk(std::span<const double> frame, unsigned groups) {
  auto it = joints_measured_.find(groups);
  if (it == joints_measured_.end()) {
    it = joints_measured_.emplace(groups, anatomy_.JointsMeasured(groups)).first;
  }
  skeleton::ComputePose(skeleton_, frame, it->second, &pose_);
}

// Frame f's original angles, measured for the groups asked for so far (each group once a frame).
const figure::LimitAngles& LimitCheck::OriginalAngles(std::int64_t f, unsigned groups) {
  Measured& m = original_[f];
  if (const unsigned missing = groups & ~m.groups; missing != 0) {
    Fk(store_.Original(f), missing);
    const figure::LimitAngles a = anatomy_.Measure(pose_, limits_, missing);
    if (a.spine.present) m.angles.spine = a.spine;
    if (a.head.present) m.angles.head = a.head;
    for (int s = 0; s < 2; ++s) {
      if (a.arm[s].present) m.angles.arm[s] = a.arm[s];
      if (a.leg[s].present) m.angles.leg[s] = a.leg[s];
    }
    m.groups |= missing;
  }
  return m.angles;
}

// Layer 5. Runs of frames beyond a limit get, at their worst frame, a point holding the joint at
// the limit (four rounds of curves); what remains is held frame by frame.
void Pipeline::HoldLimits() {
  const std::vector<std::int64_t> frames = ChangedFrames();
  if (frames.empty()) return;
  LimitCheck check(skeleton_, anatomy_, limits_, &store_);
  for (int round = 0; round < 4; ++round) {
    const std::vector<LimitPick> picks = WorstOfRuns(frames, &check);
    if (picks.empty()) return;
    HoldAtPoints(picks, &check);
  }
  // What four rounds of curves left: held frame by frame.
  for (std::int64_t f : frames) {
    for (int pass = 0; pass < 3; ++pass) {
      const std::vector<figure::LimitViolation> v = check.Violations(f);
      if (v.empty()) break;
      for (const figure::LimitViolation& x : v) {
        NoteLimitHeld(f, x);
        check.Hold(f, x, Current(f));
      }
    }
  }
}

// The worst frame of each run of frames breaking one limit (an angle on one side), noting every
// frame's violations for the report.
std::vector<LimitPick> Pipeline::WorstOfRuns(const std::vector<std::int64_t>& frames,
                                             LimitCheck* check) {
  struct Worst {
    std::int64_t frame = -1;
    std::int64_t last = -2;
    figure::LimitViolation v;
  };
  std::map<std::pair<std::string_view, int>, Worst> runs;
  std::vector<LimitPick> picks;
  for (std::int64_t f : frames) {
    for (const figure::LimitViolation& v : check->Violations(f)) {
      NoteLimitHeld(f, v);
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
  return picks;
}

// A point holding each pick's joint at its limit, at the pick's frame (radius 0: inside the
// windows the curves have), and the joints' tracks fitted again.
void Pipeline::HoldAtPoints(const std::vector<LimitPick>& picks, LimitCheck* check) {
  std::set<int> joints;
  for (const auto& [f, v] : picks) {
    std::vector<double> frame(Current(f).begin(), Current(f).end());
    const int joint = check->Hold(f, v, frame);
    if (joint < 0) continue;
    RotationTrack(joint).points[f] = RotationPoint(joint, frame, f, 0);
    joints.insert(joint);
  }
  for (int j : joints) Fit(&RotationTrack(j));
}

// Frame f needed a limit held: "elbow right", "spine_swing" (FrameRecord::limit_corrections).
void Pipeline::NoteLimitHeld(std::int64_t f, const figure::LimitViolation& v) {
  std::string what = std::string(v.angle);
  corrected_[f].insert(what + (v.side < 0 ? "" : (v.side == 0 ? " left" : " right")));
}

}  // namespace mwarp::edit::internal
