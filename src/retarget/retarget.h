// Retargeting (`mwarp retarget`): a clip of one character put on another character's skeleton.
// Two figures (figure.h), one per file, each with its roles and a reference pose; a plan of how
// every target joint is driven (decided here, or read from a map file that recorded an earlier
// run's decisions); the transfer of every frame; the source's foot contacts kept as holds on the
// target, solved by edit::Run's chains and warping on the target's figure; the written BVH in the
// target's hierarchy and number style; a report measured by FK of the written bytes. Nothing here
// opens files (src/load reads the files and commits the outputs).
//
// Frames and units. Source quantities live in the source's world (its file units, its up axis);
// target quantities in the target's. `C` is the least rotation taking the source's up axis
// (figure::Measure at frame 0) to the target's: +Z up to +Y up is (x, y, z) -> (x, z, -y), the
// convention of Blender's importer. Rotations act on column vectors (core/types.h); radians in
// memory, degrees on disk.
//
// Reference poses. Each side has one pose in which its figure stands (Options::source_pose,
// target_pose): `rest` (every rotation channel zero, position channels of frame 0), a frame of
// its own file, or `auto`: the rest pose when it stands (PoseUsable below), else frame 0 when it
// stands, else the frame of the file that stands best; none: InputError naming the file and the
// limb that fails. A pose stands when, with u = the spine's line (hips -> chest): each thigh and
// shank is within kStandingLegDeg of -u and each knee bent less than kStandingBendDeg; the spine
// (hips -> chest against chest -> head) bent less than kStandingSpineDeg; the hip line and the
// shoulder line within kStandingLineDeg of perpendicular to u. Among frames that stand, the best is
// the one with the least sum of each measure over its bound (the elbows' bend over
// kStandingElbowDeg counted too: scored, not required, as bent arms still give every bone a
// direction). (A Bandai Namco rig, whose zero pose lays every bone along +X, takes a frame; a CMU,
// Daz, Mixamo or MakeHuman rig its rest.) The report says which pose each side used and why.
//
// Transfer, per frame f (world rotations; `D_s(f) = C world_R_s(f) world_R_s(ref)^T C^T` is the
// change of source joint s from its reference pose, in target axes; each target joint k has an
// alignment A_k, a constant rotation that takes its reference pose onto the source's):
//     world_R_k(f) = E_k(f) A_k world_R_k(ref),
// with E_k by the joint's rule (Rule below):
//  - hub (hips, chest): E = D_s. A = F_source F_target^T, F the anatomical frame at the reference
//    (pelvis: up hips -> chest, right left hip -> right hip; chest: up chest -> head, right left
//    shoulder -> right shoulder; Gram-Schmidt on up).
//  - limb (collar, shoulder, elbow, hip, knee): the bone from the role to the next role of its
//    chain (collar -> shoulder -> elbow -> wrist, hip -> knee -> ankle) points where the source's
//    does: E = S(f) D_s, S(f) the least rotation taking D_s c_s(ref) to c_s(f), c the unit chord
//    from the source's role joint to its next role joint (one bone, or several with twist bones
//    between: then S carries the chord, D_s the twist of the role's own joint). A = the least
//    rotation taking A_p c_k(ref) onto c_s(ref), times A_p (A_p: the alignment of the role before
//    it on the chain: chest, collar, shoulder; hips, hip): only the bone's direction is aligned,
//    its twist is the chain's.
//  - end (wrist, ankle, head): E = D_s. Wrist: A = A_elbow (the hand in line with the forearm
//    as at the reference); ankle: the foot's axis (ankle -> first child joint with an offset, else
//    End Site) aligned as a limb's chord on A_knee; head: A = A_chest.
//  - between, flexible (joints strictly between hips and chest, chest and neck, neck and head, and
//    the neck role itself): E = D_start G(c), where D_start is the segment's first role's change,
//    and G(c) the source segment's bend at the target bone's place c in [0, 1] (its midpoint's
//    share of the segment's length at the reference): the source's bones' rotations relative to
//    the segment's first joint, placed at their midpoints (with the identity at 0 and the next
//    role's at 1), interpolated by slerp. So a three-joint spine bends as a two-joint one does.
//    A = slerp(A_hips, A_chest, c) on the spine, A_chest on the neck.
//  - between, limb (twist and share bones between a limb role and the next): E = E_role
//    T(w tau), a share w (the joint's place along the chord) of the next role's twist tau about
//    the chord relative to the role: the bone stays straight, the roll spreads along it.
//    A = A_role.
//  - between, rigid (joints between hips and a hip, chest and a collar: pelvis and clavicle
//    connectors such as CMU's LHipJoint, Daz's lButtock): E = D_hub, A = A_hub: the local
//    rotation of the reference is kept.
//  - finger, toe, same name: a target joint paired with a source joint (fingers by the words
//    thumb, index, middle/mid, ring, pinky/little and MakeHuman's finger1..5, segment by segment
//    from the hand; the ankle's first child joint on each side; otherwise a joint of the same name
//    whose parent has the same name, only where the target joint falls under no other rule):
//    E = D_s, A = the least rotation aligning the bone (to its first child with an offset, else its
//    End Site) on the parent's alignment.
//  - kept: everything else (eyes, face, unpaired fingers, joints above the hips such as Bandai's
//    joint_Root): the reference pose's local rotation and translation.
// Local rotations are world_R_parent^T world_R_k, written on the Euler branch nearest the
// previous written frame (the first frame: the target's reference frame; onto the same skeleton:
// the source's own values, so that its branches are kept). A joint without three distinct
// rotation channels keeps its reference values and its children are solved on what it has.
//
// Root. The hips are placed so that the midpoint of the two hip joints (anatomically the same
// point on every rig, unlike the hips joints: CMU's sits 10 cm above it, Daz's 2.6 cm below) goes
// where the source's, scaled, goes: x_target = Scale(C x_source), Scale multiplying the part
// along the target's up axis by s_v and the rest by s_h. `--scale auto`: s_h = leg length ratio
// (thigh + shank, mean of the sides, target over source) and s_v = ratio of the standing hips
// heights (leg length + the ankle's height above the foot's lowest point), both at the reference
// poses; `none`: 1 and 1; a factor F: F and F. The target's ground is the source's ground
// (contacts::Find) scaled: s_v x its height along up. The hips joint's translation (or, when the
// hips have no position channels, its nearest ancestor's that has them) places it.
//
// Contacts (Options::contacts keep). Each frame of a source foot contact (contacts::Find, parts
// left_foot / right_foot) becomes a key on the target's ankle: horizontally Scale(C ankle_source)
// (the source's own path, so the target slides no more than the source did, scaled), vertically
// the target ground + the source's lowest foot point's clearance above its ground (0 where it
// dipped below it, except onto the same skeleton) x s_v + the target ankle's height above its own
// lowest foot point at that frame's foot orientation: the target's foot rests on its ground as the
// source's rested on its. Each key also holds the ankle's world orientation of the transfer (the
// source's foot, aligned), so that last height stays true. The keys are solved by
// edit::Run on the target's figure (leg chains, hips where a foot is out of reach, warping with
// radius Options::hold_seconds, limits held on every frame). `--hands body|world` adds a key per
// frame on each wrist (body: the chest's position + the source's chest -> wrist vector times the
// arm length ratio; world: Scale(C wrist_source)), orientation kept.
//
// Limits. Each written frame is measured against the joint limits (figure/limits.h, measured in
// the anatomy of the target's figure on the transferred motion) widened by the source's angles at
// the same frame (measured in the source's anatomy); an angle beyond them by more than
// kLimitToleranceDeg is held at the widened limit (figure::Anatomy::HoldLimit) before the
// contacts are solved; the edit then holds them on every frame it changes. The report lists the
// frames and angles held and the violations left (none expected), measured in the anatomy the
// edit held them in: that of the transferred motion with the limits held (an anatomy's knee
// hinges are estimated from its motion, and the holds move the legs; measured on the written
// motion instead, mocapbank_test_crlf onto the Mixamo rig showed 79 hip twists "left" that the
// edit had held).
//
// Frame rate. By default the source's frame count and frame time (its own text). `--fps target`
// or `--fps N`: the source is resampled first at t_i = i dt, i = 0 .. floor(duration / dt): each
// joint's local rotation by slerp between the two source frames around t_i, positions linearly;
// the frame time is written shortest (the target's own text for `target`).
//
// Output. The target file's bytes up to its motion header (HIERARCHY: names, OFFSETs, channel
// lists and orders, End Sites, as they are), its MOTION, Frames and Frame Time lines with their
// numbers replaced, then one line per frame in the target's number style (NumberStyle): the
// separators, leading and trailing white space and line ending of its first frame line, and its
// numbers' notation (fixed with its decimals, or %g with its significant digits). The values every
// measure reads are the written text read back. Onto the same skeleton (equal joints, parents,
// OFFSETs and channels), a value within kSameValue of the source's value of that channel is the
// source's value, and a line of them is the source's line as it was: the retarget of a clip onto
// its own skeleton with `--contacts off` writes the source's frames byte for byte.
//
// Map. Everything the run decided (role pairs, each target joint's rule and share, the reference
// poses, the scale) as JSON (MapToJson); given back (Request::map), it is used instead of
// deciding: joints are looked up by name and every name must be in its file (InputError naming
// the file, the map and the joint), every target joint must be in the map.
//
// Report (ReportJson): inputs, options, poses and their reasons, scale and axes, the mapping (role
// pairs, rules, unmapped joints), contacts, per frame and foot the slide, height above the target
// ground and penetration, per effector the error against the scaled source (per frame), limits
// held and left, the edit's keys, and the summary. A plot page of a retarget (issue 24) reads
// both BVHs and draws from it: `frames` gives the source frame (time) of each written frame,
// `mapping.roles` the joints to pair, `scale` and `axes` how to put the source beside the target,
// `ground` both grounds, `contacts` the spans, `feet` and `effectors` the per-frame curves.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bvh/bvh.h"
#include "contacts/contacts.h"
#include "core/error.h"
#include "core/names.h"
#include "core/types.h"
#include "figure/limits.h"
#include "figure/roles.h"
#include "skeleton/skeleton.h"

