// Analytic 12-DOF arm IK (chest 3, collar 2, shoulder 3, elbow 1, wrist 3), after section 4 of
// the paper, made to work on any BVH skeleton. No iteration, no numerical optimisation.
//
// Geometry is done in world space on the pose of the frame being edited (bone vectors are
// measured from that pose, so joints between mapped roles, such as MakeHuman's shoulder01 or
// extra spine joints, stay as captured and simply ride along). Each changed joint's new local
// rotation goes back into its own channel order with the Euler branch and 360-degree wraps
// nearest to the frame's original values: the contract of Skeleton::SetLocalRotation, computed by
// a closed-form equivalent (euler_fast.h, tested equal) because it is most of a solve's cost.
// Joints the solve does not change keep their channel values bit for bit.
//
// Steps (one solve):
//  1. R = |goal - shoulder|. If R > Lmax = LU + LL, or R < Rmin (the elbow would have to close
//     below its interior-angle limit), adjust: (a) swing the collar (2 DOF, no roll: the least
//     rotation of the clavicle) just far enough that the shoulder is at Lmax (Rmin) from the goal,
//     within the collar's cone; (b) if that is not enough, turn the chest about its joint: in the
//     plane (chest, shoulder, goal) intersect the circle around the chest through the shoulder
//     with the circle of radius Lmax (Rmin) around the goal, take the intersection nearer the
//     shoulder, and turn the chest by the least rotation carrying the shoulder there. No
//     intersection: `unreachable`, the arm points straight at the goal from the nearest shoulder.
//     As in the paper ("restart the whole process"), (a)-(b) are repeated from the moved chest,
//     at most eight times, until the goal is in reach.
//  2. Elbow interior angle from the law of cosines.
//  3. Elbow on its circle at swivel phi (swivel.h: phi = 0 lowest point w.r.t. the chest's up
//     axis, positive lifts the elbow outwards, mirrored for the left arm). phi comes from the
//     goal's elbow position when given, else from the hand roll beta through Table 1, either
//     absolute (kTable) or relative to the captured elbow (kRelative, default):
//         phi = phi_captured + TablePhi(beta_new) - TablePhi(beta_captured).
//  4. Shoulder: the unique rotation putting elbow and wrist in place (the paper's "two Euler
//     solutions" are two Euler triples of this one rotation; SetLocalRotation keeps the one nearest
//     to the captured angles). The elbow's 1-DOF bend is applied about its hinge axis on top of the
//     captured elbow rotation (two_bone.h), so the forearm's captured twist survives.
//  5. Wrist: the rotation that gives the hand the goal orientation exactly (captured world
//     orientation when the goal has none).
//  6. If the shoulder leaves its cone, turn the chest (within its limits) by the rotation that
//     brings the cone back around the arm, and redo 2-5. If the chest would break its limits
//     doing so, it is clamped and the result is `unreachable` (best-effort pose, errors reported).
//
// Anatomical chest frame (measured once per skeleton from the rest pose, i.e. all rotation
// channels zero, with the reference frame's translations): up = chest -> neck (head if no neck),
// right = left shoulder -> right shoulder made perpendicular to up, forward = up x right. These
// are chest-local vectors; at a frame they turn with the chest. Hand axes (wrist-local): long
// axis h = the rest direction elbow -> wrist (every rig in ../shared/mocap rests with the hand in
// line with the forearm), side axis s = chest forward at rest made perpendicular to h (the thumb
// side of a T-pose hand with palm down).
//
// Joint limits (data/joint_limits.json, JointLimits below) use that anatomical frame, so they
// mean the same on every skeleton whatever its rest pose or local axes (Bandai rests with every
// bone along its parent's +X; a rest-pose-relative cone would put its arms along the spine).
// Captured poses beyond a limit are not pulled back: each limit is widened to include the
// captured value at the frame being solved, so an edit never makes a joint worse than the capture
// and solving the captured goal changes nothing. Every solve checks every limit and lists the
// joints it had to hold at a limit in ArmResult::clamped.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "ik/two_bone.h"
#include "roles/roles.h"
#include "skeleton/skeleton.h"

