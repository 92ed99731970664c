// The terrain walk (`mwarp terrain`): a plan of where a clip's feet and hips go on a new
// ground, frame by frame, from its foot contacts (contacts.h) and a terrain (ground/ground.h)
// (MakePlan: pure geometry on the captured motion), and the job that turns the plan into
// constraints, edits the clip with them (edit::Run) and reports per contact (Run).
// Neither opens files.
//
// Frames and units: world frame of the clip, file units; heights along the contacts' up axis
// (ground/ground.h's axes for it). "Old ground": the contacts' ground plane (Ground::height).
//
// Per foot (left_foot, right_foot contacts; toes ride on their foot), with c(f) the captured
// ankle position and up the up vector:
//  1. Contacts: a contact k planted at P_k (its calm-frame position) rises by D_k, the least
//     rise that keeps every point of the foot (contacts::FootPoints at the calm frame, turned as
//     below) at least its captured height above the old ground above the new ground under it: on
//     even ground D_k = terrain(P_k) - old ground (the ankle at its captured height above the new
//     ground); a foot across a step's edge stands on the higher step. Over its span the ankle is
//     held horizontally at T_k = P_k + D_k up (no sliding) and vertically at its captured height
//     raised by that frame's rise (the same rule on that frame's foot): the foot rests on the new
//     ground at every frame as it rested on the old one, and a heel that lifts before toe-off
//     lifts as captured, so the toes stay on the ground. With
//     `align_feet` the foot also turns by the least rotation taking up to the terrain's normal at
//     P_k (applied to the captured orientation of each frame, and blended from one contact's to the
//     next's over a swing as d is); without it the foot keeps its captured world orientation.
//  2. Swings: between two contacts the displacement d(f) = target(f) - c(f) blends from the one
//     at the end of the first to the one at the start of the next with the smoothstep
//     3x^2 - 2x^3; before the first and after the last contact it stays at their value (a foot
//     without contacts moves with the hips). Clearance: where the ground under a point of the
//     blended foot (contacts::FootPoints) rose by more than the point did (r - v with r the
//     terrain's rise under it, v its vertical move), the foot is lifted by the largest shortfall
//     (less what the blend itself lowers it, max(0, -v), so that a terrain at the old ground asks
//     for nothing), spread smoothly (a running maximum over kLiftWindow seconds, then a Gaussian of
//     half that width, and never less than the shortfall itself).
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

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "contacts/contacts.h"
#include "core/error.h"
#include "core/types.h"
#include "edit/edit.h"
#include "figure/roles.h"
#include "ground/ground.h"
#include "skeleton/skeleton.h"

namespace mwarp::terrain {

// Width of the running maximum that spreads a clearance lift or a hips lowering, seconds.
inline constexpr double kLiftWindow = 0.1;
// Longest hip -> ankle distance asked of a leg, share of its length (thigh + shin), unless the
// capture stretched it further at that frame.
inline constexpr double kMaxReachShare = 0.97;

// The options of a plan, with their units, defaults and ranges.
struct Options {
  // "align_feet" (--align-feet): planted feet take the terrain's normal (step 1). Default false:
  // feet keep their captured world orientation.
  bool align_feet = false;
  // The hips height's smoothing (step 3), seconds, finite and > 0. Default 0.15 (about a quarter
  // of a walking step).
  double hips_sigma = 0.15;
  // The failure message, or "" when valid: 1. hips_sigma finite and > 0 ("hips_sigma: expected a
  // number of seconds > 0, found 0").
  std::string Validate() const;
};

struct ContactGoal {
  int contact = 0;               // index into contacts::Result::contacts
  int side = 0;                  // 0 left, 1 right
  Vec3 target;                   // T_k, world
  double new_ground = 0;         // H_k
  double rise = 0;               // D_k
  Vec3 normal;                   // terrain normal at P_k (world, unit)
  Quat turn = Quat::Identity();  // align_feet: the least rotation taking up to `normal`
};

struct FootGoal {
  Vec3 position = Vec3::Zero();     // ankle target, world
  std::optional<Quat> orientation;  // world_R_ankle goal (align_feet: every frame)
  int contact = -1;                 // index into Plan::contacts during a contact, else -1
};

struct Plan {
  ground::Axes axes;
  double old_ground = 0;
  std::vector<ContactGoal> contacts;  // the feet's contacts, in contacts::Result order
  std::vector<FootGoal> feet[2];      // per frame; [0] left, [1] right
  std::vector<double> root_offset;    // per frame, along up
  bool identity = false;              // nothing moves at all
};

// Plans a decoded clip. `found` must come from contacts::Find on the same clip, skeleton and
// roles (ankles mapped); the hips (left_hip, right_hip) must be mapped too (InputError).
Plan MakePlan(const figure::Figure& figure, const contacts::Result& found,
              const ground::Terrain& terrain, const Options& options);

// ---- The job ----
// Constraints from a plan (one constraint set, file order): a root key (offset o(f) x up) at every
// frame where o(f) != 0, then per foot a key at every frame where its target or the hips move
// (absolute position; with align_feet an orientation at every frame); every key with radius
// kKeySeconds (so the edit fades in and out over it at the ends of a moved stretch and is exact at
// every key). An identity plan gives none.
inline constexpr double kKeySeconds = 0.2;

struct Request {
  const bvh::Clip* clip = nullptr;  // decoded; not owned. Required.
  ground::Terrain ground;
  std::string terrain_name;  // how the report names the terrain file
  Options plan;
  contacts::Options contacts;
  std::optional<figure::RoleOverrides> roles;  // --roles
  std::string roles_source;
  std::optional<figure::JointLimits> limits;  // --limits; nullopt = built-in
  std::string limits_source;
  std::optional<skeleton::PositionMode> position_channels;
  // How the report names the output: its "output" is {"path": output_name, "sha256": SHA-256 of
  // the written BVH}, as an edit's report (report.h OutputRecord; load gives the path relative
  // to the report's folder).
  std::string output_name;

  // The failure message, or "" when valid: plan.Validate(), contacts.Validate() (prefixed
  // "contacts: "), then a decoded clip is given.
  std::string Validate() const;
};

// Per contact, measured by FK of the written values.
struct ContactReport {
  ContactGoal goal;
  contacts::Contact contact;
  double max_error = 0;  // max over the span of |ankle - target|, file units
  double max_slide = 0;  // max over the span of the ankle's move from one frame to the next
  bool met = true;       // every key of the span met (edit.h tolerances)
  std::vector<std::string> limited;  // joints a limit held in the span's keys ("clamped")
};

struct Outcome {
  ExitCode exit = ExitCode::kOk;  // kUnreachable when some key was not met (output written)
  bvh::Output bvh;                // the written clip (the input's bytes for an identity plan)
  std::string report;             // JSON (ToJson below)
  Plan plan;
  contacts::Result found;
  std::vector<ContactReport> contacts;
  edit::Outcome edit;  // the edit's own outcome (empty for an identity plan)
  std::vector<std::string> warnings;
  // "11 contacts planted (4 with a joint held at a limit), 900 of 900 keys met, worst error
  // 1.12e-06, 150 of 150 frames changed"
  std::string summary;
};

// Validate() (a UsageError with its message when it fails), then finds the contacts, plans and
// edits. Throws InputError for unmapped legs, as contacts::Find and MakePlan do, and as edit::Run
// does.
Outcome Run(const Request& request);

}  // namespace mwarp::terrain
