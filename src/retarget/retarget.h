// Terrain retargeting plan: where a clip's feet and hips go on a new ground, frame by frame,
// from its foot contacts (contacts.h) and a terrain (terrain.h). Pure geometry on the captured
// motion: no solving, no files; `mwarp terrain` turns the plan into constraints and edits.
//
// Frames and units: world frame of the clip, file units; heights along the contacts' up axis
// (terrain.h's axes for it). "Old ground": the contacts' ground plane (Ground::height).
//
// Per foot (left_foot, right_foot contacts; toes ride on their foot), with c(f) the captured
// ankle position and up the up vector:
//  1. Contacts: a contact k planted at P_k (its calm-frame position) gets the new ground's
//     height there, H_k = terrain(P_k), and its rise D_k = H_k - old ground. Over its span the
//     ankle is held at T_k = P_k + D_k up (captured position plus captured height above the old
//     ground, now above the new one): no sliding. With `align_feet` the foot also turns by the
//     least rotation taking up to the terrain's normal at P_k (applied to the captured
//     orientation of each frame); without it the foot keeps its captured world orientation.
//  2. Swings: between two contacts the displacement d(f) = target(f) - c(f) blends from the one
//     at the end of the first to the one at the start of the next with the smoothstep
//     3x^2 - 2x^3; before the first and after the last contact it stays at their value (a foot
//     without contacts moves with the hips). Clearance: where the ground under the blended ankle
//     rose by more than the ankle did (r - v with r the terrain's rise under the target, v the
//     vertical part of d), the ankle is lifted by that shortfall (less what the blend itself
//     lowers it, max(0, -v), so that a terrain at the old ground asks for nothing), spread smoothly
//     (a running maximum over kLiftWindow seconds, then a Gaussian of half that width, and never
//     less than the shortfall itself).
//  3. Hips: the root moves along up by o(f): the mean of the two feet's vertical displacements,
//     smoothed by a Gaussian of hips_sigma seconds, then lowered where a leg would otherwise
//     have to stretch more than it did in the capture or beyond kMaxReachShare of its length
//     (the lowering spread smoothly as the clearance lift is, over
//     2 x hips_sigma instead of kLiftWindow). Horizontal hips motion and the
//     upper body are left as captured.
// When every rise, lift and hips move is exactly 0 (a flat terrain at the clip's own ground), the
// plan changes nothing (`identity`): `mwarp terrain` then writes the clip unchanged rather than
// planting its feet.
#pragma once

#include <optional>
#include <vector>

#include "bvh/bvh.h"
#include "contacts/contacts.h"
#include "core/types.h"
#include "roles/roles.h"
#include "skeleton/skeleton.h"
#include "terrain/terrain.h"

namespace mwarp::retarget {

// Width of the running maximum that spreads a clearance lift or a hips lowering, seconds.
inline constexpr double kLiftWindow = 0.1;
// Longest hip -> ankle distance asked of a leg, share of its length (thigh + shin), unless the
// capture stretched it further at that frame.
inline constexpr double kMaxReachShare = 0.97;

struct Options {
  bool align_feet = false;   // --align-feet: planted feet take the terrain's normal
  double hips_sigma = 0.15;  // seconds, > 0: the hips height's smoothing
};

struct ContactGoal {
  int contact = 0;        // index into contacts::Result::contacts
  int side = 0;           // 0 left, 1 right
  Vec3 target;            // T_k, world
  double new_ground = 0;  // H_k
  double rise = 0;        // D_k
  Vec3 normal;            // terrain normal at P_k (world, unit)
};

struct FootGoal {
  Vec3 position = Vec3::Zero();     // ankle target, world
  std::optional<Quat> orientation;  // world_R_ankle goal (align_feet, during contacts)
  int contact = -1;                 // index into Plan::contacts during a contact, else -1
};

struct Plan {
  terrain::Axes axes;
  double old_ground = 0;
  std::vector<ContactGoal> contacts;  // the feet's contacts, in contacts::Result order
  std::vector<FootGoal> feet[2];      // per frame; [0] left, [1] right
  std::vector<double> root_offset;    // per frame, along up
  bool identity = false;              // nothing moves at all
};

// Plans a decoded clip. `found` must come from contacts::Find on the same clip, skeleton and
// roles (ankles mapped); the hips (left_hip, right_hip) must be mapped too (InputError).
Plan MakePlan(const bvh::Clip& clip, const skeleton::Skeleton& s, const roles::RoleMap& map,
              const contacts::Result& found, const terrain::Terrain& ground,
              const Options& options);

}  // namespace mwarp::retarget
