// Constraint files, version 1: parse, validate, resolve on a clip, and check against it.
//
//   { "version": 1,
//     "units": "file" | "height",                                    optional, default "file"
//     "axes": "world" | "up" | "figure",      optional, default "up" with "units": "height", else
//     "world" "skeleton": { "roles": { "right_wrist": "RightHand" } },      optional role overrides
//     "defaults": { "k": 20 } | { "k_seconds": 0.5 },                 optional
//     "constraints": [
//       { "frame": 120 | "time": 1.5, "effector": "right_hand",
//         "position": [x, y, z] | "offset": [x, y, z], "relative_to": "head",
//         "orientation": { "quaternion": [w, x, y, z] } | { "euler_deg": [a, b, c], "order": "ZXY"
//         } | { "rotate_deg": [x, y, z], "frame": "world" | "parent" } | "keep",
//         "elbow": [x, y, z], "k": 30 | "k_seconds": 0.25 },
//       { "frames": [a, b], "effector": "left_foot",                    a track
//         "positions": [[x, y, z], ...] | "hold": true, "k": 10 | "k_seconds": 0.1 } ] }
//
// - frame: 0-based integer; or time: seconds from the first frame (>= 0), the nearest frame
//   (time / frame time, halves away from zero). Exactly one of the two.
// - effector: a name of the effector table below (Effectors()): left_hand | right_hand (wrist
//   joint), left_foot | right_foot (ankle joint), head (head joint), root (every joint moves by one
//   vector).
// - Exactly one of position (absolute world position), offset (added to the effector's world
//   position at that frame once the frame's root constraints moved the body) and hold (true: the
//   effector's captured world position at that frame: it stays where it is in world space while
//   root goals move the body; resolved by edit; with no orientation given the solvers keep a
//   foot's captured world orientation, within the ankle's limits); or none, with an orientation: an
//   orientation-only goal keeps the position (offset 0).
// - Tracks, for dense goals without one entry per frame: an entry with "frames": [a, b] (0-based,
//   a <= b, inclusive) instead of frame/time holds a goal at every frame of the range: either
//   "positions", b - a + 1 absolute positions (the first for frame a), or "hold": true. A track
//   takes effector, k / k_seconds (the radius over which it fades in before a and out after b;
//   inside it every frame is a key, as exact as any) and nothing else. Parse expands it into one
//   Constraint per frame, numbered in file order after the entries before it (Constraint::index
//   counts expanded constraints; Constraint::entry and track_offset say where a key came from).
// - relative_to (with position, not on root): the position is relative to another joint's world
//   position at the constraint's frame, on the captured pose once root constraints moved the body,
//   in the file's axes. Names: an effector's joint (left_hand ... head; root: the first ROOT joint)
//   or a role of roles.h ("chest", "left_knee", ...). Lets one file put a hand "10 cm in front of
//   the head" on any clip.
// - Lengths (position, offset, elbow) are in file units, or with "units": "height" in figure
//   heights (figure::Measure at frame 0, what `mwarp info` prints): 0.05 is 5 % of the figure's
//   height, whatever the clip's unit. A file with times, k_seconds and height units applies to
//   clips of any scale and frame rate.
// - axes: the frame the file's vectors and rotations are written in (Axes below). Everything
//   directional goes through them: position, offset, positions, elbow, an absolute orientation
//   (world_R_joint = world_R_file * file_R_joint) and a rotate_deg in the world frame (its axis
//   turned into world axes); a rotate_deg in the parent frame is the parent's and is not turned.
//   "world": the clip's own axes (the file as written). "up": the file's +Y is the clip's up axis
//   (figure::BodyMeasures::up) and the rest a fixed turn of the world: the identity on a +Y clip,
//   90 degrees about +X on a +Z clip (file +Z is world -Y), -90 degrees about +X on -Z, 180
//   degrees about +X on -Y, -90 / +90 degrees about +Z on +X / -X. "figure": at each key's frame,
//   on the captured pose, the file's +Y is the clip's up axis, +X the figure's left and +Z its
//   forward: left = the part perpendicular to up of (left_hip - right_hip) + (left_shoulder -
//   right_shoulder) (the joints' world positions; a pair whose roles are not mapped is left out),
//   normalised; forward = left x up. (+X left, +Y up, +Z forward is a right-handed frame, and it
//   is the world frame of a Y-up figure facing +Z, as CMU clips stand.) Figure axes have no
//   origin: an absolute position (position without relative_to, positions, elbow) is an error in
//   them; offsets and positions relative_to a joint are not. A key whose frame has neither pair
//   mapped, or both across the up axis (|left| below 1e-6 of the pairs' lengths), is an error.
// - orientation: the effector joint's world orientation (world_R_joint). A quaternion is [w, x, y,
//   z], non-zero, normalised on reading; euler_deg uses the BVH convention of core/euler.h
//   (intrinsic, listed order, degrees). Relative forms (RelativeOrientation) turn the captured
//   orientation. Only on effectors that accept it (all but root).
// - elbow: world position the elbow should swivel towards; only on effectors that accept it
//   (the hands).
// - k: influence radius in frames, integer >= 0; or k_seconds: the radius in seconds (the nearest
//   whole number of frames). Default: the command line's (ApplyDefaultK), else defaults.k or
//   defaults.k_seconds, else 20 frames.
// - Every number in position, offset, elbow, quaternion and euler_deg is finite and of magnitude
//   at most 1e12 (beyond it squared lengths overflow a double); time and k_seconds at most 1e9 s.
// Unknown keys and duplicate keys are errors. JSON comments and trailing commas are rejected with
// line:column (json/json.h). Every other error names the JSON path, e.g. "constraints[3].position:
// expected 3 numbers, found 2"; in each object the checks run in the schema reader's order
// (json/json.h): unknown keys, then each key in the order listed above, then rules between keys.
// Parse keeps times, seconds and height units as written; ResolveOnClip turns them into frames
// and file units for one clip (what edit solves and `mwarp check` prints).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/names.h"
#include "core/types.h"
#include "figure/roles.h"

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
  int side;  // 0 left, 1 right (figure::SideIndex), -1 neither
  // The roles the chain needs mapped, in chain order; the last is the joint the target is on.
  // Empty for root.
  std::span<const figure::Role> roles;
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

