// The editing pipeline of `mwarp edit`: constraints -> IK at each constrained frame ->
// per-joint displacement points -> multilevel B-spline displacement curves -> edited motion,
// plus the report, whose errors are measured by FK of the edited values (the exact doubles the
// writer writes, so they agree with FK of the written file).
//
// Layers, each a smooth displacement on top of the ones before (DESIGN.md "Motion warping"):
//  1. Root: constraints on effector root ask the first ROOT joint's world position to move by a
//     vector (offset, or position - original); the root's position channels get the points
//     (m, delta) and are warped. The body moves rigidly. Every other constraint's target is
//     resolved on this root-moved motion ("offset" is relative to the moved body).
//  2. Hips: where a foot goal is out of its leg's reach, the hips (role hips) move by the least
//     translation (and turn, where translation is not enough) that brings every foot goal of that
//     frame into reach (ik/root.h); those moves are one smooth displacement of the hips' channels,
//     with no point at any other frame, so a key on another chain nearby is solved on top of it
//     rather than forcing it back. Foot goals the curve itself carries out of reach get points of
//     their own, up to four rounds.
//     Body reach (reach.cc; EditOptions::body_reach): at a frame with no foot goal, hand and head
//     goals its chains cannot meet (arm with collar and chest, head with the chest) move the hips
//     first: lowered along the figure's up, shifted towards the first such goal and sideways, the
//     pelvis pitched towards it about the hips joint, by the least move (a pattern search; move
//     size weighs a thousandth of what the goals miss) that meets them with 2 % of each chain to
//     spare while every leg the capture has planted there (contacts.h, default options) can still
//     hold its ankle. The move is the frame's hips point with the largest k of its constraints;
//     then, on every frame the hips' curve wrote, each planted foot without a goal of its own is
//     held where layer 1 left it (foot holds solved in layers 3-4, not in the report); a foot in
//     the air goes with the hips. Those constraints list "root" and "legs" in adjustments.
//  3. Chains: at each constrained frame, on the motion of layers 1-2, the chains are solved in
//     file order by the solver the effector table names (constraints.h; ik/arm.h, leg.h, head.h);
//     when a later chain moved a joint an earlier chain shares (the chest, for two hands), the
//     earlier chains are solved again with that joint held, so every goal of the frame holds
//     together; a head goal owns the chest, hands at its frame keep the chest as the head leaves
//     it. Only the joints a solve changed get points: per joint, the rotation vector of
//     original^T x new in the joint's own frame (a bend about a hinge stays a bend), with the
//     constraint's radius k (a collar or chest adjustment: the span of every key on that
//     effector). Three multilevel B-splines per joint (warp.h) fit them; each frame is written as
//     original x exp(v) on the Euler branch nearest the frame before it, so dense keys never see a
//     360-degree jump; frames outside every window keep their values bit for bit.
//  4. On top: a key whose frame another key's curve changed (a head turn's chest six frames from a
//     hand key) is solved again on the warped frame, with the shared joints held at their curve's
//     value there (points pinning them), up to three rounds.
//  5. Limits on every frame: every frame inside a window is measured against the joint limits
//     (figure/limits.h) widened by the original frame. A frame beyond a limit by more than
//     kLimitToleranceDeg gets, at its run's worst frame, a point holding the joint at the limit,
//     and the joint's channels are fitted again (four rounds); what then remains is held frame by
//     frame. The report lists the frames that needed it (FrameRecord::limit_corrections).
//  6. Numbers (EditOptions::numbers, below): changed values rounded to the decimals their lines
//     are written with, before anything is measured.
// Met: a constraint is met when FK of the edited frame puts the effector within
// kPositionTolerance x its chain's length (root: x figure height) of its target and, with an
// orientation, within kOrientationToleranceDeg of it (with soft reach: within that tolerance plus
// the distance the soft reach stopped the joint short of it).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "core/error.h"
#include "core/names.h"
#include "figure/figure.h"
#include "figure/roles.h"
#include "ik/ik.h"
#include "report/report.h"
#include "skeleton/skeleton.h"
#include "warp/warp.h"

