// Constraint files, version 1: parse, validate, and check against a clip.
//
//   { "version": 1,
//     "skeleton": { "roles": { "right_wrist": "RightHand" } },      optional role overrides
//     "defaults": { "k": 20 },                                        optional
//     "constraints": [
//       { "frame": 120, "effector": "right_hand", "position": [x, y, z], "k": 30,
//         "orientation": { "quaternion": [w, x, y, z] } | { "euler_deg": [a, b, c], "order": "ZXY"
//         }, "elbow": [x, y, z] } ] }
//
// - frame: 0-based integer. effector: a name of the effector table below (Effectors()):
//   left_hand | right_hand (wrist joint), left_foot | right_foot (ankle joint), head (head joint),
//   root (every joint moves by one vector).
// - Exactly one of position (absolute world position, file units) and offset (added to the
//   effector's world position at that frame once the frame's root constraints moved the body);
//   or neither, with an orientation: an orientation-only goal keeps the position (offset 0).
// - orientation: the effector joint's world orientation (world_R_joint). A quaternion is [w, x, y,
//   z], non-zero, normalised on reading; euler_deg uses the BVH convention of core/euler.h
//   (intrinsic, listed order, degrees). Only on effectors that accept it (all but root).
// - elbow: world position the elbow should swivel towards; only on effectors that accept it
//   (the hands).
// - k: influence radius in frames, integer >= 0; default: the command line's (ApplyDefaultK),
//   else defaults.k, else 20.
// - Every number in position, offset, elbow, quaternion and euler_deg is finite and of magnitude
//   at most 1e12 (beyond it squared lengths overflow a double).
// Unknown keys and duplicate keys are errors. JSON comments and trailing commas are rejected with
// line:column (json/json.h). Every other error names the JSON path, e.g. "constraints[3].position:
// expected 3 numbers, found 2"; in each object the checks run in the schema reader's order
// (json/json.h): unknown keys, then each key in the order listed above, then rules between keys.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "roles/roles.h"

namespace mwarp::constraints {

enum class Effector { kLeftHand, kRightHand, kLeftFoot, kRightFoot, kHead, kRoot };

// Which solver runs a constraint on an effector (edit.h dispatches on it).
enum class Chain {
  kArm,   // ik/arm.h: chest, collar, shoulder, elbow, wrist
  kLeg,   // ik/leg.h: hip, knee, ankle
  kHead,  // ik/head.h: chest, neck, head
  kRoot,  // no chain: the root joint's position channels
};

// One row of the effector table: everything the tree knows about an effector. The reader, the
// clip checks, edit's dispatch, the command line's help and the README's list derive from it
// (tests/constraints checks the README against it).
struct EffectorInfo {
  Effector effector;
  std::string_view name;  // in constraint files and on the command line
  std::string_view what;  // for help texts: the joint its target is on
  Chain chain;
  int side;  // 0 left, 1 right (ik::SideIndex), -1 neither
  // The roles the chain needs mapped, in chain order; the last is the joint the target is on.
  // Empty for root.
  std::span<const roles::Role> roles;
  bool orientation;  // accepts "orientation"
  bool elbow;        // accepts "elbow"
};
// The table, in Effector order.
std::span<const EffectorInfo> Effectors();
const EffectorInfo& Info(Effector e);
std::string_view EffectorName(Effector e);  // Info(e).name
// The names of the effectors for which `accepts(info)` holds, as a message lists them: "a",
// "a and b", "a, b and c".
std::string EffectorNames(bool (*accepts)(const EffectorInfo&));

// An orientation given relative to the captured one at the constraint's frame (resolved into an
// absolute orientation by edit, which knows the pose): "keep" (rotation zero), or
// {"rotate_deg": [x, y, z]} (a rotation vector, degrees: axis x angle) applied in world
// coordinates, or with "frame": "parent" in the joint's parent's coordinates.
struct RelativeOrientation {
  Vec3 rotation = Vec3::Zero();  // rotation vector, radians
  bool parent_frame = false;
};

struct Constraint {
  int index = 0;  // position in the file's "constraints" array (solve order at one frame)
  int frame = 0;
  Effector effector = Effector::kRightHand;
  bool is_offset = false;           // true: `target` is an offset from the original position
  Vec3 target = Vec3::Zero();       // world frame, file units (position or offset)
  std::optional<Quat> orientation;  // world_R_effector, unit
  std::optional<RelativeOrientation> relative;  // instead of `orientation` until resolved
  std::optional<Vec3> elbow;                    // world frame, file units; hands only
  int k = 20;                                   // influence radius in frames, >= 0
  bool k_given = false;  // the constraint itself set k (else k came from the default)
};

struct ConstraintSet {
  std::string source;                   // file name as given, for messages
  roles::RoleOverrides role_overrides;  // skeleton.roles
  int default_k = 20;
  std::vector<Constraint> constraints;  // file order
};

// Parses and validates the file's own rules (types, ranges, exactly-one-of, unknown keys). Throws
// InputError(source, line, column, msg) for broken JSON and InputError(source, 0, 0,
// "<json path>: ...") for everything else.
ConstraintSet Parse(std::string_view text, const std::string& source);
ConstraintSet ReadFile(const std::string& path);  // "-" = standard input

// Checks against a clip: frame in [0, num_frames), the effector's roles mapped, and rejects two
// constraints on the same effector at the same frame (they would conflict; the message names both
// JSON paths). Throws InputError(source, 0, 0, "constraints[i].frame: ...").
void CheckAgainstClip(const ConstraintSet& set, int num_frames, const roles::RoleMap& map,
                      const skeleton::Skeleton& skeleton);

// The role of the joint an effector's target is about: the wrist, ankle or head (the last of
// Info(e).roles). nullopt for root, which moves the first ROOT joint.
std::optional<roles::Role> EffectorRole(Effector e);

// The command line's --k: the radius of every constraint that does not set its own k (it
// replaces the file's defaults.k). nullopt leaves the set as read.
void ApplyDefaultK(std::optional<int> k, ConstraintSet* set);

}  // namespace mwarp::constraints
