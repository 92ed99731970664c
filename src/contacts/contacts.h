// Foot contacts found in a clip: when each foot (and each toe, where the rig has toe joints) rests
// on the ground, where, and on what ground.
//
// Parts: left_foot / right_foot are the ankle joints (roles left_ankle / right_ankle, the joints
// constraints.h's left_foot / right_foot effectors move); left_toe / right_toe are each ankle's
// first child joint (ToeBase, Toes_L, ...), present only where the ankle has a child joint (an
// ankle that ends in an End Site has no toe part).
//
// Frames: world frame of the clip, file units, by the FK of skeleton.h. The up axis is
// figure::Measure's (the world axis, with sign, nearest head - feet at frame 0); "height" is the
// coordinate along it (p . up).
//
// Detection, per part p and frame f:
//  - h_p(f) = p's height; v_p(f) = |p(f + w) - p(f - w)| / (2 w frame_time), the central
//    difference over w = max(1, round(kSpeedWindow / frame_time)) frames (clamped at the clip's
//    ends), in file units per second.
//  - rest_p(f): the kRestPercentile-th percentile of p's heights within kRestWindow seconds of
//    f (robust to a stray frame, e.g. a T-pose first frame): the part's level on the floor near f,
//    following a floor that is not level (capture floors tilt by a few cm over a walk), each side
//    its own (markers sit differently on the two feet). A foot held still in the air for most of a
//    window would be taken for resting: such clips need a lower height_share.
//  - f is a contact frame of p when h_p(f) - rest_p(f) <= height_threshold and v_p(f) <=
//    speed_threshold, with height_threshold = height_share x figure height and speed_threshold =
//    speed_share x figure height per second (figure height: figure::Measure at frame 0), so the
//    same defaults work in CMU units, cm, inches or metres and at any frame rate.
//  - Runs of contact frames separated by gaps of at most max_gap seconds are joined; runs shorter
//    than min_duration seconds are dropped.
// Each span records its first and last frame (inclusive), its calmest frame (least speed; the
// earliest of equals) and the part's world position and orientation there (the planted pose), and
// the ground it found: the lowest height over the span of the foot's lowest point (the ankle, its
// descendants and their End Sites).
// Ground: a plane perpendicular to up at height `ground.height` = the median of the contacts'
// ground heights (0 contacts: the kRestPercentile-th percentile of the feet's lowest points), and
// the spread of the per-contact heights (max - min), which says how far from flat it is.
//
// Deterministic: the same clip and options give the same result bit for bit.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bvh/bvh.h"
#include "core/types.h"
#include "figure/figure.h"
#include "figure/roles.h"
#include "skeleton/skeleton.h"