namespace mwarp::ik {

enum class Side { kLeft, kRight };
std::string_view SideName(Side s);  // "left", "right"

enum class SwivelMode {
  kRelative,  // phi_captured + TablePhi(beta_new) - TablePhi(beta_captured) (default)
  kTable,     // TablePhi(beta_new), the paper's absolute table
};
std::string_view SwivelModeName(SwivelMode m);  // "relative", "table"

// Limits of one ball joint. Directions are in the chest's anatomical frame in right-arm
// coordinates: x = lateral (outwards: towards the body's right for the right arm; x is negated
// for the left arm), y = up, z = forward.
struct ConeLimit {
  Vec3 axis = Vec3::UnitX();  // cone axis, unit (normalised on reading)
  double swing_max = kPi;     // half-angle of the cone, radians, in [0, pi]
};

struct JointLimits {
  // Chest, relative to its parent at the rest pose (every rig's spine is straight at rest):
  // swing = angle by which the chest's up axis leaves its rest direction in the parent frame,
  // twist = rotation about the chest's up axis (swing-twist decomposition of the chest's local
  // rotation). Radians.
  double chest_swing_max = 30.0 * kDegToRad;
  double chest_twist_min = -30.0 * kDegToRad;
  double chest_twist_max = 30.0 * kDegToRad;
  // Collar: direction collar -> shoulder (the clavicle) in the chest's anatomical frame.
  ConeLimit collar{Vec3(1, 0, 0), 30.0 * kDegToRad};
  // Shoulder: direction shoulder -> elbow (the humerus) in the chest's anatomical frame.
  ConeLimit shoulder{Vec3(1, 0, 1).normalized(), 130.0 * kDegToRad};
  // Elbow interior angle between upper and lower arm, radians: 180 deg = straight.
  double elbow_interior_min = 30.25 * kDegToRad;
  // Wrist: angle between the hand's long axis and the forearm (elbow -> wrist), radians.
  double wrist_swing_max = 75.0 * kDegToRad;

  // Leg and head chains (issue 5). The pelvis frame is the hips joint's anatomical frame,
  // measured like the chest's from the rest pose: up = hips -> chest, right = left hip -> right
  // hip made perpendicular to up, forward = up x right; directions in right-leg coordinates
  // (x lateral, negated for the left leg; y up; z forward).
  // Hip: direction hip -> knee (the femur) in the pelvis frame within `hip.swing_max` of
  // `hip.axis`; twist = rotation of the hip joint relative to the hips joint (both frames
  // coincide at rest) about the femur's rest direction, in [hip_twist_min, hip_twist_max].
  ConeLimit hip{Vec3(0, -1, 1).normalized(), 80.0 * kDegToRad};
  double hip_twist_min = -45.0 * kDegToRad;
  double hip_twist_max = 45.0 * kDegToRad;
  // Knee interior angle between thigh and shank, radians: 180 deg = straight.
  double knee_interior_min = 45.0 * kDegToRad;
  // Ankle: angle between the foot's long axis (ankle -> toe, or the ankle's End Site) and the
  // shank (knee -> ankle), radians, in [ankle_min, ankle_max]; about 100 deg standing.
  double ankle_min = 60.0 * kDegToRad;
  double ankle_max = 160.0 * kDegToRad;
  // Neck interior angle between chest -> neck and neck -> head reversed (180 deg = straight).
  double neck_interior_min = 135.0 * kDegToRad;
  // Head orientation relative to the chest (both frames coincide at rest): swing of the chest's
  // up axis, and twist about it. Radians.
  double head_swing_max = 60.0 * kDegToRad;
  double head_twist_min = -80.0 * kDegToRad;
  double head_twist_max = 80.0 * kDegToRad;

