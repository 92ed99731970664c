// Roles: the 18 joints the solvers speak of, mapped to a skeleton's joints by name.
//
// Detection knows the naming conventions of the clips in ../shared/mocap (CMU cgspeed
// "MotionBuilder-friendly" and 3ds Max releases, Daz/Poser/Biovision/Second Life, Mixamo with or
// without "mixamorig:" prefix, LAFAN1/Geno, Bandai Namco "_L/_R", MakeHuman ".L/.R", MocapBank)
// and the paper's own names (Hip, Chest, Neck, Head, rCollar ... lAnkle). Where the spine has
// several joints, chest is the joint the collars hang from (their nearest common ancestor on the
// spine).
//
// Detection (DetectRoles), name-based with structural checks:
// - A name is split into side and base word: a namespace up to the last ':' or '|' is dropped
//   ("mixamorig:"), case is ignored, "left"/"right" anywhere, "_L" ".R" "-l" suffixes, "L_"
//   prefixes and camel-case "l"/"r" prefixes ("lShldr", "LHipJoint") give the side; the base keeps
//   letters only ("upperarm01.L" -> left "upperarm").
// - Limbs are found from their end upwards, each joint among the same-side ancestors of the one
//   below (so side and parent/child order hold): wrist hand|wrist; elbow forearm|elbow|lowerarm;
//   shoulder arm|upperarm|shldr|humerus, else shoulder; collar collar|clavicle, else shoulder;
//   ankle foot|ankle; knee leg|knee|shin|lowerleg|calf; hip upleg|thigh|upperleg|hip|femur. Where
//   several joints of one chain match (twist joints: upperarm01/upperarm02), the one nearest the
//   body wins. A limb whose end is missing is searched from its middle joint.
// - chest: nearest common ancestor of the two arms' attachment points (first unsided ancestor);
//   without arms, the nearest chest/spine/abdomen-named ancestor of the head.
// - head: an unsided "head" below the chest; neck: strictly between chest and head, a joint named
//   "neck" (digits ignored) before names that contain it ("lowerneck"), else the nearest the chest.
// - hips: an unsided hips|hip|pelvis|root joint that is an ancestor of chest and legs, else the
//   legs' and chest's nearest common ancestor.
// Roles that cannot be found stay -1; nothing is guessed from another side or another role.
//
// Overrides (constraint file `skeleton.roles`, or `--roles FILE` with the same shape
// `{"roles": {"right_wrist": "RightHand", ...}}`) replace single entries.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "json/json.h"
#include "skeleton/skeleton.h"

namespace mwarp::figure {

enum class Role : int {
  kHips,
  kChest,
  kNeck,
  kHead,
  kLeftCollar,
  kLeftShoulder,
  kLeftElbow,
  kLeftWrist,
  kRightCollar,
  kRightShoulder,
  kRightElbow,
  kRightWrist,
  kLeftHip,
  kLeftKnee,
  kLeftAnkle,
  kRightHip,
  kRightKnee,
  kRightAnkle,
};
inline constexpr int kNumRoles = 18;

// "hips", "chest", ..., "right_ankle" (the keys of the constraint file and of `mwarp info --json`).
std::string_view RoleKey(Role r);
std::optional<Role> RoleFromKey(std::string_view key);

struct RoleMap {
  std::array<int, kNumRoles> joint;          // joint index per role, -1 where unmapped
  std::array<bool, kNumRoles> overridden{};  // true where an override set it
  RoleMap() { joint.fill(-1); }
  int operator[](Role r) const { return joint[static_cast<std::size_t>(r)]; }
  int& operator[](Role r) { return joint[static_cast<std::size_t>(r)]; }
  std::vector<Role> Missing() const;
};

RoleMap DetectRoles(const skeleton::Skeleton& s);

// Role key -> joint name, from a constraint file or a roles file.
using RoleOverrides = std::map<std::string, std::string>;

// Applies overrides. Throws InputError(source, 0, 0, "<json_path>.<key>: ...") for an unknown role
// key or a joint name the skeleton does not have. json_path is e.g. "skeleton.roles" or "roles".
void ApplyOverrides(const skeleton::Skeleton& s, const RoleOverrides& overrides,
                    const std::string& source, const std::string& json_path, RoleMap* map);

// The role table of a parsed JSON object {"right_wrist": "RightHand", ...} (a constraint file's
// `skeleton.roles`, a roles file's `roles`): each key a role key, each value a joint name. Throws
// InputError(source, 0, 0, msg) with msg "<path>: expected an object of role: joint name, found
// ...", "<path>.<key>: unknown role" or "<path>.<key>: expected a joint name (string), found ...".
RoleOverrides ReadOverrides(const json_text::Value& table);

// Parses a roles file `{"roles": {...}}` (the text of `source`; callers read the file). Throws
// InputError as json_text::ParseJsonText for broken JSON and as ReadOverrides.
RoleOverrides ParseRolesFile(std::string_view text, const std::string& source);

// Lengths measured on a skeleton at one frame (FK distances between joint origins, file units).
struct BodyMeasures {
  double upper_arm[2] = {0, 0};  // [0] left, [1] right: shoulder -> elbow
  double lower_arm[2] = {0, 0};  // elbow -> wrist
  double upper_leg[2] = {0, 0};  // hip -> knee
  double lower_leg[2] = {0, 0};  // knee -> ankle
  double height = 0;             // extent of all joints and End Sites along the up axis
  Vec3 up = Vec3::UnitY();       // unit world axis (+-X/Y/Z) from ankles/hips towards the head
  std::string up_label = "+Y";   // "+Y", "+Z", "-X" ...
};
// Measures at `frame` (usually frame 0) by forward kinematics. Roles that are unmapped give 0
// lengths. Up: the world axis (with sign) nearest to head - feet, where head is the first mapped of
// head, neck, chest and feet the mean of the mapped ankles, else the hips; +Y when neither end is
// mapped. Height: max - min over all joints and End Sites of their coordinate along `up`.
BodyMeasures Measure(const skeleton::Skeleton& s, const RoleMap& map,
                     std::span<const double> frame);

}  // namespace mwarp::figure
