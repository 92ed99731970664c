// Anatomy of one skeleton: the frames every solver and every joint limit measures angles in,
// taken once from the rig's rest pose and its motion, so that an angle means the same on every
// rig (CMU, Daz, Bandai's bone-aligned +X rest pose, MakeHuman's Z-up rig ...).
//
// Rest pose: every rotation channel zero, translations of the reference frame (frame 0). At rest
// every joint frame has the root's orientation, so rest positions give joint-local vectors.
//
// Frames (all joint-local, unit, orthonormal where stated):
// - chest (chest joint): up = chest -> neck at rest (head if no neck); right = left shoulder ->
//   right shoulder made perpendicular to up; forward = up x right. At a pose they turn with the
//   chest joint. Right-side coordinates of limits (limits.h): x = mirror * right, y = up,
//   z = forward, mirror = +1 right side, -1 left side.
// - pelvis (hips joint): the same with up = hips -> chest and right = left hip -> right hip.
// - hands (wrist joint): long axis = rest elbow -> wrist (every shared rig rests with the hand in
//   line with the forearm); side axis = chest forward at rest made perpendicular to it, the thumb
//   side of a palm-down T-pose hand.
// - feet (ankle joint): long axis = ankle -> its first child joint with a non-zero offset (toe),
//   else its End Site.
// - hinges: the elbow's flexion axis in the shoulder joint's frame and the knee's in the hip
//   joint's frame, n with the sign of a x b (a = upper bone, b = lower bone), so that turning
//   the lower bone about n by a positive angle flexes the joint. Measured from the motion: the
//   sin(bend)-weighted mean of a x b over frames bent by 20 degrees or more (every 1 in
//   ceil(frames / 1000) frames), made perpendicular to a. Without such frames (a one-frame clip)
//   the hinge of a rest limb that flexes its lower bone towards the chest's forward (elbow) or
//   backward (knee) direction: a x forward, a x -forward.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "core/types.h"
#include "figure/limits.h"
#include "figure/roles.h"
#include "skeleton/skeleton.h"

namespace mwarp::figure {

enum class Side { kLeft, kRight };
std::string_view SideName(Side s);                                 // "left", "right"
inline int SideIndex(Side s) { return s == Side::kLeft ? 0 : 1; }  // [0] left, [1] right
inline double Mirror(Side s) { return s == Side::kLeft ? -1.0 : 1.0; }

// The frames the hinge estimate reads of a clip of `frames` frames: every step-th from 0, at most
// 1000 of them. An Anatomy given only these frames' values, in this order, as its motion measures
// the same hinges as one given every frame.
std::vector<int> HingeSampleFrames(int frames);

class Anatomy {
 public:
  // `reference_frame` (frame 0) gives the rest translations; `motion` (every frame, Clip::values
  // layout; may be empty) the hinge estimates. Unmapped roles leave the parts that need them
  // absent (Measure marks them so); nothing here throws.
  Anatomy(const skeleton::Skeleton& skeleton, const figure::RoleMap& roles,
          std::span<const double> reference_frame, std::span<const double> motion = {});

  const skeleton::Skeleton& skeleton() const { return *skeleton_; }
  const figure::RoleMap& roles() const { return roles_; }

  // Chest axes in the chest frame and pelvis axes in the hips frame (header comment).
  const Vec3& chest_up() const { return chest_up_; }
  const Vec3& chest_right() const { return chest_right_; }
  const Vec3& chest_forward() const { return chest_forward_; }
  const Vec3& pelvis_up() const { return pelvis_up_; }
  const Vec3& pelvis_right() const { return pelvis_right_; }
  const Vec3& pelvis_forward() const { return pelvis_forward_; }
  // The joint the pelvis frame belongs to: role hips, else the root.
  int hips_joint() const { return hips_; }
  // The head chain's hinge joint: the neck role's joint, or, when that joint sits at the chest's
  // origin at rest (CMU's Neck), the first joint towards the head that does not. -1 if unmapped.
  int neck_joint() const { return neck_; }

