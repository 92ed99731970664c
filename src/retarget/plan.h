// Internal to src/retarget: the plan of a retarget in indices (the map's decisions resolved on the
// two skeletons, plus the constants they imply: alignments, chords, profiles, the hips'
// placement), the transfer of one frame, the resampling of a clip, and the writing of the output's
// text. retarget.h states the conventions.
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bvh/bvh.h"
#include "contacts/contacts.h"
#include "core/types.h"
#include "figure/figure.h"
#include "retarget/retarget.h"
#include "skeleton/skeleton.h"

namespace mwarp::retarget::detail {

// One side's reference pose: its values (a frame of the file's layout) and its FK.
struct Reference {
  PoseRecord record;
  std::vector<double> values;
  skeleton::Pose pose;
};

// A source segment's bend (a flexible segment): the rotation of each bone relative to the
// segment's first joint, placed at its midpoint's share of the segment's length (retarget.h).
// joint[i] = -1 stands for the first joint itself (the identity).
struct Profile {
  int start = -1;          // source joint of the segment's first role
  std::vector<double> at;  // ascending, in [0, 1]
  std::vector<int> joint;  // source joint whose change relative to `start` is the sample
};

// How one target joint is driven (retarget.h Rule), in indices.
struct JointPlan {
  Rule rule = Rule::kKept;
  int source = -1;       // hub, limb, end, paired: the source joint
  int source_next = -1;  // limb: the source joint of the next role (the chord's end)
  int anchor = -1;       // flexible, twist, rigid: the target joint of the segment's first role
  int anchor_next = -1;  // twist: the target joint of the segment's next role
  int profile = -1;      // flexible: index into Plan::profiles
  double share = 0.0;    // flexible: place c; twist: share w
  Mat3 align = Mat3::Identity();  // A_k (target world)
  Vec3 chord = Vec3::UnitY();     // limb and twist: c_s(ref), unit, target axes
  bool settable = false;          // the joint has three distinct rotation channels
};

struct Plan {
  Map map;  // the decisions by name (what --write-map writes)
  std::array<int, figure::kNumRoles> source_roles{}, target_roles{};
  Reference source_ref, target_ref;
  Mat3 axes = Mat3::Identity();  // C: source world -> target world
  Vec3 source_up = Vec3::UnitY(), target_up = Vec3::UnitY();
  double s_h = 1.0, s_v = 1.0;
  std::string scale_reason;
  std::vector<JointPlan> joints;  // per target joint
  std::vector<Profile> profiles;
  // The hips: the target's hips joint, the joint whose translation places it (-1: none can),
  // the hip joints' midpoint in the hips joint's frame (target), the source's hip joints.
  int hips = -1, placer = -1;
  Vec3 hips_mid_local = Vec3::Zero();
  int source_left_hip = -1, source_right_hip = -1;
  // A paired target root above the hips, placed where the source's (scaled) is; -1 if none.
  int paired_root = -1;
  // Source and target have the same joints, parents, OFFSETs and channels: Euler branches follow
  // the source's values and values within kSameValue of the source's are the source's.
  bool same_skeleton = false;
  std::vector<std::string> kept;           // target joints kept from the target's pose, file order
  std::vector<std::string> unused_source;  // source joints no target joint reads, file order
};

// The plan of a retarget of `source` onto `target` (the figures of the two files), decided or, with
// `map`, read from it (InputError naming the file and the joint when it does not fit).
Plan MakePlan(const Request& request, const figure::Figure& source, const figure::Figure& target);

// Scale(C x): a source world point or vector in the target's world (retarget.h Root).
Vec3 ToTarget(const Plan& plan, const Vec3& x_source);

// The target's values (Clip::values layout) of one frame, from the source's pose at that frame and
// (same skeleton) its values. `reference` is the Euler reference (the frame written before, or the
// target's reference values); `out` holds the target's reference values on entry for the kept
// joints.
void TransferFrame(const Plan& plan, const figure::Figure& source, const figure::Figure& target,
                   const skeleton::Pose& source_pose, std::span<const double> source_values,
                   std::span<const double> reference, std::span<double> out);

// The source's motion resampled at `frame_time` (retarget.h Frame rate): the values of
// floor(duration / frame_time) + 1 frames.
std::vector<double> Resample(const skeleton::Skeleton& s, const bvh::Clip& clip, double frame_time);

// ---- Output text ----

// How a file writes its frame lines: the white space around and between the numbers (of its first
// frame line), and their notation: fixed with `digits` decimals ("%.4f" CMU), general with `digits`
// significant digits ("%g": Daz's "9.96433 -0.00125238 2.18715e-15"), or shortest round trip.
struct NumberStyle {
  enum class Notation { kFixed, kGeneral, kShortest };
  Notation notation = Notation::kShortest;
  int digits = 0;
  std::string lead, separator = " ", trail;
  std::string eol = "\n";
  bool final_eol = true;  // the file ends with a line ending
};
// The style of `clip`'s frame lines (the first 20 decide the notation: an exponent anywhere, or
// fixed numbers of unequal decimals, make it general with the most significant digits seen; else
// fixed with the most decimals seen; a file of integers only, or no frames: shortest).
NumberStyle StyleOf(const bvh::Clip& clip);
// `v` as `style` writes it, and the double that text reads back as.
std::string FormatNumber(const NumberStyle& style, double v);
double ReadBack(const NumberStyle& style, double v);

// A BVH text: `layout`'s bytes up to its first frame line with the Frames and Frame Time numbers
// replaced by `frames` and `frame_time` (text), then one line per frame of `values`. Where
// `same_lines` is given (a clip of the same layout), a frame whose values are bitwise its frame's
// is written as that clip's line, and every frame line it has ends as its line does (its own LF or
// CRLF, and after its last line the rest of its text). `digits` (empty, or one per frame) gives a
// frame more digits than the style's (-1: the style's; kShortestDigits: shortest).
inline constexpr int kShortestDigits = 100;
std::string WriteText(const bvh::Clip& layout, int frames, std::string_view frame_time,
                      std::span<const double> values, const NumberStyle& style,
                      const bvh::Clip* same_lines = nullptr, std::span<const int> digits = {});
// `style` with `digits` (-1: as it is; kShortestDigits: shortest).
NumberStyle WithDigits(const NumberStyle& style, int digits);

// ---- Measures and report ----

// One key on a target ankle (a frame of a source contact).
struct Hold {
  int frame = 0;
  int side = 0;     // 0 left, 1 right
  int contact = 0;  // index into contacts::Result::contacts
  Vec3 target = Vec3::Zero();
};

// What the measures and the report read of a run.
struct Written {
  const Request* request = nullptr;
  const Plan* plan = nullptr;
  const figure::Figure* source = nullptr;  // the source's motion as retargeted (resampled or not)
  const figure::Figure* output = nullptr;  // the written clip read back, the target's roles
  // The figure whose anatomy (its hinges, measured from its motion: figure.h) the limits pass and
  // the holds' edit held the limits in: the transferred motion's. The output's limits are measured
  // in it too, so that a limit the edit held is measured as the edit measured it (the output's own
  // motion, with its legs moved by the holds, would estimate the knee hinges, and so the hip
  // twists, a little otherwise).
  const figure::Figure* limits_anatomy = nullptr;
  const contacts::Result* found = nullptr;
  double ground_source = 0, ground_target = 0;
  std::vector<Hold> holds;
  std::vector<std::vector<std::string>> held;  // per written frame: limits held by the transfer
  std::array<double, 2> leg{};  // target leg lengths (hip -> knee -> ankle), [0] left
  std::string frame_time;       // as written
  std::string resampling;       // how (retarget.h Frame rate), in words
  bool edited = false;
  int edit_keys = 0, edit_frames_changed = 0;
};
// Fills out's contacts, feet, effectors, limits and summary from FK of the written clip.
void Measure(const Written& w, Outcome* out);
std::string ReportJson(const Written& w, const Outcome& out);
std::string ReportCsv(const Written& w, const Outcome& out);
std::string SummaryLine(const Written& w, const Outcome& out);
// The frame time of `clip` as its file writes it ("0.0083333", ".0083333").
std::string FrameTimeText(const bvh::Clip& clip);

}  // namespace mwarp::retarget::detail
