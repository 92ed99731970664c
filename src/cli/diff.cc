// `mwarp diff`: two clips compared by structure and by world joint positions (cli.h AddDiff).
#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "cli/common.h"
#include "load/load.h"

namespace mwarp::cli {

namespace {

struct Args {
  std::string a, b;                 // the two clips. Required.
  std::optional<double> tolerance;  // --tolerance T (file units); default 1e-9 x figure height
  bool json = false;                // --json
  std::optional<skeleton::PositionMode> position_channels;  // for both clips
};

// The figure's height where its roles map, else the extent of its frame-0 pose (a size to state
// differences against; 1 for a clip without extent).
double Height(const figure::Figure& figure) {
  const bvh::Clip& clip = figure.clip();
  const skeleton::Skeleton& skel = figure.skeleton();
  if (clip.num_frames == 0) return 1.0;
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
  return extent > 0.0 ? extent : 1.0;
}

struct FrameWorst {
  int frame = 0;
  int joint = 0;
  double distance = 0.0;
};

// Compares two clips by structure (joints, parents, channels, frame count and time) and by the
// world position of every joint on every frame, both read with A's position-channel policy.
// Prints the frames that differ most (joint, distance in file units and as a share of the
// figure's height). kOk when the structure is the same and no joint is farther apart than the
// tolerance on any frame, kDifferent (1) otherwise.
ExitCode Run(const Args& options) {
  const bvh::Clip a = load::ReadClip(options.a);
  const bvh::Clip b = load::ReadClip(options.b);
  LogClipWarnings(a);
  LogClipWarnings(b);
  const std::vector<std::string> structure = bvh::StructureDifferences(a, b);
  // Both clips are read as the first one is (the same position-channel reading), so a difference
  // is one of motion, not of interpretation.
  const figure::Figure fa(a, FigureSpec(options.position_channels, {}, "", ""));
  const skeleton::Skeleton& sa = fa.skeleton();
  const skeleton::PositionPolicy& policy = sa.policy();
  const double height = Height(fa);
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

}  // namespace

void AddDiff(CLI::App& app, Commands* commands) {
  auto options = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "diff", "Compare two clips by structure and joint positions (exit 0 same, 1 different)");
  cmd->add_option("a", options->a, "First BVH clip")->required();
  cmd->add_option("b", options->b, "Second BVH clip")->required();
  cmd->add_option("--tolerance", options->tolerance,
                  "Largest joint distance that counts as the same, file units (default: 1e-9 x "
                  "the figure's height)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", options->json, "Print one JSON object");
  AddPositionChannels(cmd, &options->position_channels);
  commands->push_back({cmd, [options] { return Run(*options); }});
}

}  // namespace mwarp::cli