  // Chest-frame (pelvis-frame) direction of a limit axis given in right-side coordinates.
  Vec3 ChestDirection(const Vec3& right_side_coords, Side side) const;
  Vec3 PelvisDirection(const Vec3& right_side_coords, Side side) const;
  // The swivel reference r of swivel.h in the chest frame: ChestDirection((1, 0, 1)).
  const Vec3& SwivelReference(Side side) const { return swivel_reference_[Slot(side)]; }

  const Vec3& hand_axis(Side s) const { return hand_axis_[Slot(s)]; }      // wrist frame
  const Vec3& hand_side(Side s) const { return hand_side_[Slot(s)]; }      // wrist frame
  const Vec3& foot_axis(Side s) const { return foot_axis_[Slot(s)]; }      // ankle frame
  const Vec3& elbow_hinge(Side s) const { return elbow_hinge_[Slot(s)]; }  // shoulder frame
  const Vec3& knee_hinge(Side s) const { return knee_hinge_[Slot(s)]; }    // hip frame
  bool elbow_hinge_measured(Side s) const { return elbow_measured_[Slot(s)]; }
  bool knee_hinge_measured(Side s) const { return knee_measured_[Slot(s)]; }
  // The neck hinge's interior angle (chest -> neck -> head) at rest, radians.
  double neck_rest_interior() const { return neck_rest_interior_; }
  // Head frame: head -> end (first child with an offset, else End Site), unit.
  const Vec3& head_end_axis() const { return head_end_axis_; }

  // The groups of LimitAngles, as bits.
  static constexpr unsigned kSpine = 1u << 0, kHead = 1u << 1, kLeftArm = 1u << 2,
                            kRightArm = 1u << 3, kLeftLeg = 1u << 4, kRightLeg = 1u << 5,
                            kAllGroups = (1u << 6) - 1;
  // The groups whose angles a change of joint j's channels can change: those with a joint in j's
  // subtree that does not move rigidly with all of the group's other joints (every angle is
  // relative, so turning the pelvis turns the spine's joints together and changes no angle).
  unsigned GroupsMovedBy(int j) const { return groups_moved_by_[static_cast<std::size_t>(j)]; }
  // The joints whose transforms Measure(groups) reads, with their ancestors, ascending: FK of
  // these alone (skeleton::ComputePose's joint list) is enough for it.
  std::vector<int> JointsMeasured(unsigned groups) const;

  // The limited angles of a pose (limits.h), by FK of `pose` (world transforms of every joint);
  // cone angles against the cone axes of `limits`. Only the groups in `groups` are measured (the
  // others stay absent).
  LimitAngles Measure(const skeleton::Pose& pose, const JointLimits& limits,
                      unsigned groups = kAllGroups) const;

