// What the tests of tests/retarget share. An independent FK (Eigen rotations
// composed per channel from the parsed numbers, not skeleton::ComputePose), the target file as
// the issue gives it (a clip's HIERARCHY plus one frame), a clip cut to its first frames, and a
// run of retarget::Run on two texts.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bvh/bvh.h"
#include "core/types.h"
#include "figure/roles.h"
#include "retarget/retarget.h"
#include "skeleton/skeleton.h"

namespace mwarp::retarget::testing {

// World positions of every joint and End Site of one frame. A joint's translation is its position
// channels where it has them (absolute: every rig the tests use has root OFFSETs of zero, and
// Bandai's position channels equal its OFFSETs), else its OFFSET; its rotation the product of its
// rotation channels in the listed order (intrinsic, column vectors).
struct Fk {
  std::vector<Vec3> joint;     // per joint
  std::vector<Vec3> end;       // per joint: its End Site (its own position when it has none)
  std::vector<Mat3> rotation;  // per joint, world
};

inline Fk ForwardKinematics(const bvh::Clip& clip, std::span<const double> values) {
  const std::size_t n = clip.joints.size();
  Fk fk;
  fk.joint.resize(n);
  fk.end.resize(n);
  fk.rotation.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const bvh::Joint& joint = clip.joints[j];
    Vec3 t = joint.offset;
    Mat3 r = Mat3::Identity();
    bool positions = false;
    for (std::size_t c = 0; c < joint.channels.size(); ++c) {
      const double v = values[static_cast<std::size_t>(joint.first_channel) + c];
      const bvh::Channel ch = joint.channels[c];
      const int axis = bvh::AxisOf(ch);
      if (bvh::IsRotation(ch)) {
        r = r * Eigen::AngleAxisd(v * kDegToRad, Vec3::Unit(axis)).toRotationMatrix();
      } else {
        if (!positions) t = Vec3::Zero();
        positions = true;
        t[axis] = v;
      }
    }
    if (joint.parent == kNoParent) {
      fk.joint[j] = t;
      fk.rotation[j] = r;
    } else {
      const std::size_t p = static_cast<std::size_t>(joint.parent);
      fk.joint[j] = fk.joint[p] + fk.rotation[p] * t;
      fk.rotation[j] = fk.rotation[p] * r;
    }
    fk.end[j] = joint.has_end_site ? Vec3(fk.joint[j] + fk.rotation[j] * joint.end_site_offset)
                                   : fk.joint[j];
  }
  return fk;
}

inline std::vector<Fk> AllFrames(const bvh::Clip& clip) {
  std::vector<Fk> out;
  out.reserve(static_cast<std::size_t>(clip.num_frames));
  for (int f = 0; f < clip.num_frames; ++f) out.push_back(ForwardKinematics(clip, clip.Frame(f)));
  return out;
}

// `clip`'s text with only frames [0, frames) (its "Frames:" number replaced), or only frame
// `only` when it is >= 0.
inline std::string Cut(const bvh::Clip& clip, int frames, int only = -1) {
  const std::size_t body = clip.frame_lines.front().begin;
  std::string head = clip.text.substr(0, body);
  const std::size_t at = head.find("Frames:");
  std::size_t digits = at + 7;
  while (digits < head.size() && (head[digits] == ' ' || head[digits] == '\t')) ++digits;
  std::size_t end = digits;
  while (end < head.size() && std::isdigit(static_cast<unsigned char>(head[end]))) ++end;
  head.replace(digits, end - digits, std::to_string(only >= 0 ? 1 : frames));
  if (only >= 0) {
    const bvh::LineSpan& l = clip.frame_lines[static_cast<std::size_t>(only)];
    const std::size_t stop = static_cast<std::size_t>(only) + 1 < clip.frame_lines.size()
                                 ? clip.frame_lines[static_cast<std::size_t>(only) + 1].begin
                                 : clip.text.size();
    return head + clip.text.substr(l.begin, stop - l.begin);
  }
  const std::size_t stop = static_cast<std::size_t>(frames) < clip.frame_lines.size()
                               ? clip.frame_lines[static_cast<std::size_t>(frames)].begin
                               : clip.text.size();
  return head + clip.text.substr(body, stop - body);
}

// The target file of the issue: `clip`'s HIERARCHY and its frame 0, never its motion.
inline bvh::Clip TargetOf(const bvh::Clip& clip, const std::string& name) {
  return bvh::Parse(Cut(clip, 1, 0), name);
}

// The rest-pose height of a clip by the FK above: the extent of its joints and End Sites along
// `up` (0 X, 1 Y, 2 Z) with every rotation channel zero and position channels of frame 0.
inline double RestHeight(const bvh::Clip& clip, int up) {
  std::vector<double> v(clip.Frame(0).begin(), clip.Frame(0).end());
  for (const bvh::Joint& j : clip.joints) {
    for (std::size_t c = 0; c < j.channels.size(); ++c) {
      if (bvh::IsRotation(j.channels[c])) v[static_cast<std::size_t>(j.first_channel) + c] = 0;
    }
  }
  const Fk fk = ForwardKinematics(clip, v);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t j = 0; j < fk.joint.size(); ++j) {
    for (const Vec3& p : {fk.joint[j], fk.end[j]}) {
      lo = std::min(lo, p[up]);
      hi = std::max(hi, p[up]);
    }
  }
  return hi - lo;
}

// The joints below `joint` (itself included), by the parse's parents.
inline std::vector<int> Below(const bvh::Clip& clip, int joint) {
  std::vector<int> out{joint};
  for (std::size_t j = static_cast<std::size_t>(joint) + 1; j < clip.joints.size(); ++j) {
    if (std::find(out.begin(), out.end(), clip.joints[j].parent) != out.end()) {
      out.push_back(static_cast<int>(j));
    }
  }
  return out;
}

// The lowest point of a foot (the ankle, the joints below it and their End Sites) along `up`.
inline double FootLow(const Fk& fk, const std::vector<int>& foot, int up) {
  double low = std::numeric_limits<double>::infinity();
  for (int j : foot) {
    low = std::min(
        {low, fk.joint[static_cast<std::size_t>(j)][up], fk.end[static_cast<std::size_t>(j)][up]});
  }
  return low;
}

inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(at);
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (at - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

inline double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

// Degrees between two directions.
inline double AngleDeg(const Vec3& a, const Vec3& b) {
  const double c = a.normalized().dot(b.normalized());
  return std::acos(std::clamp(c, -1.0, 1.0)) * kRadToDeg;
}

}  // namespace mwarp::retarget::testing
