// Roles: the 18 joints the solvers speak of, mapped to a skeleton's joints by name.
//
// Detection knows the naming conventions of the clips in ../shared/mocap (CMU cgspeed
// "MotionBuilder-friendly" and 3ds Max releases, Daz/Poser/Biovision/Second Life, Mixamo with or
// without "mixamorig:" prefix, LAFAN1/Geno, Bandai Namco "_L/_R", MakeHuman ".L/.R", MocapBank)
// and the paper's own names (Hip, Chest, Neck, Head, rCollar ... lAnkle). Where the spine has
// several joints, chest is the joint the collars hang from (their nearest common ancestor on the
// spine). Overrides (constraint file `skeleton.roles`, or `--roles FILE` with the same shape
// `{"roles": {"right_wrist": "RightHand", ...}}`) replace single entries.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "skeleton/skeleton.h"

namespace mwarp::roles {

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

// Reads a roles file `{"roles": {...}}` (path "-" is standard input). Throws InputError / IoError.
RoleOverrides ReadRolesFile(const std::string& path);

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
// Measures at `frame` (usually frame 0). Roles that are unmapped give 0 lengths.
BodyMeasures Measure(const skeleton::Skeleton& s, const RoleMap& map,
                     std::span<const double> frame);

}  // namespace mwarp::roles
