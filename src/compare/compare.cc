// Two clips compared frame by frame (compare.h).
#include "compare/compare.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "skeleton/skeleton.h"

namespace mwarp::compare {

namespace {

constexpr double kDegreesPerRadian = 57.29577951308232;

// Angle of the turn from world_R_a to world_R_b, degrees in [0, 180] (compare.h).
double AngleDegrees(const Mat3& world_R_a, const Mat3& world_R_b) {
  const Mat3 m = world_R_a.transpose() * world_R_b;
  const Vec3 axis_sin(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
  const double s = 0.5 * axis_sin.norm();
  const double c = 0.5 * (m.trace() - 1.0);
  return std::atan2(s, c) * kDegreesPerRadian;
}

// Per-frame largest values of one measure, folded into a Measure.
class Accumulator {
 public:
  explicit Accumulator(double tolerance) { measure_.tolerance = tolerance; }
  // Starts frame f.
  void Begin(int f) { frame_ = {f, 0, false, 0.0}; }
  void Add(int index, bool end_site, double value) {
    if (value > frame_.value || (std::isnan(value) && !std::isnan(frame_.value))) {
      frame_ = {frame_.frame, index, end_site, value};
    }
  }
  // Ends the frame.
  void End() {
    const double v = frame_.value;
    if (!(v == 0.0)) ++measure_.frames_differing;
    if (!(v <= measure_.tolerance)) ++measure_.frames_beyond;
    if (std::isnan(v)) {
      measure_.max = v;
    } else if (!std::isnan(measure_.max)) {
      measure_.max = std::max(measure_.max, v);
    }
    if (!(v == 0.0)) frames_.push_back(frame_);
  }
  Measure Finish() {
    // Largest first, NaN before all; ties keep the earlier frame.
    std::stable_sort(frames_.begin(), frames_.end(), [](const Worst& x, const Worst& y) {
      if (std::isnan(x.value) || std::isnan(y.value)) {
        return std::isnan(x.value) && !std::isnan(y.value);
      }
      return x.value > y.value;
    });
    if (frames_.size() > kWorstFrames) frames_.resize(kWorstFrames);
    measure_.worst = frames_;
    return measure_;
  }

 private:
  Measure measure_;
  Worst frame_;
  std::vector<Worst> frames_;
};

std::string Num(double v) { return fmt::format("{:.3g}", v); }

nlohmann::ordered_json MeasureJson(const Measure& m, const char* tolerance_key,
                                   const char* value_key,
                                   const std::function<std::string(const Worst&)>& label,
                                   const char* label_key) {
  nlohmann::ordered_json j;
  j[tolerance_key] = m.tolerance;
  j["frames_differing"] = m.frames_differing;
  j["frames_beyond_tolerance"] = m.frames_beyond;
  j["max"] = m.max;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Worst& w : m.worst) {
    list.push_back({{"frame", w.frame}, {label_key, label(w)}, {value_key, w.value}});
  }
  j["worst_frames"] = list;
  return j;
}

}  // namespace

std::string Options::Validate() const {
  if (tolerance && !(std::isfinite(*tolerance) && *tolerance >= 0.0)) {
    return fmt::format("tolerance: expected a finite number >= 0, found {}", *tolerance);
  }
  if (!(std::isfinite(angle_tolerance_degrees) && angle_tolerance_degrees >= 0.0)) {
    return fmt::format("angle-tolerance: expected a finite number >= 0, found {}",
                       angle_tolerance_degrees);
  }
  return "";
}

std::string JointLabel(const bvh::Clip& a, const Worst& w) {
  const std::string& name = a.joints[static_cast<std::size_t>(w.index)].name;
  return w.end_site ? name + " End Site" : name;
}

std::string ChannelLabel(const bvh::Clip& a, const Worst& w) {
  for (const bvh::Joint& j : a.joints) {
    const int k = w.index - j.first_channel;
    if (k >= 0 && k < static_cast<int>(j.channels.size())) {
      return j.name + " " + std::string(bvh::ChannelName(j.channels[static_cast<std::size_t>(k)]));
    }
  }
  return "channel " + std::to_string(w.index);
}

double Height(const figure::Figure& figure) {
  const bvh::Clip& clip = figure.clip();
  const skeleton::Skeleton& skel = figure.skeleton();
  if (clip.num_frames == 0 || skel.size() == 0) return 1.0;
  if (figure.roles().Missing().empty()) {
    const double h = figure.measures().height;
    if (h > 0.0) return h;
  }
  skeleton::Pose pose;
  skeleton::ComputePose(skel, clip.Frame(0), &pose);
  Vec3 lo = pose.p_world[0], hi = pose.p_world[0];
  for (const Vec3& p : pose.p_world) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).maxCoeff();
  return extent > 0.0 && std::isfinite(extent) ? extent : 1.0;
}