namespace mwarp::contacts {

enum class Part : int { kLeftFoot, kRightFoot, kLeftToe, kRightToe };
inline constexpr int kNumParts = 4;
// "left_foot", "right_foot", "left_toe", "right_toe".
std::string_view PartName(Part p);

// Half-width of the speed's central difference, seconds (one frame at 30 fps, four at 120 fps:
// at 120 fps a one-frame difference is mostly marker jitter).
inline constexpr double kSpeedWindow = 1.0 / 30.0;
// Half-width of the window the resting level is taken in (rest_p above), seconds.
inline constexpr double kRestWindow = 1.5;
// Percentile of heights taken as a resting level (and as the ground of a clip without contacts).
inline constexpr double kRestPercentile = 10.0;

// Upper bounds of Options (beyond them a threshold means nothing: ten figure heights above the
// ground, a thousand per second, a day).
inline constexpr double kMaxHeightShare = 10;
inline constexpr double kMaxSpeedShare = 1000;
inline constexpr double kMaxSeconds = 86400;

struct Options {
  // Height above the part's resting level, share of the figure's height. Default 0.03 (5 cm on a
  // 170 cm figure). In (0, kMaxHeightShare].
  double height_share = 0.03;
  // Speed, share of the figure's height per second. Default 0.5 (85 cm/s on a 170 cm figure; a
  // planted ankle moves a few cm/s, plus mocap jitter, a swinging one about 2-4 m/s). In (0,
  // kMaxSpeedShare].
  double speed_share = 0.5;
  // Shortest contact kept, seconds. Default 0.05. In [0, kMaxSeconds].
  double min_duration = 0.05;
  // Longest gap inside one contact, seconds. Default 0.04. In [0, kMaxSeconds].
  double max_gap = 0.04;
  // The failure message, or "" when valid (the range in it): 1. height_share in (0,
  // kMaxHeightShare]; 2. speed_share in (0, kMaxSpeedShare]; 3. min_duration in [0, kMaxSeconds];
  // 4. max_gap in [0, kMaxSeconds]. NaN fails each.
  std::string Validate() const;
};

struct Contact {
  Part part = Part::kLeftFoot;
  int joint = 0;                   // the part's joint
  int start = 0, end = 0;          // first and last frame, inclusive
  int calm_frame = 0;              // the span's least-speed frame
  Vec3 position = Vec3::Zero();    // world, file units: the joint at calm_frame
  Quat orientation;                // world_R_joint at calm_frame, unit, w >= 0
  double ground_height = 0;        // lowest foot point over the span, along up
  double height_above_ground = 0;  // position . up - ground_height
};

struct Ground {
  Vec3 up = Vec3::UnitY();  // unit world axis
  std::string up_label = "+Y";
  double height = 0;  // the plane, along up, file units
  double spread = 0;  // max - min of the contacts' ground heights (0 without contacts)
};

struct Result {
  Options options;
  double figure_height = 0;     // file units (figure::Measure at frame 0)
  double frame_time = 0;        // seconds
  double height_threshold = 0;  // file units
  double speed_threshold = 0;   // file units per second
  Ground ground;
  std::vector<Part> parts;        // the parts the rig has, in Part order
  std::vector<Contact> contacts;  // ordered by start frame, then Part
  // Per part (index = Part), the resting level rest_p(f) of every frame (empty for parts the rig
  // lacks).
  std::vector<double> rest[kNumParts];
};

// The world positions of a foot's points: the ankle joint `ankle`, every joint below it and
// their End Sites, in that order (depth-first from the ankle), from a pose of the skeleton.
std::vector<Vec3> FootPoints(const skeleton::Skeleton& s, int ankle, const skeleton::Pose& pose);

// The part's joint, or -1 (unmapped ankle; no toe joint).
int PartJoint(const skeleton::Skeleton& s, const figure::RoleMap& map, Part p);

// Finds the contacts of a decoded clip. Throws InputError(clip.source, 0, 0, ...) when the ankles
// are not mapped or the clip has no frames, and for options that fail Validate().
Result Find(const figure::Figure& figure, const Options& options);

// Per frame, whether `part` is in contact (1) or not (0), from the result's spans.
std::vector<std::uint8_t> Mask(const Result& r, Part part, int num_frames);

// `mwarp contacts --json`: {"clip", "frame_time", "figure_height", "thresholds": {...},
// "ground": {"model": "plane", "up_axis", "up", "height", "spread"}, "contacts": [{"effector",
// "joint", "start", "end", "calm_frame", "position", "quaternion" [w, x, y, z],
// "ground_height", "height_above_ground"}, ...]}. Numbers in shortest round-trip form.
std::string ToJson(const Result& r, const skeleton::Skeleton& s, const std::string& clip_name);
// `--csv`: one row per contact with a header line (effector,joint,start,end,calm_frame,x,y,z,
// qw,qx,qy,qz,ground_height,height_above_ground).
std::string ToCsv(const Result& r, const skeleton::Skeleton& s);

// ---- `mwarp contacts` as a job ----

struct Request {
  const bvh::Clip* clip = nullptr;             // decoded; not owned. Required.
  std::optional<figure::RoleOverrides> roles;  // --roles; nullopt = none
  std::string roles_source;
  std::optional<skeleton::PositionMode> position_channels;  // nullopt = detected
  Options options;
  // The failure message, or "" when valid: options.Validate(), then a decoded clip is given.
  std::string Validate() const;
};

struct Outcome {
  std::shared_ptr<const figure::Figure> figure;  // the clip's (ToJson and ToCsv take its skeleton)
  Result result;
};

// Validate() (a UsageError with its message when it fails), the clip's figure, then Find.
Outcome Run(const Request& request);

}  // namespace mwarp::contacts