// The joint a position is relative to ("relative_to"): a role's joint, or the root joint.
struct Reference {
  std::optional<figure::Role> role;  // nullopt: the first ROOT joint (joint 0)
  std::string name;                  // as written, for messages
};

enum class Units { kFile, kHeight };
// The frame of a file's vectors and rotations ("axes", see the header comment).
enum class Axes { kWorld, kUp, kFigure };
std::string_view AxesName(Axes a);  // "world", "up", "figure"

struct Constraint {
  // Position in the file's "constraints" array (solve order at one frame), with every track
  // counted as its frames (see `track`).
  int index = 0;
  int entry = 0;  // index into the file's "constraints" array (messages name it)
  // On the keys a track expanded into: frame - a, the key's place in the track's range.
  std::optional<int> track_offset;
  bool hold = false;  // "hold": the target is the captured position (edit resolves it)
  int frame = 0;
  std::optional<double> time;  // "time" (seconds) when given instead of frame; frame then resolved
  // The frame asked for when ResolveOnClip clamped the key to the clip's last frame (OutOfRange).
  std::optional<std::int64_t> clamped_from;
  Effector effector = Effector::kRightHand;
  bool is_offset = false;           // true: `target` is an offset from the original position
  Vec3 target = Vec3::Zero();       // world frame, file units (position or offset)
  std::optional<Quat> orientation;  // world_R_effector, unit
  std::optional<RelativeOrientation> relative;  // instead of `orientation` until resolved
  std::optional<Reference> relative_to;         // `target` is relative to this joint
  std::optional<Vec3> elbow;                    // world frame, file units; hands only
  int k = 20;                                   // influence radius in frames, >= 0
  std::optional<double> k_seconds;              // "k_seconds" when given instead of k
  bool k_given = false;  // the constraint itself set k or k_seconds (else k came from the default)
};

struct ConstraintSet {
  std::string source;                    // file name as given, for messages
  figure::RoleOverrides role_overrides;  // skeleton.roles
  Units units = Units::kFile;            // of target and elbow; kFile once resolved
  // Of target, elbow and rotations: as read (default kUp with kHeight units, else kWorld);
  // kWorld once resolved.
  Axes axes = Axes::kWorld;
  int default_k = 20;
  std::optional<double> default_k_seconds;  // defaults.k_seconds (until resolved)
  std::vector<Constraint> constraints;      // file order
  // The keys ResolveOnClip skipped or clamped (OutOfRange), file order; empty as parsed.
  struct OutOfRangeKey {
    std::string path;  // PathOf the key: "constraints[3]", "constraints[2] (frame 80)"
    Effector effector = Effector::kRightHand;
    std::int64_t frame = 0;      // the frame it asked for (>= the clip's frame count)
    std::optional<double> time;  // its time when given in seconds
    bool skipped = true;         // false: clamped to `clamped_to`
    int clamped_to = -1;
  };
  std::vector<OutOfRangeKey> out_of_range;
};

