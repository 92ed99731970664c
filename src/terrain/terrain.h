// The terrain walk (`mwarp terrain`): a plan of where a clip's feet and hips go on a new
// ground, frame by frame, from its foot contacts (contacts.h) and a terrain (ground/ground.h)
// (MakePlan: pure geometry on the captured motion), and the job that turns the plan into
// constraints, edits the clip with them (edit::Run) and reports per contact (Run).
// Neither opens files.
//
// Frames and units: world frame of the clip, file units; heights along the contacts' up axis
// (ground/ground.h's axes for it). "Old ground": the contacts' ground plane (Ground::height).
//
// Per foot (left_foot and left_toe contacts, right_foot and right_toe), with c(f) the captured
// ankle position and up the up vector:
//  1. Stances: the frames of the side's foot and toe contacts, runs apart by at most
//     kJoinSeconds joined when the foot stays down in between (the ankle or the toe within the
//     detector's height threshold of its resting level, contacts.h), so a stance the detector
//     split is planted once. Each frame of a stance has an anchor: the foot's lowest point on that
//     frame as captured (the ankle or heel while the foot is flat, the toes in a heel-up stance
//     and in the roll before toe-off). One plant per stance: at the reference frame
//     (the calm frame of its longest foot contact, else of its longest toe contact) the anchor
//     stands horizontally where it was captured, P; every frame keeps its anchor's horizontal
//     position, and where the anchor changes the new anchor stays where the plan put it on the
//     frame before, so the plant never jumps. Vertically each frame rises by the least rise that
//     keeps every point of the foot (contacts::FootPoints, turned as below) at least its
//     captured height above the old ground above the new ground under it: on even ground the
//     ankle stands at its captured height above the new ground; a foot across a step's edge
//     stands on the higher step; a heel that lifts before toe-off lifts as captured, so the toes
//     stay on the ground. With `align_feet` the foot also turns by the least rotation taking up
//     to the terrain's normal under P (applied to the captured orientation of each frame, and
//     blended from one stance's to the next's over a swing as d is); without it the foot keeps
//     its captured world orientation. Each foot contact, and each toe contact that holds some frame
//     no foot contact holds, is a ContactGoal (target: its joint's planned position at its calm
//     frame).
//  2. Swings: between two stances the displacement d(f) = target(f) - c(f) blends from the one
//     at the end of the first to the one at the start of the next with the smoothstep
//     3x^2 - 2x^3; before the first and after the last stance its horizontal part and the turn
//     stay at their value and the foot rides the new ground (each frame rises as in a stance,
//     so it keeps its captured height above the ground under it: a stance the detector missed
//     at either end of the clip stands on the ground; a foot without contacts moves with the
//     hips). Clearance: where the ground under a point of the
//     blended foot (contacts::FootPoints) rose by more than the point did (r - v with r the
//     terrain's rise under it, v its vertical move), the foot is lifted by the largest shortfall,
//     spread smoothly (a running maximum over kLiftWindow seconds, then a Gaussian of half that
//     width, and never less than the shortfall itself): every point of a swing foot keeps at
//     least its captured clearance over the new ground.
//  3. Hips: the root moves along up by o(f): the mean of the two feet's vertical displacements,
//     smoothed by a Gaussian of hips_sigma seconds, then raised where a leg the capture holds open
//     (hip to ankle at least kMinReachShare of its length) would otherwise fold below that (a
//     swing foot lifted onto a higher step; the raise spread smoothly over kLiftWindow), then
//     lowered where a leg would otherwise have to stretch more than it did in the capture or
//     beyond kMaxReachShare of its length (the lowering wins; spread smoothly as the clearance
//     lift is, over 2 x hips_sigma instead of kLiftWindow). Horizontal hips motion and the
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

// Longest gap between two contacts of one side planted as one stance (step 1), seconds, when the
// foot stays down in between: 0.25 s, about half a walking swing, whose foot rises well above the
// detector's height threshold.
inline constexpr double kJoinSeconds = 0.25;
// Farthest the ankle may travel across such a gap, share of the figure's height: a stance split
// by a pivot or a shuffle in place travels a few percent (7 % in CMU 131_01, frames 244-250), a
// step a stride (30-50 %).
inline constexpr double kJoinTravelShare = 0.1;
// Width of the running maximum that spreads a clearance lift or a hips lowering, seconds.
inline constexpr double kLiftWindow = 0.1;
// Longest hip -> ankle distance asked of a leg, share of its length (thigh + shin), unless the
// capture stretched it further at that frame.
inline constexpr double kMaxReachShare = 0.97;
// Shortest hip -> ankle distance asked of a leg the capture holds at least this open, share of
// its length: a knee at about 47 degrees interior (its limit allows 20; near it the edit moves
// the hips itself and misses the plan's hips keys: CMU 131_01 over steps). A leg the capture
// folds further (a kneel) folds as captured.
inline constexpr double kMinReachShare = 0.4;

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
  int contact = 0;        // index into contacts::Result::contacts (a foot or a toe contact)
  int side = 0;           // 0 left, 1 right
  Vec3 target;            // the contact's joint (ankle or toe) planned at its calm frame, world
  double new_ground = 0;  // the new ground under `target`
  double rise = 0;        // the foot's vertical displacement at the calm frame
  Vec3 normal;            // terrain normal under the stance's plant P (world, unit)
  Quat turn = Quat::Identity();  // align_feet: the least rotation taking up to `normal`
};

struct FootGoal {
  Vec3 position = Vec3::Zero();     // ankle target, world
  std::optional<Quat> orientation;  // world_R_ankle goal (align_feet: every frame)
  int contact = -1;                 // index into Plan::contacts during a stance, else -1
  bool planted = false;             // a stance frame (step 1), with or without a contact
};

struct Plan {
  ground::Axes axes;
  double old_ground = 0;
  std::vector<ContactGoal> contacts;  // the planted contacts (step 1), in contacts::Result order
  std::vector<FootGoal> feet[2];      // per frame; [0] left, [1] right
  std::vector<double> root_offset;    // per frame, along up
  bool identity = false;              // nothing moves at all
};

// Plans a decoded clip. `found` must come from contacts::Find on the same clip, skeleton and
// roles (ankles mapped); the hips (left_hip, right_hip) must be mapped too (InputError).
Plan MakePlan(const figure::Figure& figure, const contacts::Result& found,
              const ground::Terrain& terrain, const Options& options);

// Step 2's clearance once more, on the edited motion: `lost[side][f]` (file units) is how much of
// its captured clearance the written foot lost on a swing frame (an ankle limit that turns the
// foot toe down, which the plan cannot foresee). Raises the swing targets by it, spread as the
// clearance lift is (a running maximum over kLiftWindow, a Gaussian, tapered next to a stance,
// never below `lost`).
void LiftSwings(const std::vector<double> (&lost)[2], double frame_time, Plan* plan);

// ---- The job ----
// Constraints from a plan (one constraint set, file order): a root key (offset o(f) x up) at every
// frame where o(f) != 0, then per foot a key at every frame where its target or the hips move
// (absolute position; with align_feet an orientation at every frame); every key with radius
// kKeySeconds (so the edit fades in and out over it at the ends of a moved stretch and is exact at
// every key). An identity plan gives none.
inline constexpr double kKeySeconds = 0.2;
// After the edit, a swing foot that lost more than kClearanceSlack x leg of its captured clearance
// over the new ground (contacts::FootPoints) is lifted by LiftSwings and the plan edited again, at
// most kClearancePasses times.
inline constexpr double kClearanceSlack = 1e-3;
inline constexpr int kClearancePasses = 3;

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
