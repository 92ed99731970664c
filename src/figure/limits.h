// Joint limits: what each limited angle is, how it is measured on any skeleton, and the limits
// of an average adult (data/joint_limits.json, format version 2). Pure data and math, no I/O.
//
// Every angle is measured in the anatomical frames of figure/anatomy.h (chest, pelvis, the rig's
// own elbow and knee hinges), never in a joint's local axes, so that a limit means the same on
// every rig whatever its rest pose or bone axes. Each definition below gives its axes, its zero
// pose and its sign; the figures are for the right side, the left side is the mirror image (same
// numbers). Radians in memory, degrees in the file.
//
//  spine        the chest's rotation relative to the pelvis (hips joint): Q = hips_R^T * chest_R,
//               the identity at the rest pose (every rotation zero). Swing-twist about the chest's
//               up axis: the swing's rotation vector v (angle x unit axis, perpendicular to up)
//               splits into flexion = v . (-right) (forward bend +, backward bend -) and lateral =
//               v . forward (bend towards the right +). Allowed: (flexion / F)^2 + (lateral / L)^2
//               <= 1 with F = flexion_max forwards, extension_max backwards, L = lateral_max; twist
//               about up in [-twist_max, twist_max]. The whole thoracolumbar spine: joints between
//               pelvis and chest count, the solvers turn only the chest joint.
//                      up                          flexion: the chest's up tilts forwards
//                      |  / chest up                lateral: sideways; twist: about up
//                      | /
//               pelvis +---- forward
//  collar       angle between the clavicle (collar -> shoulder) and the cone axis (chest frame).
//  shoulder     angle between the humerus (shoulder -> elbow) and the cone axis (chest frame).
//  humeral twist  rotation of the upper arm about its own axis d (shoulder -> elbow), read from
//               the elbow's hinge axis n (anatomy.h): n0 = the chest's right axis for an arm
//               hanging at the side, carried by least rotations to d via the swivel reference r
//               (swivel.h), then twist = signed angle from n0 to n about d. 0 = the hinge of a
//               hanging arm points to the right (elbow flexes forwards, palm towards the thigh);
//               + = external (lateral) rotation, the forearm of a flexed elbow turns outwards.
//  elbow        interior angle between upper and lower arm, 180 = straight.
//  forearm twist  pronation / supination: the hand's rotation relative to the upper arm after the
//               elbow's bend about its hinge is undone, twist about the upper arm's axis; 0 at the
//               rest pose (a T-pose hand, palm down, is mid-way between pronation and supination);
//               + = supination (the thumb turns up and out), - = pronation.
//  wrist        angle between the hand's long axis and the forearm (elbow -> wrist).
//  hip          angle between the femur (hip -> knee) and the cone axis (pelvis frame).
//  hip twist    rotation of the thigh about the femur f, read from the knee's hinge axis n: n0 =
//               the pelvis's left axis (-right) for a femur pointing straight down, carried by the
//               least rotation to f; twist = signed angle from n0 to n about f. 0 = kneecap
//               forwards; + = external rotation (kneecap turns outwards).
//  knee         interior angle between thigh and shank, 180 = straight.
//  ankle        dorsiflexion: the foot's rotation relative to the shank about the knee's hinge
//               axis (the ankle's flexion axis is parallel to the knee's); 0 = the standing foot
//               of the rest pose (rigs that rest with a toe joint in line with the shank, such as
//               Bandai Namco's, rest with a pointed foot: their zero is that foot turned 90 degrees
//               up); + = dorsiflexion (toes towards the shin), - = plantar flexion.
//  neck         bend of the neck hinge from its rest angle: rest interior angle (chest -> neck ->
//               head) - interior angle, 0 at rest.
//  head         the head's rotation relative to the chest (identity at rest): swing of the chest's
//               up axis, twist about it (+ = turn to the left, seen from above, for a Y-up clip).
//
// Widening: a captured pose beyond a limit is not pulled back. Each limit is widened to include
// the captured value of the frame being solved (WidenedLimits), so an edit never makes a joint
// worse than the capture and solving the captured goal changes nothing; the same rule holds for
// every written frame (CheckLimits: original frame f widens the limits of edited frame f).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace mwarp::figure {

// A limit counts as broken only beyond this many radians (rounding of the solve itself).
inline constexpr double kLimitSlack = 1e-9;

// A cone: a direction within `swing_max` of `axis`. Axes are directions in the chest's (or the
// pelvis's) anatomical frame in right-side coordinates: x = lateral (outwards; negated for the left
// side), y = up, z = forward.
struct ConeLimit {
  Vec3 axis = Vec3::UnitX();  // unit (normalised on reading)
  double swing_max = kPi;     // radians, [0, pi]
};

