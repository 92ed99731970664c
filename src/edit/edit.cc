// The editing pipeline's driver (edit.h): Edit() checks the clip's magnitudes, makes relative
// orientations and holds absolute, and runs the layers in their order (Pipeline::Run); the layers
// live one per file (pipeline.h lists them).
#include "edit/edit.h"

#include <algorithm>
#include <cstddef>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "edit/pipeline.h"

namespace mwarp::edit {

namespace internal {

EditResult Pipeline::Run() {
  result_.report.constraint_records.resize(set_.constraints.size());
  solved_.resize(set_.constraints.size());
  WarpRoot();
  ResolveTargets();
  ReachWithBody();
  AdjustHips();
  KeepFeet();
  SolveChains();
  SolveOnTop();
  HoldLimits();
  RoundToInput();
  Measure();
  Results();
  return std::move(result_);
}

}  // namespace internal

namespace {

using constraints::Chain;
using constraints::Constraint;
using internal::ChainOf;
using internal::Exp;
using internal::TargetRole;

// The solvers square lengths: a pose whose joints lie beyond 1e12 file units would overflow to
// Inf or NaN (a clip with 1e308 in an OFFSET or a position channel), so such a clip is refused
// before solving (a root move only adds, which rounds but cannot overflow). Constraint coordinates
// are bounded by 1e12 as well (constraints::Parse), so every solved pose stays within a few 1e12
// and its squares within the range of a double.
void CheckMagnitudes(const bvh::Clip& clip, const skeleton::Skeleton& skeleton,
                     const constraints::ConstraintSet& set) {
  constexpr double kMaxMagnitude = 1e12;
  skeleton::Pose pose;
  std::set<int> frames;
  for (const constraints::Constraint& c : set.constraints) {
    if (ChainOf(c.effector) != Chain::kRoot) frames.insert(c.frame);  // solved frames
  }
  std::vector<double> values(static_cast<std::size_t>(clip.num_channels));
  for (int m : frames) {
    bvh::DecodeFrame(clip, m, values);
    skeleton::ComputePose(skeleton, values, &pose);
    for (std::size_t j = 0; j < pose.p_world.size(); ++j) {
      if (!(pose.p_world[j].cwiseAbs().maxCoeff() <= kMaxMagnitude)) {
        throw InputError(clip.source, 0, 0,
                         "frame " + std::to_string(m) + ": joint '" +
                             skeleton.joint(static_cast<int>(j)).name +
                             "' lies farther than 1e12 units from the origin; mwarp cannot "
                             "solve a pose this large");
      }
    }
  }
}

// The set with every relative orientation (constraints.h RelativeOrientation) made absolute on
// the captured pose of its frame: R x captured (world), or the rotation taken in the joint's
// parent's coordinates (parent). Root moves translate the body only, so the captured orientation
// is the one the goal is relative to. Holds become the captured position (absolute).
constraints::ConstraintSet ResolveRelative(const bvh::Clip& clip,
                                           const skeleton::Skeleton& skeleton,
                                           const figure::RoleMap& roles,
                                           const constraints::ConstraintSet& set) {
  constraints::ConstraintSet out = set;
  skeleton::Pose pose;
  std::vector<double> values(static_cast<std::size_t>(clip.num_channels));
  int posed = -1;
  for (Constraint& c : out.constraints) {
    if (!c.relative && !c.hold) continue;
    if (posed != c.frame) {
      bvh::DecodeFrame(clip, c.frame, values);
      skeleton::ComputePose(skeleton, values, &pose);
      posed = c.frame;
    }
    const int j = roles[TargetRole(c.effector)];
    const Mat3& captured = pose.world_R_joint[static_cast<std::size_t>(j)];
    if (c.hold) {  // where it is in world space: the captured position
      c.hold = false;
      c.is_offset = false;
      c.target = pose.p_world[static_cast<std::size_t>(j)];
      if (!c.relative) continue;
    }
    Mat3 turn = Exp(c.relative->rotation);
    const int parent = skeleton.joint(j).parent;
    if (c.relative->parent_frame && parent >= 0) {
      const Mat3& world_R_parent = pose.world_R_joint[static_cast<std::size_t>(parent)];
      turn = world_R_parent * turn * world_R_parent.transpose();
    }
    c.orientation = Quat(turn * captured).normalized();
    c.relative.reset();
  }
  return out;
}

}  // namespace

EditResult Edit(const figure::Figure& figure, const constraints::ConstraintSet& set,
                const EditOptions& options) {
  const bvh::Clip& clip = figure.clip();
  const skeleton::Skeleton& skeleton = figure.skeleton();
  CheckMagnitudes(clip, skeleton, set);
  // A copy of the set only when some orientation is relative or some goal a hold (a file may
  // hold 500 k constraints).
  const bool relative =
      std::any_of(set.constraints.begin(), set.constraints.end(),
                  [](const Constraint& c) { return c.relative.has_value() || c.hold; });
  const constraints::ConstraintSet resolved =
      relative ? ResolveRelative(clip, skeleton, figure.roles(), set)
               : constraints::ConstraintSet{};
  try {
    return internal::Pipeline(figure, relative ? resolved : set, options).Run();
  } catch (const InputError& e) {
    // A chain the rig cannot be solved on (ik's constructors): the clip is the file at fault.
    if (!e.file().empty()) throw;
    throw InputError(clip.source, e.line(), e.column(), e.message());
  }
}

}  // namespace mwarp::edit