namespace mwarp::retarget {

// Reference-pose test (header comment), degrees. The leg and knee bounds admit Bandai's ready
// stance (thighs 36 deg off its forward-leaning spine line, knees bent 34 deg, elbows bent 133):
// a reference only has to be a pose whose bones point where a human's do, as the transfer
// compares directions, never channel values.
inline constexpr double kStandingLegDeg = 40.0;
inline constexpr double kStandingBendDeg = 40.0;
inline constexpr double kStandingElbowDeg = 45.0;
inline constexpr double kStandingSpineDeg = 35.0;
inline constexpr double kStandingLineDeg = 30.0;
// A retargeted frame may break a limit widened by the source's frame by this much before it is
// held (the edit's kLimitToleranceDeg: below it the excess is rounding, not a pose).
inline constexpr double kLimitToleranceDeg = 0.5;
// Onto the same skeleton, a value this close to the source's (degrees or file units) is the
// source's: the transfer's arithmetic (a few products of rotation matrices and an Euler
// decomposition) leaves ~1e-13, a real change is many orders larger.
inline constexpr double kSameValue = 1e-9;

// ---- Options ----

enum class PoseKind { kAuto, kRest, kFrame };
// --source-pose / --target-pose: "auto", "rest" or a frame number of that file.
struct PoseChoice {
  PoseKind kind = PoseKind::kAuto;
  int frame = 0;  // kFrame: 0-based, within the file's frames (checked by Run)
};
// "auto", "rest", "12".
std::string PoseChoiceName(const PoseChoice& p);
// Parses "auto", "rest" or a non-negative integer; nullopt otherwise.
std::optional<PoseChoice> ParsePoseChoice(std::string_view text);

enum class ScaleMode { kAuto, kNone, kFactor };
struct ScaleChoice {
  ScaleMode mode = ScaleMode::kAuto;
  double factor = 1.0;  // kFactor: finite, > 0
};
std::string ScaleChoiceName(const ScaleChoice& s);  // "auto", "none", "0.01"
std::optional<ScaleChoice> ParseScaleChoice(std::string_view text);

enum class ContactsMode { kKeep, kOff };
inline constexpr NameTable<ContactsMode, 2> kContactsModes = {
    {{ContactsMode::kKeep, "keep"}, {ContactsMode::kOff, "off"}}};
enum class HandsMode { kOff, kBody, kWorld };
inline constexpr NameTable<HandsMode, 3> kHandsModes = {
    {{HandsMode::kOff, "off"}, {HandsMode::kBody, "body"}, {HandsMode::kWorld, "world"}}};

enum class FpsMode { kSource, kTarget, kRate };
struct FpsChoice {
  FpsMode mode = FpsMode::kSource;
  double rate = 0.0;  // kRate: frames per second, finite, in (0, kMaxFps]
};
inline constexpr double kMaxFps = 1000.0;
std::string FpsChoiceName(const FpsChoice& f);  // "source", "target", "30"
std::optional<FpsChoice> ParseFpsChoice(std::string_view text);

// The options of a retarget, each with its unit, default and range. The command line's flags are
// the keys with '-' for '_' and "--" before them.
struct Options {
  // "source_pose", "target_pose": the reference poses (header comment). Default auto.
  PoseChoice source_pose, target_pose;
  // "scale": how the root's travel and the holds are scaled. Default auto (by the legs).
  ScaleChoice scale;
  // "contacts": keep the source's foot contacts as holds on the target (keep, the default) or
  // transfer only (off).
  ContactsMode contacts = ContactsMode::kKeep;
  // "hands": hand goals on every frame: off (the default), body or world (header comment).
  HandsMode hands = HandsMode::kOff;
  // "fps": the written frame rate: source (the default: the source's frames as they are), target
  // (the target file's frame time) or a rate in frames per second.
  FpsChoice fps;
  // The contact detection on the source (contacts.h; its defaults).
  contacts::Options detection;
  // "hold_seconds": the radius over which the holds' change fades in before a contact and out
  // after it, seconds, finite and >= 0; 0.2 s by default (the terrain walk's radius).
  double hold_seconds = 0.2;