struct JointLimits {
  // Spine (chest relative to pelvis), radians.
  double spine_flexion_max = 80.0 * kDegToRad;
  double spine_extension_max = 60.0 * kDegToRad;
  double spine_lateral_max = 40.0 * kDegToRad;
  double spine_twist_max = 45.0 * kDegToRad;
  ConeLimit collar{Vec3(1, 0, 0), 30.0 * kDegToRad};
  ConeLimit shoulder{Vec3(1, 0, 1).normalized(), 130.0 * kDegToRad};
  double humeral_twist_min = -105.0 * kDegToRad;  // internal rotation
  double humeral_twist_max = 120.0 * kDegToRad;   // external rotation
  double elbow_interior_min = 30.25 * kDegToRad;
  double forearm_twist_min = -120.0 * kDegToRad;  // pronation
  double forearm_twist_max = 115.0 * kDegToRad;   // supination
  double wrist_swing_max = 75.0 * kDegToRad;
  ConeLimit hip{Vec3(0, -1, 1).normalized(), 95.0 * kDegToRad};
  double hip_twist_min = -50.0 * kDegToRad;
  double hip_twist_max = 60.0 * kDegToRad;
  double knee_interior_min = 20.0 * kDegToRad;
  double ankle_dorsiflexion_max = 55.0 * kDegToRad;
  double ankle_plantarflexion_max = 75.0 * kDegToRad;
  double neck_bend_max = 45.0 * kDegToRad;
  double head_swing_max = 60.0 * kDegToRad;
  double head_twist_min = -80.0 * kDegToRad;
  double head_twist_max = 80.0 * kDegToRad;

  // Empty string when valid, else the first broken rule: 1. all numbers finite; 2. every maximum
  // and swing in [0, 180] deg; 3. twist_min <= 0 <= twist_max, both within [-180, 180] deg;
  // 4. cone axes non-zero; 5. interior minima in [0, 180) deg.
  std::string Validate() const;
};

// The built-in limits: the same numbers as data/joint_limits.json (a test checks they agree).
JointLimits DefaultJointLimits();
// Parses the text of a limits file read from `source` (format: data/joint_limits.json,
// "version": 2; every section and key optional, an absent one keeps its built-in value; unknown
// keys are errors; the caller reads the file). Throws InputError(source, line, col, msg) for
// broken JSON, InputError(source, 0, 0, "<json path>: ...") for missing or mistyped values (the
// wording of json/json.h), and InputError(source, 0, 0, "limits: <rule>") when Validate() fails.
JointLimits ParseJointLimits(std::string_view text, const std::string& source);

// The limited angles of one pose (anatomy.h measures them). Radians. A chain whose roles are not
// mapped is marked absent and never checked.
struct ArmAngles {
  bool present = false;
  double collar_swing = 0, shoulder_swing = 0, humeral_twist = 0, elbow_interior = kPi;
  double forearm_twist = 0, wrist_swing = 0;
};
struct LegAngles {
  bool present = false;
  double hip_swing = 0, hip_twist = 0, knee_interior = kPi, ankle_dorsiflexion = 0;
};
struct SpineAngles {
  bool present = false;
  double flexion = 0, lateral = 0, twist = 0;  // see "spine" above
};
struct HeadAngles {
  bool present = false;
  double neck_bend = 0, head_swing = 0, head_twist = 0;
};
struct LimitAngles {
  SpineAngles spine;
  HeadAngles head;
  ArmAngles arm[2];  // [0] left, [1] right
  LegAngles leg[2];
};

// Share of the spine's elliptical swing limit used: sqrt((flexion / F)^2 + (lateral / L)^2),
// 1 on the boundary. F, L from `limits` (flexion_max or extension_max by the sign of flexion).
double SpineSwingRatio(const JointLimits& limits, double flexion, double lateral);

// The limits widened to include a captured pose's angles (header comment): spine, neck and head,
// and the arm and leg of side `side` (0 left, 1 right; -1: neither). The spine's swing ellipse is
// scaled by the captured ratio when that exceeds 1.
JointLimits WidenedLimits(const JointLimits& limits, const LimitAngles& captured, int side);

// One limit broken in an edited frame: which angle, on which side, by how much beyond the limit
// widened by the original frame.
struct LimitViolation {
  std::string_view angle;  // "spine_swing", "spine_twist", "collar", "shoulder", "humeral_twist",
                           // "elbow", "forearm_twist", "wrist", "hip", "hip_twist", "knee",
                           // "ankle", "neck", "head_swing", "head_twist"
  int side = -1;           // 0 left, 1 right, -1 for spine, neck and head
  double excess = 0.0;     // radians beyond the widened limit, > tolerance
};
// A twist read on the turn nearest `near`: t itself unless they lie more than a half turn apart
// (a twist carried past +-180 degrees from `near` keeps going, it does not jump to the other end of
// its range).
double TwistNear(double t, double near);
// Twist t as read when it lies in [lo, hi], else TwistNear(t, near): a twist warped past +-180
// degrees from `near` is beyond the end of the range it crossed, not the opposite one.
double TwistReading(double t, double near, double lo, double hi);

// Every angle of `edited` outside the limits widened by `original` by more than `tolerance`
// radians (both measured on the same skeleton). Twists are read by TwistReading near the
// original's (as read within the widened range plus `tolerance`). Empty when all hold.
std::vector<LimitViolation> CheckLimits(const JointLimits& limits, const LimitAngles& original,
                                        const LimitAngles& edited, double tolerance);

}  // namespace mwarp::figure