  // Empty string when valid, else the first broken rule: 1. all numbers finite; 2. swing maxima
  // in [0, 180] deg; 3. twist_min <= 0 <= twist_max, both within [-180, 180] deg; 4. cone axes
  // non-zero; 5. elbow_interior_min in [0, 180) deg; 6. knee and neck interior minima in
  // [0, 180) deg; 7. 0 <= ankle_min <= ankle_max <= 180 deg.
  std::string Validate() const;
};

// The built-in limits: the same numbers as data/joint_limits.json (a test checks they agree).
JointLimits DefaultJointLimits();
// Parses the text of a limits file read from `source` (format: data/joint_limits.json; unknown
// keys are errors; the caller reads the file). Throws InputError(source, line, col, msg) for
// broken JSON, InputError(source, 0, 0, "<json path>: ...") for missing or mistyped values (the
// wording of json/json.h) and InputError(source, 0, 0, "limits: <rule>") when Validate() fails.
JointLimits ParseJointLimits(std::string_view text, const std::string& source);

struct ArmGoal {
  // Wrist target. World frame, file units. No default.
  Vec3 p_world_wrist = Vec3::Zero();
  // Hand (wrist joint) world orientation world_R_wrist, unit quaternion. nullopt: keep the
  // captured world orientation of the hand.
  std::optional<Quat> world_R_wrist;
  // Elbow position to swivel towards (world, file units): phi is taken from its projection on
  // the elbow circle. nullopt: phi from `swivel`. Ignored (falls back to `swivel`) if it lies on
  // the shoulder-wrist axis.
  std::optional<Vec3> p_world_elbow;
  SwivelMode swivel = SwivelMode::kRelative;
  // Keep the chest as it is in the frame (no reach adjustment, no step-6 turn): set when another
  // chain solved at the same frame has placed the chest and must stay met. Collar still adjusts.
  bool hold_chest = false;
};

enum class ArmStatus {
  kReached,            // goal met, collar and chest as captured
  kReachedWithCollar,  // goal met after the collar adjustment
  kReachedWithChest,   // goal met after turning the chest (reach adjustment or step 6)
  kLimited,  // in reach, but a joint held at a limit leaves a position or (goal) orientation error
  kUnreachable,  // out of reach even with collar and chest (or chest limits): best effort
  kDegenerate,   // the chain cannot be solved: zero-length upper or lower arm
};
std::string_view StatusName(ArmStatus s);  // "reached", "reached_with_collar", ...

// Goal met means: position error <= 1e-6 * (LU + LL) and orientation error <= 1e-4 degrees.
struct ArmResult {
  ArmStatus status = ArmStatus::kDegenerate;
  Vec3 p_world_wrist = Vec3::Zero();   // achieved wrist position, world, file units
  double position_error = 0.0;         // |achieved - goal|, file units
  double orientation_error_deg = 0.0;  // angle between achieved and wanted hand orientation
  std::vector<roles::Role> clamped;    // joints held at a limit, chain order, no repeats
  double phi_deg = 0.0;                // swivel used, degrees (swivel.h convention)
  double beta_deg = 0.0;               // hand roll of the achieved hand, degrees, [0, 360)
  bool elbow_from_goal = false;        // phi came from ArmGoal::p_world_elbow
  bool collar_moved = false;
  bool chest_moved = false;
  double arm_length = 0.0;  // LU + LL at this frame, file units
  // The whole frame with the new channel values (degrees / file units, Clip layout). Only
  // chest, collar, shoulder, elbow and wrist rotation channels can differ from the input.
  std::vector<double> frame;
};

// The captured chain at one frame (what Solve needs from FK). Index k: 0 chest, 1 collar,
// 2 shoulder, 3 elbow, 4 wrist.
struct ArmFrame {
  std::vector<double> values;  // the frame's channel values, copied
  Mat3 world_R_chest_parent;   // world orientation of the chest's parent (identity: root)
  Vec3 p_world_chest;          // chest origin, world
  Mat3 parent_R_joint[5];      // captured local rotation of each chain joint
  Mat3 prev_R_parent[5];       // k >= 1: chain joint k-1 frame <- parent of joint k frame
  Vec3 prev_p_joint[5];        // k >= 1: joint k origin in chain joint k-1 frame
  // Captured world pose of the chain (FK of the above).
  Mat3 world_R_joint[5];
  Vec3 p_world_joint[5];
  // Captured measures, radians (conventions of swivel.h and JointLimits): hand roll beta, swivel
  // phi (TablePhi(beta) when the captured arm is straight), elbow interior angle, the cone angles
  // of clavicle, humerus and hand, and the chest's rest-relative swing and twist. Solve widens
  // each limit to include these (ik.h header comment).
  double beta = 0, phi = 0, elbow_interior = 0;
  double collar_swing = 0, shoulder_swing = 0, wrist_swing = 0;
  double chest_swing = 0, chest_twist = 0;
};

class ArmSolver {
 public:
  // Throws InputError("", 0, 0, msg) if a chain role is unmapped, the chain is not a descendant
  // chain chest > collar > shoulder > elbow > wrist, a chain joint lacks three distinct rotation
  // channels, or `limits` fails Validate(). `reference_frame` (usually frame 0) gives the
  // translations of the rest pose used for the anatomical frame.
  ArmSolver(const skeleton::Skeleton& skeleton, const roles::RoleMap& roles, Side side,
            const JointLimits& limits, std::span<const double> reference_frame);

