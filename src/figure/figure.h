// The figure of one clip: its skeleton (joints and the position-channel reading), its roles
// (roles.h), its measures at frame 0 (limb lengths, height, up axis), its anatomy (anatomy.h:
// the frames every angle and limit is measured in) and its joint limits (limits.h), built once
// per clip per run and passed down by const reference to everything that needs them (contacts,
// the terrain walk, the edit and its solvers, the page of an edit).
//
// Conventions: world frame of the clip, file units, radians in memory (those of the headers
// above). The reference frame is frame 0 (all zeros for a clip without frames): the measures are
// taken on it and the anatomy's rest translations come from it.
//
// Cost: building a figure parses nothing and runs forward kinematics once (frame 0's measures).
// The anatomy (FK of up to 1000 frames for the hinges) and the captured poses (FK of every frame)
// are built on first use, once, whoever asks first; both are safe to ask for from several threads.
// A clip read with bvh::Decode::kLazy is decoded only where read: frame 0, the hinge frames, and
// every frame for CapturedPoses().
//
// Lifetime: the figure keeps a reference to its clip (which must outlive it) and is neither copied
// nor moved (the anatomy points into it).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "figure/anatomy.h"
#include "figure/limits.h"
#include "figure/roles.h"
#include "skeleton/skeleton.h"

namespace mwarp::figure {

// One table of role overrides, applied after detection: a constraint file's `skeleton.roles` or a
// --roles file's `roles`. `source` and `json_path` name it in messages (ApplyOverrides).
struct RoleSource {
  RoleOverrides table;
  std::string source;
  std::string json_path;
};

// What a figure is built from besides its clip.
struct Spec {
  // The reading of position channels; nullopt = detected (skeleton::ChoosePolicy).
  std::optional<skeleton::PositionMode> position_channels;
  // Applied in order after DetectRoles (a later table wins on a role both set).
  std::vector<RoleSource> roles;
  // The joint limits of every solve and check (a --limits file; default: the built-in ones).
  JointLimits limits = DefaultJointLimits();
};

class Figure {
 public:
  // Builds the figure of `clip`. Throws InputError for an override naming an unknown role or a
  // joint the skeleton lacks (ApplyOverrides).
  Figure(const bvh::Clip& clip, const Spec& spec);
  // From parts already made (tests and tools that build their own role map): `skeleton` must be
  // of `clip`; roles are taken as given.
  Figure(const bvh::Clip& clip, skeleton::Skeleton skeleton, const RoleMap& roles,
         const JointLimits& limits = DefaultJointLimits());
  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;
  ~Figure();

  const bvh::Clip& clip() const { return *clip_; }
  const skeleton::Skeleton& skeleton() const { return skeleton_; }
  const RoleMap& roles() const { return roles_; }
  const JointLimits& limits() const { return limits_; }
  // Frame 0's values (Clip::values layout of one frame); zeros when the clip has no frames.
  std::span<const double> reference_frame() const { return reference_; }
  // Measure() at the reference frame; default BodyMeasures (zero lengths) without frames.
  const BodyMeasures& measures() const { return measures_; }
  // The anatomy: rest translations of the reference frame, hinges measured on the clip's hinge
  // frames (HingeSampleFrames).
  const Anatomy& anatomy() const;
  // Forward kinematics of every captured frame (skeleton::ComputePose, all joints).
  const std::vector<skeleton::Pose>& CapturedPoses() const;

  // Process-wide counts of the work above, for tests that check it is done once per clip: figures
  // built (each takes its measures once), anatomies built, whole-clip FK passes.
  static std::int64_t FiguresBuilt();
  static std::int64_t AnatomiesBuilt();
  static std::int64_t PosePassesComputed();

 private:
  void Init();
  const bvh::Clip* clip_;
  skeleton::Skeleton skeleton_;
  RoleMap roles_;
  JointLimits limits_;
  std::vector<double> reference_;
  BodyMeasures measures_;
  mutable std::once_flag anatomy_once_, poses_once_;
  mutable std::unique_ptr<const Anatomy> anatomy_;
  mutable std::vector<skeleton::Pose> poses_;
};

}  // namespace mwarp::figure