Outcome Run(const figure::Figure& fa, const bvh::Clip& b, const Options& options) {
  MWARP_ASSERT(options.Validate().empty(), "compare::Run: options must be valid");
  const bvh::Clip& a = fa.clip();
  Outcome out;
  out.structure = bvh::StructureDifferences(a, b);
  out.height = Height(fa);
  const double tolerance = options.tolerance.value_or(kDefaultToleranceShare * out.height);
  Accumulator positions(tolerance);
  Accumulator angles(options.angle_tolerance_degrees);
  Accumulator rotation_channels(options.angle_tolerance_degrees);
  Accumulator position_channels(tolerance);
  if (out.structure.empty()) {
    out.frames = a.num_frames;
    const skeleton::Skeleton& sa = fa.skeleton();
    const skeleton::Skeleton sb(b, sa.policy());
    skeleton::Pose pa, pb;
    for (int f = 0; f < a.num_frames; ++f) {
      const std::span<const double> va = a.Frame(f), vb = b.Frame(f);
      skeleton::ComputePose(sa, va, &pa);
      skeleton::ComputePose(sb, vb, &pb);
      positions.Begin(f);
      angles.Begin(f);
      for (int j = 0; j < sa.size(); ++j) {
        const std::size_t u = static_cast<std::size_t>(j);
        positions.Add(j, false, (pa.p_world[u] - pb.p_world[u]).norm());
        if (sa.joint(j).has_end_site) {
          positions.Add(j, true, (pa.EndSite(sa, j) - pb.EndSite(sb, j)).norm());
        }
        angles.Add(j, false, AngleDegrees(pa.world_R_joint[u], pb.world_R_joint[u]));
      }
      positions.End();
      angles.End();
      if (options.channels) {
        rotation_channels.Begin(f);
        position_channels.Begin(f);
        for (const bvh::Joint& joint : a.joints) {
          for (std::size_t k = 0; k < joint.channels.size(); ++k) {
            const int c = joint.first_channel + static_cast<int>(k);
            const std::size_t cu = static_cast<std::size_t>(c);
            const double d = std::abs(va[cu] - vb[cu]);
            (bvh::IsRotation(joint.channels[k]) ? rotation_channels : position_channels)
                .Add(c, false, d);
          }
        }
        rotation_channels.End();
        position_channels.End();
      }
    }
  }
  out.positions = positions.Finish();
  out.angles = angles.Finish();
  bool same =
      out.structure.empty() && out.positions.frames_beyond == 0 && out.angles.frames_beyond == 0;
  if (options.channels) {
    out.rotation_channels = rotation_channels.Finish();
    out.position_channels = position_channels.Finish();
    same = same && out.rotation_channels->frames_beyond == 0 &&
           out.position_channels->frames_beyond == 0;
  }
  out.same = same;
  return out;
}

std::string Text(const bvh::Clip& a, const Outcome& o) {
  std::string out;
  for (const std::string& s : o.structure) out += "structure: " + s + "\n";
  if (o.structure.empty()) {
    const Measure& p = o.positions;
    out += fmt::format(
        "positions: {} of {} frames differ, {} beyond the tolerance {} ({} of the height {:.6g}); "
        "largest distance {} ({} of the height)\n",
        p.frames_differing, o.frames, p.frames_beyond, Num(p.tolerance),
        Num(p.tolerance / o.height), o.height, Num(p.max), Num(p.max / o.height));
    for (const Worst& w : p.worst) {
      out += fmt::format("  frame {}: {} off by {}\n", w.frame, JointLabel(a, w), Num(w.value));
    }
    const Measure& r = o.angles;
    out += fmt::format(
        "angles: {} of {} frames differ, {} beyond the tolerance {} degrees; largest angle {} "
        "degrees\n",
        r.frames_differing, o.frames, r.frames_beyond, Num(r.tolerance), Num(r.max));
    for (const Worst& w : r.worst) {
      out += fmt::format("  frame {}: {} turned by {} degrees\n", w.frame, JointLabel(a, w),
                         Num(w.value));
    }
    auto channels = [&](const char* what, const Measure& m, const char* unit) {
      out += fmt::format(
          "{} channels: {} of {} frames differ, {} beyond the tolerance {}{}; largest difference "
          "{}{}\n",
          what, m.frames_differing, o.frames, m.frames_beyond, Num(m.tolerance), unit, Num(m.max),
          unit);
      for (const Worst& w : m.worst) {
        out += fmt::format("  frame {}: {} off by {}{}\n", w.frame, ChannelLabel(a, w),
                           Num(w.value), unit);
      }
    };
    if (o.rotation_channels) channels("rotation", *o.rotation_channels, " degrees");
    if (o.position_channels) channels("position", *o.position_channels, "");
  }
  out += o.same ? "same within tolerance\n" : "different\n";
  return out;
}

std::string Json(const bvh::Clip& a, const bvh::Clip& b, const Outcome& o) {
  auto joint = [&](const Worst& w) { return JointLabel(a, w); };
  auto channel = [&](const Worst& w) { return ChannelLabel(a, w); };
  nlohmann::ordered_json j;
  j["a"] = a.source;
  j["b"] = b.source;
  j["structure"] = o.structure;
  j["frames"] = o.frames;
  j["height"] = o.height;
  nlohmann::ordered_json positions =
      MeasureJson(o.positions, "tolerance", "distance", joint, "joint");
  positions["max_share_of_height"] = o.positions.max / o.height;
  j["positions"] = positions;
  j["angles"] = MeasureJson(o.angles, "tolerance_degrees", "degrees", joint, "joint");
  if (o.rotation_channels) {
    j["rotation_channels"] =
        MeasureJson(*o.rotation_channels, "tolerance_degrees", "degrees", channel, "channel");
  }
  if (o.position_channels) {
    j["position_channels"] =
        MeasureJson(*o.position_channels, "tolerance", "difference", channel, "channel");
  }
  j["same"] = o.same;
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace mwarp::compare