  // FK of the chain at `frame` (values in the Clip layout).
  void Prepare(std::span<const double> frame, ArmFrame* out) const;
  // Solves one goal on a prepared frame. `out` is overwritten; reusing it avoids allocation.
  void Solve(const ArmFrame& frame, const ArmGoal& goal, ArmResult* out) const;
  // Prepare + Solve.
  ArmResult Solve(std::span<const double> frame, const ArmGoal& goal) const;

  Side side() const { return side_; }
  const JointLimits& limits() const { return limits_; }
  // Chain joint indices: chest, collar, shoulder, elbow, wrist.
  const std::array<int, 5>& chain() const { return chain_; }
  // Anatomical chest axes in the chest frame (unit, orthonormal) and hand axes in the wrist frame.
  const Vec3& chest_up() const { return chest_up_; }
  const Vec3& chest_right() const { return chest_right_; }
  const Vec3& chest_forward() const { return chest_forward_; }
  const Vec3& hand_axis() const { return hand_axis_; }
  const Vec3& hand_side() const { return hand_side_; }
  // Hand roll beta (radians) of a hand with world orientation world_R_wrist, for a chest with
  // world orientation world_R_chest.
  double HandRollOf(const Mat3& world_R_wrist, const Mat3& world_R_chest) const;
  // Chest-frame direction of a limit axis given in right-arm coordinates, for this side.
  Vec3 AnatomicalToChest(const Vec3& right_arm_coords) const;

 private:
  const skeleton::Skeleton* skeleton_;
  Side side_;
  double mirror_;  // +1 right, -1 left
  JointLimits limits_;
  std::array<int, 5> chain_{};
  std::array<roles::Role, 5> chain_roles_{};
  Vec3 chest_up_, chest_right_, chest_forward_;
  Vec3 hand_axis_, hand_side_;
  Vec3 collar_axis_c_, shoulder_axis_c_;  // limit cone axes in the chest frame, this side
};

// ---------------------------------------------------------------------------------------------
// Leg (hip 3, knee 1, ankle 3) and head (chest 3, neck 1, head 3) chains, issue 5. Both are the
// two-bone core (two_bone.h) with the conventions of the arm above: world-space geometry on the
// frame's pose, the hinge bend applied on top of the captured middle rotation, nearest-branch
// Euler write-back, limits widened to include the captured value, untouched channels bit for bit.
//
// Leg steps: (1) R = |goal - hip|; outside [d_min, LL + LU] (d_min from the knee limit) the leg
// cannot reach: the caller may move the root (SolveRootAdjustment below) and solve again; the
// solver itself points the leg at the goal (`unreachable`). (2) Knee bend from the law of
// cosines. (3) Knee swivel as captured: the pole is the captured knee's direction from the
// hip -> ankle axis (the pelvis forward axis for a straight captured leg), so the knee keeps
// pointing where it pointed. (4) Hip: the rotation putting knee and ankle in place. (5) Ankle:
// the foot's world orientation is the goal's, else the captured one (a planted foot stays flat).
//
// Head steps, after the paper's section 4.8: the head's end E (End Site or first child of the
// head joint), head H, neck N and chest C lie in one plane. H is the goal; E follows from H and
// the wanted head orientation (goal, else captured world orientation: the gaze survives the
// move); N is on the circle of the known lengths |CN|, |NH| at the place in the plane (E, H, C),
// on the same side as captured. Generalisation: a captured neck slightly off that plane keeps its
// captured angle from the plane (the paper's plane is the case angle = 0), so solving the
// captured goal changes nothing. The chest turns to carry the neck there, the neck bends about
// its hinge, the head turns for the orientation.
// ---------------------------------------------------------------------------------------------

enum class ChainStatus {
  kReached,      // goal met
  kLimited,      // in reach, but a joint held at a limit leaves a position/orientation error
  kUnreachable,  // goal outside the chain's reach: best effort (chain pointed at the goal)
  kDegenerate,   // zero-length bone: the chain cannot be solved
};
std::string_view StatusName(ChainStatus s);  // "reached", "limited", "unreachable", "degenerate"

struct LegGoal {
  // Ankle target. World frame, file units. No default.
  Vec3 p_world_ankle = Vec3::Zero();
  // Foot (ankle joint) world orientation world_R_ankle, unit quaternion. nullopt: captured.
  std::optional<Quat> world_R_ankle;
};

// Goal met: position error <= 1e-6 * (LU + LL), orientation error <= 1e-4 degrees.
struct LegResult {
  ChainStatus status = ChainStatus::kDegenerate;
  Vec3 p_world_ankle = Vec3::Zero();   // achieved ankle, world, file units
  double position_error = 0.0;         // file units
  double orientation_error_deg = 0.0;  // achieved vs wanted foot orientation, degrees
  std::vector<roles::Role> clamped;    // joints held at a limit, role order, no repeats
  double leg_length = 0.0;             // LU + LL, file units
  double knee_interior_deg = 0.0;      // achieved knee interior angle, degrees (180 straight)
  // The whole frame with the new channel values (Clip layout); only hip, knee and ankle
  // rotation channels can differ from the input.
  std::vector<double> frame;
};

// The captured leg at one frame. Index k: 0 hip, 1 knee, 2 ankle.
struct LegFrame {
  std::vector<double> values;  // the frame's channel values, copied
  Mat3 world_R_hip_parent;     // world orientation of the hip's parent
  Mat3 world_R_hips;           // world orientation of the hips (pelvis) joint
  Mat3 parent_R_joint[3];      // captured local rotations
  Mat3 prev_R_parent[3];       // k >= 1: joint k-1 frame <- parent of joint k frame
  Vec3 prev_p_joint[3];        // k >= 1: joint k origin in joint k-1 frame
  Mat3 world_R_joint[3];       // captured world pose
  Vec3 p_world_joint[3];
  // Captured measures (radians): knee interior angle, femur cone angle, hip twist, foot-shank
  // angle. Solve widens each limit to include them.
  double knee_interior = 0, hip_swing = 0, hip_twist = 0, ankle_angle = 0;
};

class LegSolver {
 public:
  // Throws InputError("", 0, 0, msg) if hip, knee or ankle is unmapped, they are not a descendant
  // chain, one lacks three distinct rotation channels, or `limits` fails Validate(). The hips
  // role gives the pelvis frame (the hip's parent when unmapped).
  LegSolver(const skeleton::Skeleton& skeleton, const roles::RoleMap& roles, Side side,
            const JointLimits& limits, std::span<const double> reference_frame);