namespace mwarp::edit {

inline constexpr double kPositionTolerance = ik::kPositionTolerance;              // x chain length
inline constexpr double kOrientationToleranceDeg = ik::kOrientationToleranceDeg;  // degrees
// Layer 5: a warped frame may exceed a limit (widened by its original frame) by this much before
// it is corrected; below it the excess is rounding of the curves, not a pose.
inline constexpr double kLimitToleranceDeg = 0.5;

// How changed numbers are written. kInput: in the style of their frame line, with its decimals
// (bvh::LineDecimals: "%.6f" lines keep 6 decimals), the values rounded to them before the report
// measures them, so every error the report states is that of the written text; a constrained
// frame takes more decimals where the line's would make a met constraint unmet (kPositionTolerance
// is 1e-6 of a chain, a 4-decimal CMU line rounds by up to 5e-5 degrees a joint); a line of
// integers only, or a value of magnitude 1e15 or more, is written shortest. kShortest: the
// shortest decimal that reads back as the exact double (up to 17 significant digits).
enum class NumberFormat { kInput, kShortest };
inline constexpr NameTable<NumberFormat, 2> kNumberFormats = {
    {{NumberFormat::kInput, "input"}, {NumberFormat::kShortest, "shortest"}}};

struct EditOptions {
  ik::SwivelMode swivel = ik::SwivelMode::kKeep;
  warp::FitOptions fit;  // tolerance 1e-9 (degrees or file units), level cap
  // Soft reach for hand and foot goals (ik/arm.h step 2): share of the limb's length, [0, 0.5];
  // 0 = off, every key exact.
  double soft_reach = 0.0;
  // What the result holds besides its changes: every frame's values (EditResult::values), and a
  // record for every frame in the report (else none; the summary's counts are kept either way).
  bool full_values = true;
  bool frame_records = true;
  // What a hand, foot or head keeps of its orientation when its key asks none (ik/chain.h
  // FreeEnd); the defaults are the solvers' (README "Free hands, feet and head" measures them).
  ik::FreeEnd free_hand = ik::ArmGoal{}.free_hand;
  ik::FreeEnd free_foot = ik::LegGoal{}.free_foot;
  ik::FreeEnd free_head = ik::HeadGoal{}.free_head;
  NumberFormat numbers = NumberFormat::kInput;
  // Layer 2's body reach: hand and head goals beyond their chains' reach move the hips, the legs
  // keeping the feet (the file's own foot goals at that frame turn it off there).
  bool body_reach = true;
};

struct EditResult {
  bvh::FrameRows changes;      // the frames the edit changed, with their new values
  std::vector<double> values;  // every frame, Clip::values layout (EditOptions::full_values)
  // Constraint records, frame records and summary; clip, constraints and options are left for
  // the caller to fill.
  report::Report report;
  bool all_met = true;
};

// Runs the pipeline on the figure's clip, with its joint limits. The figure's roles must map every
// role the constraints need (CheckAgainstClip); throws InputError for a chain the skeleton cannot
// be solved on (e.g. a joint without three rotation channels).
EditResult Edit(const figure::Figure& figure, const constraints::ConstraintSet& set,
                const EditOptions& options);

// ---------------------------------------------------------------------------------------------
// `mwarp edit` as one job (job.cc): a Request (the clip, the constraints, the options) in,
// Validate(), Run(), the Outcome (the edited BVH's bytes, the report's bytes, the unmet
// constraints, the exit status) out. The command line, a batch worker and a test all call Run;
// the files behind a request are read, and its outcome committed, by src/load (load.h).
// Files: none; the request carries the parsed inputs. Threads: jobs share no state, so any
// number may run at once (tests/edit/job_test.cc runs 8 concurrently, also under ThreadSanitizer).
// ---------------------------------------------------------------------------------------------

// Largest soft reach (Options::soft_reach), share of a limb's length.
inline constexpr double kMaxSoftReach = 0.5;

// The options of an edit, each with its unit, default and range. The command line's flags
// (`mwarp edit`, `solve`, `batch`) and a manifest's keys (batch.h) set these fields; their names
// are the keys, with '-' for '_' and "--" before them on the command line.
struct Options {
  // "swivel": the elbow rule (ik/arm.h SwivelMode; names ik::kSwivelModes). Default keep (the
  // captured elbow carried to the new arm).
  ik::SwivelMode swivel = ik::SwivelMode::kKeep;
  // "soft_reach": hands and feet ease into full reach within this share of the limb's length
  // (ik/arm.h step 2), [0, kMaxSoftReach]; 0.05 of a 60 cm arm starts 3 cm short of straight.
  // Default 0: off, every key exact.
  double soft_reach = 0.0;
  // "k": the influence radius, in frames (>= 0), of the constraints that do not set their own k
  // (constraints::ApplyDefaultK). Default: none (the file's defaults.k).
  std::optional<int> k;
  // "strict": an unmet constraint is an error: Outcome::exit kUnreachable with nothing to write.
  // Default false.
  bool strict = false;
  // "numbers": how changed values are written (NumberFormat; names kNumberFormats). Default input.
  NumberFormat numbers = NumberFormat::kInput;
  // "position_channels": the reading of position channels (skeleton.h; names
  // skeleton::kPositionModes). Default: detected per clip (skeleton::DetectPositionPolicy).
  std::optional<skeleton::PositionMode> position_channels;
  // "out_of_range": keys past the clip's last frame (constraints::OutOfRange; names
  // constraints::kOutOfRanges). Default error.
  constraints::OutOfRange out_of_range = constraints::OutOfRange::kError;
  // "far_targets": what a target far beyond its chain's reach is (FarTargets): "warn" (a warning
  // on Outcome::warnings) or "error" (an InputError, exit 3). Default warn.
  bool far_targets_error = false;

