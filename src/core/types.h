// mwarp core types: Eigen aliases and constants shared by every module.
//
// Conventions (the whole project):
// - Angles are degrees on disk (BVH channels, constraint JSON) and radians in memory, except
//   where a name ends in _deg.
// - Lengths are in the clip's own file units (CMU units, cm, inches, metres ...), never converted.
// - Frames are 0-based. All math is double precision.
// - Rotations act on column vectors: p_world = world_R_joint * p_joint. A name like parent_R_child
//   reads "maps child coordinates into parent coordinates".
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <numbers>

namespace mwarp {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// Index of a joint's parent for the root.
inline constexpr int kNoParent = -1;

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegToRad = std::numbers::pi / 180.0;
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// An index or a count that is >= 0 (a joint, a frame, a channel) as a container's size_t.
constexpr std::size_t U(std::int64_t i) { return static_cast<std::size_t>(i); }

}  // namespace mwarp
