// Skeleton (joint tree, rest offsets, channel layout) and forward kinematics.
//
// Local transform of a joint, parent frame <- joint frame (the DESIGN.md convention, the same as
// three.js BVHLoader and Blender):
//     parent_T_joint = Translate(t) * R,
//     R = R_{c0}(v0) * R_{c1}(v1) * ...   over the joint's rotation channels in listed order
//                                         (intrinsic; acting on column vectors; degrees on disk),
//     t = OFFSET + (x, y, z)   when the joint's position channels are added   (PositionMode::kAdd)
//     t = (x, y, z)            when they replace the OFFSET (PositionMode::kReplace)
// where (x, y, z) are the Xposition/Yposition/Zposition values in any listed order (a missing one
// counts as 0 with kAdd and as the OFFSET's coordinate with kReplace). A joint without position
// channels is translated by its OFFSET. World: world_T_joint = world_T_parent * parent_T_joint;
// a ROOT's parent is the world. End Sites sit at their OFFSET in their joint's frame.
//
// Position channels are ambiguous in real files, so the reading is a policy, chosen per clip by
// DetectPositionPolicy (or forced with `--position-channels add|replace`) and reported by
// `mwarp info`:
// - root: kReplace when the root has a non-zero OFFSET and its position values lie nearer to the
//   OFFSET than to the origin (absolute positions, e.g. CMU 10_01, bvh-toolbox walk01,
//   LAFAN1-resolved Geno, MakeHuman's T-pose): adding would count the OFFSET twice. "Nearer" is
//   summed over the axes that have a channel, each axis weighted by 1 / (its variance over all
//   frames + (1e-3 |OFFSET|)^2): sum_a ((mean_a - o_a)^2 - mean_a^2) / (var_a + floor) < 0. The
//   weight lets the steady height axis decide over the travelling ground axes (CMU 10_01 runs
//   50 units along Z but keeps its hips within 1.4 units of the OFFSET's height). Otherwise kAdd
//   (a zero OFFSET, where both readings agree; or values near the origin, e.g. MakeHuman's face
//   pose units, whose root positions are all 0). With several ROOTs, kReplace needs every one
//   with a non-zero OFFSET to agree.
// - other joints with position channels: each votes from its frame-0 values (x, y, z), over the
//   axes that have a channel: "replace" when they lie nearer to its OFFSET than to the origin
//   (sum_a (x_a - o_a)^2 - x_a^2 < 0), "add" when nearer to the origin (> 0), no vote when
//   equidistant (a zero OFFSET with zero values). When the votes agree, or nobody votes, that
//   reading (kReplace only with at least one "replace" vote): Bandai Namco and LAFAN1-resolved
//   Geno, whose values equal the OFFSETs up to ~1e-5 (adding would double every bone), are
//   kReplace; MakeHuman's T-pose, whose 143 non-root position channels are 0 under non-zero
//   OFFSETs, is kAdd. When they disagree, one joint must not outvote the rest: only the steady
//   voters vote, those whose values stay within kSteadyShare x max(|OFFSET|, |frame-0 values|) of
//   their frame-0 values on every frame (a joint that moves carries motion, e.g. a Bandai Hips
//   under a zero joint_Root whose OFFSET holds where the capture started, z = -427 with the body
//   near z = 0: its frame-0 values say where the capture started, not how the channels read);
//   all voters vote when none is steady. kReplace when the "replace" votes outnumber the "add"
//   votes, else kAdd (a tie keeps the BVH reading).
// Units: file units and radians in memory, double precision.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "core/euler.h"
#include "core/names.h"
#include "core/types.h"

namespace mwarp::skeleton {

enum class PositionMode { kAdd, kReplace };

// A non-root joint is "steady" (DetectPositionPolicy) when its position values stay within this
// share of max(|OFFSET|, |frame-0 values|) of their frame-0 values on every frame. Bandai's and
// Geno's constant joints are exactly constant; 1e-3 is the print precision of their values.
inline constexpr double kSteadyShare = 1e-3;

struct PositionPolicy {
  PositionMode root = PositionMode::kAdd;    // ROOT joints with position channels
  PositionMode others = PositionMode::kAdd;  // non-root joints with position channels
  std::string reason;  // one sentence: which reading and why ("forced by --position-channels")
};

// The policy for this clip, with its reason (see the header comment for the rules). The reason
// names, for the root and for the other joints, the reading and the evidence, e.g. "root: position
// channels replace OFFSET, because ROOT Hips has OFFSET (0, 103.511, 0) and its position channels
// average (...) over 101 frames, nearer to the OFFSET than to the origin (...); other joints: no
// position channels."
PositionPolicy DetectPositionPolicy(const bvh::Clip& clip);
// Both modes forced to `mode`.
PositionPolicy ForcedPolicy(PositionMode mode);
// ForcedPolicy(*forced) when `forced` is set (--position-channels), else DetectPositionPolicy.
PositionPolicy ChoosePolicy(const bvh::Clip& clip, std::optional<PositionMode> forced);
// "add" or "replace", as the command line and the report spell them.
inline constexpr NameTable<PositionMode, 2> kPositionModes = {
    {{PositionMode::kAdd, "add"}, {PositionMode::kReplace, "replace"}}};
inline constexpr std::string_view PositionModeName(PositionMode mode) {
  return NameOf(kPositionModes, mode);
}

struct Joint {
  std::string name;
  int parent = kNoParent;      // parent < own index
  std::vector<int> children;   // indices, file order
  Vec3 offset = Vec3::Zero();  // parent frame, file units
  bool has_end_site = false;
  Vec3 end_site_offset = Vec3::Zero();  // this joint's frame
  // Index into a frame's values of the X, Y, Z position channel, -1 where absent.
  std::array<int, 3> position_channel{-1, -1, -1};
  PositionMode position_mode = PositionMode::kAdd;
  // Rotation channels in listed order: (axis 0..2, index into a frame's values).
  std::vector<std::array<int, 2>> rotation_channels;
  // Set when the joint has exactly three rotation channels on three distinct axes: the only joints
  // whose rotation an IK solver may set freely.
  std::optional<EulerOrder> euler_order;
};

struct Pose;
class Skeleton;
void ComputePose(const Skeleton& s, std::span<const double> frame, Pose* pose);

class Skeleton {
 public:
  Skeleton(const bvh::Clip& clip, PositionPolicy policy);