  // The failure message, or "" when valid: 1. a pose frame is >= 0; 2. a scale factor is finite
  // and > 0; 3. an fps rate is finite and in (0, 1000]; 4. hold_seconds is finite and >= 0;
  // 5. detection.Validate() (prefixed "contacts: "). The message starts with the option's key.
  std::string Validate() const;
};

// ---- The map ----

// How a target joint is driven (header comment, Transfer).
enum class Rule { kHub, kLimb, kEnd, kFlexible, kTwist, kRigid, kPaired, kKept };
inline constexpr NameTable<Rule, 8> kRules = {{{Rule::kHub, "hub"},
                                               {Rule::kLimb, "limb"},
                                               {Rule::kEnd, "end"},
                                               {Rule::kFlexible, "flexible"},
                                               {Rule::kTwist, "twist"},
                                               {Rule::kRigid, "rigid"},
                                               {Rule::kPaired, "paired"},
                                               {Rule::kKept, "kept"}}};

struct JointRule {
  std::string target;  // the target joint's name
  Rule rule = Rule::kKept;
  // hub, limb, end: the role key; flexible, twist, rigid: the segment's first role key; paired:
  // "finger", "toe" or "name"; kept: "".
  std::string role;
  // hub, limb, end, paired: the source joint; flexible, twist, rigid: "" (the segment's).
  std::string source;
  // flexible, twist, rigid: the segment's next role key; else "".
  std::string next;
  // flexible: the bone's place c along its segment; twist: the joint's share w; else 0. [0, 1].
  double share = 0.0;
};

struct PoseRecord {
  PoseKind kind = PoseKind::kRest;  // kRest or kFrame once decided
  int frame = 0;                    // kFrame
  std::string reason;               // one sentence: why this pose (auto), or "given"
};

struct Map {
  // Role key -> joint name, per side ("" where the role is not used).
  std::vector<std::pair<std::string, std::string>> source_roles, target_roles;
  PoseRecord source_pose, target_pose;
  ScaleMode scale_mode = ScaleMode::kAuto;
  double scale_horizontal = 1.0, scale_vertical = 1.0;  // s_h, s_v
  std::vector<JointRule> joints;                        // one per target joint, target file order
};

// The map as JSON ({"version": 1, "source": {"roles", "pose"}, "target": {...}, "scale":
// {"mode", "horizontal", "vertical"}, "joints": [{"target", "rule", "role", "source", "next",
// "share"}, ...]}; numbers shortest, keys in that order, a final newline).
std::string MapToJson(const Map& map);
// Parses a map file read from `source`. InputError(source, line, column, ...) for broken JSON,
// InputError(source, 0, 0, "<json path>: ...") for a wrong shape (json/json.h wording).
Map ParseMap(std::string_view text, const std::string& source);

// ---- The job ----

enum class ReportFormat { kNone, kJson, kCsv };

struct Request {
  // The clip to retarget, decoded. Required. Not owned (it outlives Run).
  const bvh::Clip* source = nullptr;
  // Any BVH of the target character, decoded: its HIERARCHY, and a frame where it is the pose.
  // Required. Not owned.
  const bvh::Clip* target = nullptr;
  // How messages and the report name the files (as the user gave them).
  std::string source_name, target_name, output_name;
  // --source-roles / --target-roles: overrides applied after detection (JSON path "roles").
  std::optional<figure::RoleOverrides> source_roles, target_roles;
  std::string source_roles_name, target_roles_name;
  // --limits: nullopt = the built-in limits.
  std::optional<figure::JointLimits> limits;
  std::string limits_name;
  // --map: an earlier run's decisions (ParseMap), used instead of deciding; map_name names it.
  std::optional<Map> map;
  std::string map_name;
  // --position-channels, for both files; nullopt = detected per file.
  std::optional<skeleton::PositionMode> position_channels;
  Options options;
  ReportFormat report = ReportFormat::kNone;
  bool write_map = false;  // fill Outcome::map_json

