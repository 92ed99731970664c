// Layer 1 of edit.h (root moves) and the targets of every other constraint on its motion.
#include <map>
#include <vector>

#include "edit/pipeline.h"

namespace mwarp::edit::internal {

using constraints::Chain;
using constraints::Constraint;

// Layer 1. Root constraints: displacement points on the root's position channels.
void Pipeline::WarpRoot() {
  const skeleton::Joint& root = skeleton_.joint(0);
  std::map<int, Track> layers;
  for (const Constraint& c : set_.constraints) {
    if (ChainOf(c.effector) != Chain::kRoot) continue;
    const Vec3 p0 = skeleton_.LocalTranslation(0, Original(c.frame));
    const Vec3 delta = c.is_offset ? c.target : Vec3(c.target - p0);
    for (int a = 0; a < 3; ++a) {
      const int ch = root.position_channel[static_cast<std::size_t>(a)];
      if (ch < 0) continue;
      layers[ch].channel = static_cast<std::size_t>(ch);
      layers[ch].points[c.frame] = {Vec3(delta[a], 0, 0), c.k};
    }
    report::ConstraintRecord& r = Record(c);
    r.target = p0 + delta;
    r.joint = root.name;
  }
  for (auto& [ch, layer] : layers) Fit(&layer);
}

// Targets of every other constraint, on the root-moved motion (offsets relative to it).
void Pipeline::ResolveTargets() {
  skeleton::Pose pose;
  int posed = -1;
  for (const Constraint& c : set_.constraints) {
    if (ChainOf(c.effector) == Chain::kRoot) continue;
    Solved& s = solved_[static_cast<std::size_t>(c.index)];
    s.constraint = &c;
    if (posed != c.frame) {
      skeleton::ComputePose(skeleton_, Current(c.frame), &pose);
      posed = c.frame;
    }
    const Vec3 p = pose.p_world[static_cast<std::size_t>(roles_[TargetRole(c.effector)])];
    s.target = c.is_offset ? Vec3(p + c.target) : c.target;
    if (c.relative_to) {
      const int ref = c.relative_to->role ? roles_[*c.relative_to->role] : 0;
      s.target = pose.p_world[static_cast<std::size_t>(ref)] + c.target;
    }
    by_frame_[c.frame].push_back(&s);
  }
}

}  // namespace mwarp::edit::internal