// How messages name a key of a constraint: "constraints[3].frame"; for a track's key the track's
// own key, with the frame: "constraints[3].frames (frame 12)", "constraints[3].effector (frame
// 12)"; an empty key names the entry ("constraints[3]", "constraints[3] (frame 12)").
std::string PathOf(const Constraint& c, std::string_view key = "");

// Parses and validates the file's own rules (types, ranges, exactly-one-of, unknown keys). Throws
// InputError(source, line, column, msg) for broken JSON and InputError(source, 0, 0,
// "<json path>: ...") for everything else.
ConstraintSet Parse(std::string_view text, const std::string& source);

// What resolving a file on a clip needs of the clip.
struct ClipScale {
  int num_frames = 0;
  double frame_time = 0.0;  // seconds, > 0
  double height = 0.0;      // figure height in file units (figure::Measure at frame 0); 0: none
  // The clip's up axis: a signed unit world axis (figure::BodyMeasures::up). For "axes": "up".
  Vec3 up = Vec3::UnitY();
  // world_R_figure at a frame (columns: the figure's left, up, forward; see the header comment)
  // for "axes": "figure"; nullopt where the frame's pose cannot give it. Empty: the clip has no
  // figure axes (a file in them is an error). Called once per key frame, in file order.
  std::function<std::optional<Mat3>(int frame)> figure_axes = nullptr;
};

// What ResolveOnClip does with a key past the clip's last frame (its frame, or its time's nearest
// frame, >= num_frames; the command line's --out-of-range, a manifest's "out_of_range"). kError:
// an InputError naming the key (the default). kSkip: the key is left out. kClamp: the key moves to
// the last frame; a clamped key that lands where the same effector already has a key (an earlier
// one in file order, in range or clamped) is left out instead. A track's keys are handled one by
// one. Left-out and moved keys are listed in ConstraintSet::out_of_range; the kept constraints
// are renumbered (Constraint::index) in file order, Constraint::entry keeps naming the file.
enum class OutOfRange { kError, kSkip, kClamp };
inline constexpr NameTable<OutOfRange, 3> kOutOfRanges = {
    {{OutOfRange::kError, "error"}, {OutOfRange::kSkip, "skip"}, {OutOfRange::kClamp, "clamp"}}};

// Resolves times into frames, k_seconds and defaults.k_seconds into frames, height units into
// file units (set->units becomes kFile) and the file's axes into world axes (set->axes becomes
// kWorld), for one clip; the written times stay in Constraint::time
// and k_seconds for messages. Idempotent. Throws InputError(source, 0, 0, "<json path>: ...") for
// a time beyond the clip ("constraints[2].time = 9 s is frame 270, outside [0, 149] (the clip has
// 150 frames, 4.97 s)") and for height units on a clip without a height (no frames, or all joints
// at one height).
void ResolveOnClip(const ClipScale& clip, ConstraintSet* set,
                   OutOfRange out_of_range = OutOfRange::kError);

// A resolved set (ResolveOnClip) as a constraint file (version 1, file units, frames and k in
// frames; pretty-printed JSON with a final newline): what `mwarp check --json` prints, so a
// library-wide file becomes the file of one clip. Numbers are shortest round-trip; absolute
// orientations are written as their unit quaternions [w, x, y, z]; relative ones, relative_to and
// skeleton.roles as read.
std::string ToJson(const ConstraintSet& set);

// Checks against a clip: frame in [0, num_frames), the effector's roles mapped, and rejects two
// constraints on the same effector at the same frame (they would conflict; the message names both
// JSON paths), and checks that a relative_to names a mapped role. Throws InputError(source, 0, 0,
// "constraints[i].frame: ..."). Expects a resolved set (ResolveOnClip).
void CheckAgainstClip(const ConstraintSet& set, int num_frames, const figure::RoleMap& map,
                      const skeleton::Skeleton& skeleton);

// The role of the joint an effector's target is about: the wrist, ankle or head (the last of
// Info(e).roles). nullopt for root, which moves the first ROOT joint.
std::optional<figure::Role> EffectorRole(Effector e);

// The command line's --k: the radius of every constraint that does not set its own k (it
// replaces the file's defaults.k). nullopt leaves the set as read.
void ApplyDefaultK(std::optional<int> k, ConstraintSet* set);

}  // namespace mwarp::constraints