  int size() const { return static_cast<int>(joints_.size()); }
  const Joint& joint(int i) const { return joints_[static_cast<std::size_t>(i)]; }
  const std::vector<Joint>& joints() const { return joints_; }
  int num_channels() const { return num_channels_; }
  const PositionPolicy& policy() const { return policy_; }
  int Find(std::string_view name) const;  // index or -1

  // parent_R_joint from the frame's rotation channels (identity when the joint has none).
  Mat3 LocalRotation(int j, std::span<const double> frame) const;
  // Translation part of parent_T_joint (file units), per the position policy.
  Vec3 LocalTranslation(int j, std::span<const double> frame) const;

  // Writes parent_R_joint into the joint's three rotation channels of `frame` (degrees), choosing
  // the Euler branch and 360-degree wraps nearest to `reference` (a frame of the same layout,
  // usually the original one). Requires joint(j).euler_order.
  void SetLocalRotation(int j, const Mat3& parent_R_joint, std::span<const double> reference,
                        std::span<double> frame) const;
  // Writes a translation of parent_T_joint into the joint's position channels per its mode
  // (inverse of LocalTranslation; axes without a channel are left alone).
  void SetLocalTranslation(int j, const Vec3& t, std::span<double> frame) const;

 private:
  friend void ComputePose(const Skeleton& s, std::span<const double> frame, Pose* pose);
  friend void ComputePose(const Skeleton& s, std::span<const double> frame,
                          std::span<const int> joints, Pose* pose);
  void ComputePoseImpl(std::span<const double> frame, Pose* pose) const;
  void ComputeJoint(std::size_t i, const double* values, Pose* pose) const;

  // Flat per-joint data for ComputePose, filled by the constructor (no per-call lookups).
  struct FkJoint {
    int parent = kNoParent;
    Vec3 offset = Vec3::Zero();
    std::array<int, 3> position_channel{-1, -1, -1};
    bool has_positions = false;
    bool replace = false;    // position_mode == kReplace
    int rotation_begin = 0;  // into fk_rotations_
    int rotation_count = 0;
  };

  std::vector<Joint> joints_;
  int num_channels_ = 0;
  PositionPolicy policy_;
  std::vector<FkJoint> fk_;
  std::vector<std::array<int, 2>> fk_rotations_;  // (axis, value index), all joints concatenated
};

// World transforms of every joint at one frame.
struct Pose {
  std::vector<Vec3> p_world;                      // joint origin, world frame, file units
  std::vector<Mat3> world_R_joint;                // joint orientation
  Vec3 EndSite(const Skeleton& s, int j) const {  // world position of joint j's End Site
    return p_world[static_cast<std::size_t>(j)] +
           world_R_joint[static_cast<std::size_t>(j)] * s.joint(j).end_site_offset;
  }
};

// Forward kinematics of `frame` (num_channels values). `pose` is resized as needed; reusing one
// Pose across calls does not allocate.
void ComputePose(const Skeleton& s, std::span<const double> frame, Pose* pose);
// The same for the joints `joints` only (ascending; every listed joint's parent is listed too):
// their entries equal ComputePose's bit for bit, the others keep whatever they held.
void ComputePose(const Skeleton& s, std::span<const double> frame, std::span<const int> joints,
                 Pose* pose);

// Rest-pose joint origins (all rotations zero): every joint frame has the root's orientation, so
// differences of these are vectors in any joint's own frame at rest.
inline std::vector<Vec3> RestPositions(const Skeleton& s, std::span<const double> reference) {
  std::vector<Vec3> rest(static_cast<std::size_t>(s.size()), Vec3::Zero());
  for (int j = 0; j < s.size(); ++j) {
    const int p = s.joint(j).parent;
    rest[static_cast<std::size_t>(j)] =
        (p == kNoParent ? Vec3::Zero() : rest[static_cast<std::size_t>(p)]) +
        s.LocalTranslation(j, reference);
  }
  return rest;
}

// True when `ancestor` is j or one of its ancestors.
inline bool IsAncestor(const Skeleton& s, int ancestor, int j) {
  for (; j != kNoParent; j = s.joint(j).parent) {
    if (j == ancestor) return true;
  }
  return false;
}

}  // namespace mwarp::skeleton
