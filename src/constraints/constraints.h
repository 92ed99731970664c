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
// - frame: 0-based integer. effector: left_hand | right_hand (wrist joint), left_foot | right_foot
//   (ankle joint), head (head joint), root (every joint moves by one vector).
// - Exactly one of position (absolute world position, file units) and offset (added to the
//   effector's world position at that frame once the frame's root constraints moved the body).
// - orientation: the effector joint's world orientation (world_R_joint). A quaternion is [w, x, y,
// z],
//   non-zero, normalised on reading; euler_deg uses the BVH convention of core/euler.h (intrinsic,
//   listed order, degrees). Not allowed on root.
// - elbow: world position the elbow should swivel towards; hands only.
// - k: influence radius in frames, integer >= 0; default defaults.k, else 20.
// - Every number in position, offset, elbow, quaternion and euler_deg is finite and of magnitude
//   at most 1e12 (beyond it squared lengths overflow a double).
// Unknown keys and duplicate keys are errors. JSON comments and trailing commas are rejected with
// line:column (json/json.h). Every other error names the JSON path, e.g. "constraints[3].position:
// expected 3 numbers, found 2"; in each object the checks run in the schema reader's order
// (json/json.h): unknown keys, then each key in the order listed above, then rules between keys.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "roles/roles.h"

namespace mwarp::constraints {

enum class Effector { kLeftHand, kRightHand, kLeftFoot, kRightFoot, kHead, kRoot };
std::string_view EffectorName(Effector e);  // "left_hand" ...

struct Constraint {
  int index = 0;  // position in the file's "constraints" array (solve order at one frame)
  int frame = 0;
  Effector effector = Effector::kRightHand;
  bool is_offset = false;           // true: `target` is an offset from the original position
  Vec3 target = Vec3::Zero();       // world frame, file units (position or offset)
  std::optional<Quat> orientation;  // world_R_effector, unit
  std::optional<Vec3> elbow;        // world frame, file units; hands only
  int k = 20;                       // influence radius in frames, >= 0
  bool k_given = false;             // the constraint itself set k (else k came from the default)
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

// The roles a constraint on effector `e` needs mapped (e.g. right_hand: chest, right_collar,
// right_shoulder, right_elbow, right_wrist). Empty for root.
std::vector<roles::Role> RequiredRoles(Effector e);
// The role of the joint an effector's target is about: the wrist, ankle or head (the last of
// RequiredRoles). nullopt for root, which moves the first ROOT joint.
std::optional<roles::Role> EffectorRole(Effector e);

}  // namespace mwarp::constraints