  // The single angles, for the solvers (world transforms in, radians out; conventions of
  // limits.h). `world_R_*` are joint orientations, `p_*` joint origins.
  SpineAngles MeasureSpine(const Mat3& world_R_hips, const Mat3& world_R_chest) const;
  double HumeralTwist(Side side, const Mat3& world_R_chest, const Mat3& world_R_shoulder,
                      const Vec3& p_shoulder, const Vec3& p_elbow) const;
  double ForearmTwist(Side side, const Mat3& world_R_shoulder, const Mat3& world_R_wrist,
                      const Vec3& p_shoulder, const Vec3& p_elbow, const Vec3& p_wrist) const;
  double HipTwist(Side side, const Mat3& world_R_hips, const Mat3& world_R_hip, const Vec3& p_hip,
                  const Vec3& p_knee) const;
  double AnkleDorsiflexion(Side side, const Mat3& world_R_hip, const Mat3& world_R_knee,
                           const Mat3& world_R_ankle) const;
  // The knee hinge in the knee joint's frame at a pose (the ankle's flexion axis).
  Vec3 AnkleAxis(Side side, const Mat3& world_R_hip, const Mat3& world_R_knee) const;
  double NeckBend(const Vec3& p_chest, const Vec3& p_neck, const Vec3& p_head) const;
  // Holds the chest's world orientation within `limits`' spine limits (elliptical swing scaled
  // back along its direction, twist clamped), the pelvis at world_R_hips. True if it had to.
  bool ClampSpine(const JointLimits& limits, const Mat3& world_R_hips, Mat3* world_R_chest) const;
  // The head's swing and twist relative to the chest (limits.h) and the clamp that holds a wanted
  // head orientation within `limits`. True if it had to.
  void HeadSwingTwist(const Mat3& world_R_chest, const Mat3& world_R_head, double* swing,
                      double* twist) const;
  bool ClampHead(const JointLimits& limits, const Mat3& world_R_chest, Mat3* world_R_head) const;
  // One limit held on a pose: the joint whose rotation changes (-1 when the angle's chain is not
  // mapped) and its new world orientation, the smallest turn of that joint alone (its children
  // follow) that brings `angle` (a LimitViolation's name) on `side` back within `widened`.
  struct Correction {
    int joint = -1;
    Mat3 world_R_joint = Mat3::Identity();
  };
  // Twists are read by TwistReading near `near`'s (the original frame's angles), as CheckLimits
  // reads them, so a twist warped past +-180 degrees is held at the end of its range it crossed.
  Correction HoldLimit(const JointLimits& widened, std::string_view angle, int side,
                       const skeleton::Pose& pose, const LimitAngles& near) const;
  // Whether the rig's rest pose is the neutral pose (else the reference frame is: header comment).
  bool anatomical_rest() const { return anatomical_rest_; }

 private:
  // SideIndex(s) as an index into the per-side arrays below.
  static std::size_t Slot(Side s) { return static_cast<std::size_t>(SideIndex(s)); }
  const skeleton::Skeleton* skeleton_;
  figure::RoleMap roles_;
  int hips_ = 0;
  int neck_ = -1;
  Vec3 chest_up_ = Vec3::UnitY(), chest_right_ = Vec3::UnitX(), chest_forward_ = Vec3::UnitZ();
  Vec3 pelvis_up_ = Vec3::UnitY(), pelvis_right_ = Vec3::UnitX(), pelvis_forward_ = Vec3::UnitZ();
  std::array<Vec3, 2> hand_axis_{}, hand_side_{}, foot_axis_{}, elbow_hinge_{}, knee_hinge_{};
  std::array<bool, 2> elbow_measured_{}, knee_measured_{};
  // Chest frame: the swivel reference, and the upper arm's twist zero at it (-up carried onto
  // the reference, HumeralTwist's n0_r).
  std::array<Vec3, 2> swivel_reference_{}, humeral_zero_{};
  std::vector<unsigned> groups_moved_by_;         // per joint
  std::array<std::vector<int>, 6> group_joints_;  // per group bit: the joints Measure reads
  // Replaces the neutral pose's hinges by the motion's where it bends (header comment).
  void MeasureHinges(std::span<const double> motion);
  void MarkGroups();  // groups_moved_by_
  Mat3 ForearmRelative(Side side, const Mat3& world_R_shoulder, const Mat3& world_R_wrist,
                       const Vec3& p_shoulder, const Vec3& p_elbow, const Vec3& p_wrist) const;
  // The neutral pose's relative rotations (identity when it is the rest pose): chest in the
  // hips frame, head in the chest frame, hand in the upper arm's with the bend undone, foot in
  // the shank's.
  bool anatomical_rest_ = true;
  Mat3 spine_neutral_ = Mat3::Identity();
  Mat3 head_neutral_ = Mat3::Identity();
  std::array<Mat3, 2> forearm_neutral_{Mat3::Identity(), Mat3::Identity()};
  std::array<Mat3, 2> ankle_neutral_{Mat3::Identity(), Mat3::Identity()};
  Vec3 head_end_axis_ = Vec3::UnitY();
  double neck_rest_interior_ = kPi;
};

}  // namespace mwarp::figure