  void Prepare(std::span<const double> frame, LegFrame* out) const;
  void Solve(const LegFrame& frame, const LegGoal& goal, LegResult* out) const;
  LegResult Solve(std::span<const double> frame, const LegGoal& goal) const;
  // Reach of the prepared leg: hip position (world) and the goal distances [d_min, d_max] from
  // it that the leg can meet (d_min from the knee limit widened by the captured knee).
  void Reach(const LegFrame& frame, Vec3* p_world_hip, double* d_min, double* d_max) const;

  Side side() const { return side_; }
  const JointLimits& limits() const { return limits_; }
  const std::array<int, 3>& chain() const { return chain_; }  // hip, knee, ankle
  int hips_joint() const { return hips_; }
  // Pelvis anatomical axes in the hips frame; femur rest direction in the hip frame; foot long
  // axis in the ankle frame. Unit.
  const Vec3& pelvis_up() const { return up_; }
  const Vec3& pelvis_forward() const { return forward_; }
  const Vec3& femur_axis() const { return femur_axis_; }
  const Vec3& foot_axis() const { return foot_axis_; }
  // Hips-frame direction of a limit axis in right-leg coordinates, for this side.
  Vec3 AnatomicalToPelvis(const Vec3& right_leg_coords) const;
  // Hip twist (radians) of a hip local rotation relative to the hips joint (rel = hips^T * hip).
  double HipTwistOf(const Mat3& hips_R_hip) const;