  // The failure message, or "" when valid: options.Validate(), then 6. source and target given
  // and decoded.
  std::string Validate() const;
};

// Measures of the written clip (FK of the written bytes read back), in the target's units.
struct FootSeries {
  std::string effector;               // left_foot, right_foot
  std::string joint;                  // the target's ankle
  std::vector<std::uint8_t> contact;  // per written frame: in a source contact
  // Per written frame: horizontal move of the ankle from the frame before (0 at frame 0); height
  // of the foot's lowest point (ankle, joints below it, End Sites) above the target ground; its
  // depth below it (max(0, -height)).
  std::vector<double> slide, height, penetration;
};

struct EffectorSeries {
  std::string effector;  // left_hand, right_hand, left_foot, right_foot, head
  std::string source_joint, target_joint;
  std::vector<double> error;  // per written frame: |target joint - Scale(C source joint)|
  double mean = 0, max = 0;
};

// The holds of one source contact on the target's ankle, measured on the written file.
struct ContactHold {
  std::string effector;    // left_foot, right_foot
  int start = 0, end = 0;  // written frames, inclusive
  int keys = 0, met = 0;   // keys (one per frame) and those within edit::kPositionTolerance x leg
  double worst_error = 0;  // largest |ankle - key| (file units)
};

// A written frame where a limit was held or is left broken ("elbow left", limits.h names).
struct LimitRecord {
  int frame = 0;
  std::vector<std::string> held;  // held by the transfer (retarget.h Limits)
  std::vector<std::string> left;  // beyond the limits widened by the source's frame in the output
};

struct Summary {
  int frames = 0;                        // written frames
  int source_frames = 0;                 // source frames
  int joints = 0;                        // target joints
  int kept = 0;                          // target joints kept from the target's pose
  int contacts = 0;                      // source foot contacts held
  int keys = 0, keys_met = 0;            // hold keys given to the edit, met in the written file
  double worst_hold_error = 0;           // largest |ankle - hold| over the keys (file units)
  double slide_mean = 0, slide_max = 0;  // over contact frames (target units)
  double source_slide_mean = 0;          // the source's, scaled to the target (s_h)
  double penetration_p95 = 0, penetration_max = 0;  // over all frames and feet
  double height = 0;                                // target figure height (file units)
  int frames_limit_held = 0;                        // frames where the transfer held a limit
  int limit_violations = 0;  // (frame, angle) pairs beyond the widened limits in the output
};

struct Outcome {
  // kOk, or kUnreachable when some hold was not met (the output is written all the same).
  ExitCode exit = ExitCode::kOk;
  std::string bvh;       // the written BVH
  std::string report;    // ReportFormat's form; empty for kNone
  std::string map_json;  // MapToJson of the decisions (Request::write_map)
  Map map;               // the decisions
  std::vector<ContactHold> contacts;
  std::vector<FootSeries> feet;
  std::vector<EffectorSeries> effectors;
  std::vector<LimitRecord> limits;  // frames with a limit held or left, ascending
  Summary summary;
  std::vector<std::string> warnings;  // "<file>: warning: ..." (parse warnings, unmet holds)
  // "1096 frames onto cmu_05_20_dance_daz.bvh, 24 contacts held (1120 of 1120 keys met, worst
  // 2.1e-06), slide 0.031 (source 0.029), penetration p95 0, 14 of 43 joints kept" (header:
  // Summary fields).
  std::string summary_line;
};

// Validate() (a UsageError with its message when it fails), then the two figures, the plan (from
// the map, or decided), the transfer, the limits, the holds and their edit, the written bytes and
// the measures. Throws InputError naming the file and the joint for a figure without legs or arms
// (roles that cannot be mapped), a pose frame outside its file, a map that does not fit the files,
// and what edit::Run throws; ResourceError.
Outcome Run(const Request& request);

}  // namespace mwarp::retarget