  // The failure message, or "" when valid. Rules: 1. soft_reach is a number from 0 to
  // kMaxSoftReach ("soft_reach: expected a number from 0 to 0.5, found 0.7"); 2. k, when set, is
  // >= 0 ("k: expected an integer from 0 to 2147483647, found -1"). The message starts with the
  // option's key.
  std::string Validate() const;
};

enum class ReportFormat { kNone, kJson, kCsv };

struct Request {
  // The clip, read with either bvh::Decode mode (lazily read clips are decoded where the edit
  // reads them). Required unless `figure` is given. Not owned: it outlives Run().
  const bvh::Clip* clip = nullptr;
  // The figure of the clip, when the caller has built it (the terrain walk): used instead of
  // building one (its clip is the clip; its roles and limits stand for `roles` and `limits`, and
  // the constraints' skeleton.roles are not applied). Not owned.
  const figure::Figure* figure = nullptr;
  // How messages and the report name the clip (the path the user gave, "-" for standard input).
  std::string clip_name;
  // The constraints as parsed (constraints::Parse); their `source` names them in messages and in
  // the report. Resolved on the clip by Run (constraints::ResolveOnClip, then options.k).
  constraints::ConstraintSet constraints;
  Options options;
  // Role overrides of a --roles file, applied after the constraint file's skeleton.roles (JSON
  // path "roles" in `roles_source`); nullopt = none.
  std::optional<figure::RoleOverrides> roles;
  std::string roles_source;
  // Joint limits of a --limits file named `limits_source`; nullopt = the built-in ones.
  std::optional<figure::JointLimits> limits;
  std::string limits_source;
  ReportFormat report = ReportFormat::kNone;
  // How the report names the edited BVH (report::OutputRecord::path, with its SHA-256; both only
  // when a report is asked for).
  std::string output_name;
  bool keep_values = false;  // also return the edited values (Outcome::values)

  // The failure message, or "" when valid: options.Validate(), then 3. a clip or a figure is
  // given.
  std::string Validate() const;
};

struct Outcome {
  // kOk: every constraint met; kUnreachable: some were not (with options.strict, bvh and report
  // are then empty: nothing is to be written).
  ExitCode exit = ExitCode::kOk;
  // The edited clip, byte-exact where unchanged (bvh::WriteRows): pieces of the clip's own bytes
  // and the rewritten lines, valid while the request's clip lives; bvh.str() is the whole file.
  bvh::Output bvh;
  // The figure Run built on the clip (roles after every override, limits); null when the request
  // brought its own.
  std::shared_ptr<const figure::Figure> figure;
  std::string report;      // the report in the requested format; empty for ReportFormat::kNone
  report::Report record;   // the report's data (also without a report format)
  std::vector<int> unmet;  // indices of the constraints not met, file order
  std::vector<std::string> warnings;  // the clip's parse warnings, "<clip>: warning: ..."
  std::vector<double> values;         // edited values (Clip::values layout) when `keep_values`
  int frames = 0;                     // the clip's frame count
};

// What constraints::ResolveOnClip needs of a clip: its frames, frame time and figure height
// (the figure's measures at frame 0, as `mwarp info` prints them).
// Also the clip's up axis and its figure axes (constraints.h "axes"), measured on the captured
// pose of a frame; the figure must outlive the result.
constraints::ClipScale ScaleOf(const figure::Figure& figure);

// Targets far beyond their chain's reach, on a resolved set (ResolveOnClip): one message per
// constraint whose target lies more than kFarFactor x the chain's reach from where the chain
// starts at its frame (arm: shoulder, reach upper + lower arm; leg: hip, upper + lower leg;
// head: neck, chest-to-neck + neck-to-head; root: the figure's height, for the move itself),
// naming the factor and, when the clip's height reads as a human (1.0 to 2.3 m) in exactly one
// unit of mm, cm, dm, m, inches and feet, the other unit in which the length would be nearest to
// the reach: "constraints[0] (right_hand at frame 40): offset 60.6 is 51.3× the figure height
// 1.18 and 149× the arm's reach 0.406 — is the file in centimetres (the clip looks like
// metres)?". Lengths compared: the offset's length for an offset (and a position relative_to),
// else the target's distance from the chain's start; holds and absolute root positions are not
// checked.
inline constexpr double kFarFactor = 4.0;
std::vector<std::string> FarTargets(const figure::Figure& figure,
                                    const constraints::ConstraintSet& resolved);

// Runs one edit: Validate() (a UsageError with its message when it fails), resolves the
// constraints on the clip (constraints::ResolveOnClip), then options.k, then checks them against
// it. Throws InputError (constraints that do not fit the clip, a chain the rig cannot be solved
// on: the message names the clip and the joint) and ResourceError; an unmet constraint is not an
// error (Outcome).
Outcome Run(const Request& request);

// "5 of 5 constraints met, 0 unreachable, worst error 5.73e-14, 83 of 150 frames changed" (with
// ", 2 limited" after "unreachable" when a limit held some off): the command line's summary
// without the output's name and the time.
std::string Summary(const Outcome& outcome);
// One line per unmet constraint, naming what failed against its tolerance:
// "constraints[2] (right_hand at frame 60) not met: limited: position off by 6.19e-15 (within
// 0.0368), orientation off by 55.1 deg (more than 0.0001 deg)".
std::vector<std::string> UnmetMessages(const Outcome& outcome);
// The same line for every constraint, met or not (what -v prints).
std::vector<std::string> ConstraintMessages(const Outcome& outcome);

}  // namespace mwarp::edit