 private:
  const skeleton::Skeleton* skeleton_;
  Side side_;
  double mirror_;
  JointLimits limits_;
  std::array<int, 3> chain_{};
  std::array<roles::Role, 3> chain_roles_{};
  int hips_ = -1;
  Vec3 up_, right_, forward_;
  Vec3 femur_axis_, foot_axis_;
  Vec3 hip_axis_p_;  // hip cone axis in the hips frame, this side
};

struct HeadGoal {
  // Head joint target. World frame, file units. No default.
  Vec3 p_world_head = Vec3::Zero();
  // Head world orientation world_R_head, unit quaternion. nullopt: captured (the gaze survives).
  std::optional<Quat> world_R_head;
};

// Goal met: position error <= 1e-6 * (|CN| + |NH|), orientation error <= 1e-4 degrees.
struct HeadResult {
  ChainStatus status = ChainStatus::kDegenerate;
  Vec3 p_world_head = Vec3::Zero();  // achieved head, world, file units
  double position_error = 0.0;
  double orientation_error_deg = 0.0;
  std::vector<roles::Role> clamped;
  double chain_length = 0.0;  // |CN| + |NH|, file units
  bool chest_moved = false;   // the chest's channels changed
  // Whole frame, new values; only chest, neck and head rotation channels can differ.
  std::vector<double> frame;
};

// The captured head chain at one frame. Index k: 0 chest, 1 neck, 2 head.
struct HeadFrame {
  std::vector<double> values;
  Mat3 world_R_chest_parent;
  Mat3 parent_R_joint[3];
  Mat3 prev_R_parent[3];
  Vec3 prev_p_joint[3];
  Mat3 world_R_joint[3];
  Vec3 p_world_joint[3];
  // Captured measures (radians): neck interior, chest swing/twist (as for the arm), head
  // swing/twist relative to the chest, and the captured neck's angle from the (E, H, C) plane
  // about the C -> H axis (0 when the neck lies in the plane on the head end's side).
  double neck_interior = 0, chest_swing = 0, chest_twist = 0, head_swing = 0, head_twist = 0;
  double plane_angle = 0;
};

class HeadSolver {
 public:
  // Throws InputError as LegSolver for chest, neck, head.
  HeadSolver(const skeleton::Skeleton& skeleton, const roles::RoleMap& roles,
             const JointLimits& limits, std::span<const double> reference_frame);

  void Prepare(std::span<const double> frame, HeadFrame* out) const;
  void Solve(const HeadFrame& frame, const HeadGoal& goal, HeadResult* out) const;
  HeadResult Solve(std::span<const double> frame, const HeadGoal& goal) const;

  const JointLimits& limits() const { return limits_; }
  // Chest, neck, head joints. The neck is the neck role's joint, or, when that joint sits at the
  // chest's origin at rest (CMU's Neck), the first joint towards the head that does not.
  const std::array<int, 3>& chain() const { return chain_; }
  const Vec3& chest_up() const { return up_; }             // chest frame, unit
  const Vec3& head_end_axis() const { return end_axis_; }  // head frame: head -> end, unit

 private:
  const skeleton::Skeleton* skeleton_;
  JointLimits limits_;
  std::array<int, 3> chain_{};
  Vec3 up_;
  Vec3 end_axis_;
};

// Smallest root (hips) move that brings every leg goal of a frame into reach.
struct LegReach {
  Vec3 p_world_hip = Vec3::Zero();   // hip joint, world, before the move
  Vec3 p_world_goal = Vec3::Zero();  // ankle goal, world
  double d_min = 0.0, d_max = 0.0;   // reachable goal distances from the hip (LegSolver::Reach)
};
struct RootAdjustment {
  bool needed = false;    // some goal was out of reach
  bool feasible = false;  // after the move every goal is in reach (within 1e-12 relative)
  // New world hip positions: p' = pivot + world_R_turn * (p - pivot) + translation.
  Vec3 translation = Vec3::Zero();
  Mat3 world_R_turn = Mat3::Identity();
  Vec3 pivot = Vec3::Zero();  // the hips joint, world
};
// Translation first: of the candidates (radial projections onto each goal's reach shell, and the
// points of pairwise shell intersections nearest to no move), the shortest one that puts every
// hip within reach. When no translation can (the goals are farther apart, or closer, than the
// hips allow), the pelvis turns about `pivot` by the least rotation aligning the hip -> hip
// direction with the goal -> goal direction, and translation is tried again. Output finite.
RootAdjustment SolveRootAdjustment(std::span<const LegReach> legs, const Vec3& pivot);
// Writes an adjustment into the `hips` joint's position and rotation channels of `frame`
// (nearest Euler branch to `reference`). Returns false (frame unchanged) if the joint lacks
// position channels for a non-zero translation or rotation channels for a non-identity turn.
bool ApplyRootAdjustment(const skeleton::Skeleton& skeleton, int hips,
                         const RootAdjustment& adjustment, std::span<const double> reference,
                         std::span<double> frame);

}  // namespace mwarp::ik
