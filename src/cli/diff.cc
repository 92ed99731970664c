// `mwarp diff`: two clips compared by structure and by world joint positions (cli.h, RunDiff).
#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/cli.h"

namespace mwarp::cli {

namespace {

std::string Channels(const bvh::Joint& j) {
  std::string out;
  for (const bvh::Channel c : j.channels) {
    if (!out.empty()) out += ' ';
    out += bvh::ChannelName(c);
  }
  return out;
}

// The figure's height where its roles map, else the extent of its frame-0 pose (a size to state
// differences against; 1 for a clip without extent).
double Height(const bvh::Clip& clip, const skeleton::Skeleton& skel) {
  if (clip.num_frames == 0) return 1.0;
  const figure::RoleMap map = figure::DetectRoles(skel);
  if (map.Missing().empty()) {
    const double h = figure::Measure(skel, map, clip.Frame(0)).height;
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
  return extent > 0.0 ? extent : 1.0;
}

struct FrameWorst {
  int frame = 0;
  int joint = 0;
  double distance = 0.0;
};

}  // namespace

std::vector<std::string> StructureDifferences(const bvh::Clip& a, const bvh::Clip& b) {
  std::vector<std::string> out;
  if (a.joints.size() != b.joints.size()) {
    out.push_back(fmt::format("joints: {} against {}", a.joints.size(), b.joints.size()));
  }
  for (std::size_t i = 0; i < std::min(a.joints.size(), b.joints.size()); ++i) {
    const bvh::Joint& x = a.joints[i];
    const bvh::Joint& y = b.joints[i];
    if (x.name != y.name)
      out.push_back(fmt::format("joint {}: '{}' against '{}'", i, x.name, y.name));
    if (x.parent != y.parent) out.push_back(fmt::format("joint '{}': another parent", x.name));
    if (x.channels != y.channels) {
      out.push_back(
          fmt::format("joint '{}': channels {} against {}", x.name, Channels(x), Channels(y)));
    }
  }
  if (a.num_frames != b.num_frames) {
    out.push_back(fmt::format("frames: {} against {}", a.num_frames, b.num_frames));
  }
  if (a.frame_time != b.frame_time) {
    out.push_back(fmt::format("frame time: {} s against {} s", a.frame_time, b.frame_time));
  }
  return out;
}

ExitCode RunDiff(const DiffOptions& options) {
  const bvh::Clip a = bvh::ReadFile(options.a_path);
  const bvh::Clip b = bvh::ReadFile(options.b_path);
  LogClipWarnings(a);
  LogClipWarnings(b);
  const std::vector<std::string> structure = StructureDifferences(a, b);
  // Both clips are read as the first one is (the same position-channel reading), so a difference
  // is one of motion, not of interpretation.
  const skeleton::PositionPolicy policy = skeleton::ChoosePolicy(a, options.position_channels);
  const skeleton::Skeleton sa(a, policy);
  const double height = Height(a, sa);
  const double tolerance = options.tolerance.value_or(1e-9 * height);
  if (!(tolerance >= 0.0)) throw UsageError("--tolerance must be >= 0");

  std::vector<FrameWorst> frames;
  if (structure.empty()) {
    const skeleton::Skeleton sb(b, policy);
    skeleton::Pose pa, pb;
    for (int f = 0; f < a.num_frames; ++f) {
      skeleton::ComputePose(sa, a.Frame(f), &pa);
      skeleton::ComputePose(sb, b.Frame(f), &pb);
      FrameWorst w{f, 0, 0.0};
      for (std::size_t j = 0; j < pa.p_world.size(); ++j) {
        const double d = (pa.p_world[j] - pb.p_world[j]).norm();
        if (d > w.distance || !std::isfinite(d)) w = {f, static_cast<int>(j), d};
      }
      frames.push_back(w);
    }
  }
  std::vector<FrameWorst> worst = frames;
  std::stable_sort(worst.begin(), worst.end(), [](const FrameWorst& x, const FrameWorst& y) {
    return x.distance > y.distance;
  });
  worst.erase(std::remove_if(worst.begin(), worst.end(),
                             [](const FrameWorst& w) { return w.distance == 0.0; }),
              worst.end());
  const std::size_t differing = worst.size();
  const std::size_t beyond = static_cast<std::size_t>(std::count_if(
      frames.begin(), frames.end(), [&](const FrameWorst& w) { return w.distance > tolerance; }));
  if (worst.size() > 5) worst.resize(5);
  const bool same = structure.empty() && beyond == 0;
  const double max = worst.empty() ? 0.0 : worst.front().distance;
  auto joint_name = [&](int j) { return a.joints[static_cast<std::size_t>(j)].name; };

  if (options.json) {
    nlohmann::ordered_json j;
    j["a"] = a.source;
    j["b"] = b.source;
    j["structure"] = structure;
    j["frames"] = structure.empty() ? a.num_frames : 0;
    j["height"] = height;
    j["tolerance"] = tolerance;
    j["frames_differing"] = differing;
    j["frames_beyond_tolerance"] = beyond;
    j["max_distance"] = max;
    j["max_share_of_height"] = max / height;
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const FrameWorst& w : worst) {
      list.push_back(
          {{"frame", w.frame}, {"joint", joint_name(w.joint)}, {"distance", w.distance}});
    }
    j["worst_frames"] = list;
    j["within_tolerance"] = same;
    WriteStdout(j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n");
  } else {
    std::string out;
    for (const std::string& s : structure) out += "structure: " + s + "\n";
    if (structure.empty()) {
      out += fmt::format(
          "{} of {} frames differ, {} beyond the tolerance {:.3g} ({:.3g} of the height {:.6g}); "
          "largest distance {:.3g} ({:.3g} of the height)\n",
          differing, a.num_frames, beyond, tolerance, tolerance / height, height, max,
          max / height);
      for (const FrameWorst& w : worst) {
        out +=
            fmt::format("  frame {}: {} off by {:.3g}\n", w.frame, joint_name(w.joint), w.distance);
      }
    }
    out += same ? "same within tolerance\n" : "different\n";
    WriteStdout(out);
  }
  return same ? ExitCode::kOk : ExitCode::kDifferent;
}

}  // namespace mwarp::cli
