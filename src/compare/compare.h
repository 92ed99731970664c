// Two clips compared frame by frame: the job behind `mwarp diff`.
//
// What is compared, on every frame f of A and B (both read with A's position-channel reading, so a
// difference is one of motion, not of interpretation; skeleton.h):
// - structure: joints, parents, channels, frame count and frame time (bvh::StructureDifferences).
//   Clips whose structure differs are not compared further and are "different".
// - positions: the world position of every joint's origin and of every End Site, world frame, file
//   units (skeleton.h ComputePose, Pose::EndSite). The distance is |p_A - p_B|.
// - angles: every joint's world orientation world_R_joint. The angle is that of the relative turn
//   world_R_A^T * world_R_B, in degrees in [0, 180], computed as atan2(|vee(M - M^T)| / 2,
//   (trace M - 1) / 2), exact near 0 (an arccos of the trace would lose half the digits). A joint
//   turned about its own bone (a wrist twist) moves no position and is seen only here.
// - channels (only with Options::channels): each channel value, |v_A - v_B|, in degrees for
//   rotation channels and file units for position channels. Two Euler branches of one rotation
//   (e.g. (180, 0, 180) and (0, 180, 0)) differ here but not in angle, which is why it is optional.
// A frame differs in a measure when its largest value there is > 0, and is beyond the tolerance
// when it is larger than that measure's tolerance (NaN counts as beyond). The clips are the same
// when the structure is the same and no frame is beyond a tolerance in any compared measure.
//
// Size: Height() states positions against the figure's height (figure.h measures) where its roles
// map, else the largest extent of its frame-0 joint origins, else 1.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "figure/figure.h"

namespace mwarp::compare {

// Default angle tolerance, degrees: a millionth of a degree, far above the double round-off of FK
// (~1e-12 degrees) and below what any edit turns; a clip written with six decimals per rotation
// channel (moving each by up to 5e-7 degrees) may exceed it, give --angle-tolerance then.
inline constexpr double kDefaultAngleToleranceDegrees = 1e-6;
// Default position tolerance, as a share of Height(): 1e-9 (double FK round-off is ~1e-13 of it).
inline constexpr double kDefaultToleranceShare = 1e-9;
// How many frames Outcome lists per measure, largest first.
inline constexpr std::size_t kWorstFrames = 5;

struct Options {
  // Largest distance between the same joint's (or End Site's) world positions that counts as the
  // same. File units, >= 0. Default (nullopt): kDefaultToleranceShare x Height(A).
  std::optional<double> tolerance;
  // Largest angle between the same joint's world orientations that counts as the same. Degrees,
  // >= 0. Default kDefaultAngleToleranceDegrees.
  double angle_tolerance_degrees = kDefaultAngleToleranceDegrees;
  // Also compare the channel values: rotation channels against angle_tolerance_degrees, position
  // channels against the position tolerance. Default off.
  bool channels = false;

  // "" when valid, else the first broken rule as "key: expected ..., found ...":
  // 1. tolerance, when set, is a finite number >= 0;
  // 2. angle_tolerance_degrees is a finite number >= 0.
  std::string Validate() const;
};

// One frame's largest difference in one measure: where, and how large.
struct Worst {
  int frame = 0;
  // Joint index (file order). For channels: the channel index into a frame's values.
  int index = 0;
  bool end_site = false;  // positions: the joint's End Site rather than its origin
  double value = 0.0;     // distance (file units), angle (degrees) or channel difference
};

// One measure over all frames.
struct Measure {
  double tolerance = 0.0;            // file units or degrees (as the measure)
  std::size_t frames_differing = 0;  // frames whose largest value is > 0
  std::size_t frames_beyond = 0;     // frames whose largest value is > tolerance (or NaN)
  double max = 0.0;                  // largest value over all frames (NaN if any)
  std::vector<Worst> worst;          // up to kWorstFrames frames, largest first (ties: earlier)
};

struct Outcome {
  std::vector<std::string> structure;  // empty when the clips can be compared frame by frame
  int frames = 0;                      // frames compared (0 when the structure differs)
  double height = 1.0;                 // Height(A), file units
  Measure positions;                   // joint origins and End Sites, file units
  Measure angles;                      // joint world orientations, degrees
  // Set with Options::channels: the rotation channels (degrees) and the position channels (file
  // units); Worst::index is the channel's index into a frame's values.
  std::optional<Measure> rotation_channels;
  std::optional<Measure> position_channels;
  bool same = false;
};

// What a Worst names: "Head" or "Head End Site" (positions, angles); "Head Xrotation" (channels).
std::string JointLabel(const bvh::Clip& a, const Worst& w);
std::string ChannelLabel(const bvh::Clip& a, const Worst& w);

// The size differences are stated against (see the header comment).
double Height(const figure::Figure& figure);

// Compares `b` with A (the figure's clip). Requires options.Validate() to be empty (asserted).
Outcome Run(const figure::Figure& a, const bvh::Clip& b, const Options& options);

// The outcome as `mwarp diff` prints it: text, one line per measure and its worst frames, then
// "same within tolerance" or "different"; or one JSON object (keys in the README's diff section).
std::string Text(const bvh::Clip& a, const Outcome& outcome);
std::string Json(const bvh::Clip& a, const bvh::Clip& b, const Outcome& outcome);

}  // namespace mwarp::compare
