#include "cli/cli.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "cli/plot_page.h"
#include "constraints/constraints.h"
#include "edit/edit.h"
#include "io/io.h"
#include "report/report.h"

namespace mwarp::cli {

namespace {

using figure::Role;

std::string ChannelList(const bvh::Joint& j) {
  std::string s;
  for (bvh::Channel c : j.channels) {
    if (!s.empty()) s += ' ';
    s += bvh::ChannelName(c);
  }
  return s;
}

struct Limb {
  const char* name;
  double upper;
  double lower;
};

std::vector<Limb> Limbs(const figure::BodyMeasures& m) {
  return {{"left_arm", m.upper_arm[0], m.lower_arm[0]},
          {"right_arm", m.upper_arm[1], m.lower_arm[1]},
          {"left_leg", m.upper_leg[0], m.lower_leg[0]},
          {"right_leg", m.upper_leg[1], m.lower_leg[1]}};
}

}  // namespace

void WriteStdout(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0) {
    throw IoError("-: error: cannot write to standard output");
  }
}

figure::Spec FigureSpec(std::optional<skeleton::PositionMode> position_channels,
                        const figure::RoleOverrides& file_overrides, const std::string& file_source,
                        const std::string& roles_path) {
  figure::Spec spec;
  spec.position_channels = position_channels;
  spec.roles.push_back({file_overrides, file_source, "skeleton.roles"});
  if (!roles_path.empty()) {
    spec.roles.push_back(
        {figure::ParseRolesFile(io::ReadWholeFile(roles_path), roles_path), roles_path, "roles"});
  }
  return spec;
}

void LogClipWarnings(const bvh::Clip& clip) {
  for (const std::string& w : clip.warnings) spdlog::warn("{}: warning: {}", clip.source, w);
}

ExitCode RunInfo(const InfoOptions& options) {
  const bvh::Clip clip = bvh::ReadFile(options.clip_path);
  LogClipWarnings(clip);
  const figure::Figure fig(clip, FigureSpec(options.position_channels, {}, "", options.roles_path));
  const skeleton::Skeleton& skel = fig.skeleton();
  const figure::RoleMap& map = fig.roles();
  const std::vector<Role> missing = map.Missing();
  // Measured at frame 0; a clip without frames has nothing to measure.
  std::optional<figure::BodyMeasures> measures;
  if (clip.num_frames > 0) measures = fig.measures();
  const skeleton::PositionPolicy& policy = skel.policy();

  std::string out;
  if (options.json) {
    nlohmann::ordered_json j;
    j["file"] = clip.source;
    j["frames"] = clip.num_frames;
    j["declared_frames"] = clip.declared_frames;
    j["frame_time"] = clip.frame_time;
    nlohmann::ordered_json joints = nlohmann::ordered_json::array();
    for (const bvh::Joint& bj : clip.joints) {
      nlohmann::ordered_json e;
      e["name"] = bj.name;
      e["parent"] =
          bj.parent == kNoParent
              ? nlohmann::ordered_json(nullptr)
              : nlohmann::ordered_json(clip.joints[static_cast<std::size_t>(bj.parent)].name);
      nlohmann::ordered_json ch = nlohmann::ordered_json::array();
      for (bvh::Channel c : bj.channels) ch.push_back(bvh::ChannelName(c));
      e["channels"] = ch;
      joints.push_back(e);
    }
    j["joints"] = joints;
    nlohmann::ordered_json r = nlohmann::ordered_json::object();
    nlohmann::ordered_json overridden = nlohmann::ordered_json::array();
    for (int i = 0; i < figure::kNumRoles; ++i) {
      const Role role = static_cast<Role>(i);
      if (map[role] >= 0) r[std::string(figure::RoleKey(role))] = skel.joint(map[role]).name;
      if (map.overridden[static_cast<std::size_t>(i)]) overridden.push_back(figure::RoleKey(role));
    }
    j["roles"] = r;
    nlohmann::ordered_json miss = nlohmann::ordered_json::array();
    for (Role role : missing) miss.push_back(figure::RoleKey(role));
    j["missing_roles"] = miss;
    j["overridden_roles"] = overridden;
    if (measures) {
      nlohmann::ordered_json m;
      for (const Limb& l : Limbs(*measures)) {
        m[l.name] = {{"upper", l.upper}, {"lower", l.lower}, {"reach", l.upper + l.lower}};
      }
      m["height"] = measures->height;
      m["up_axis"] = measures->up_label;
      m["frame"] = 0;
      j["measures"] = m;
    } else {
      j["measures"] = nullptr;
    }
    j["position_channels"] = {{"root", skeleton::PositionModeName(policy.root)},
                              {"others", skeleton::PositionModeName(policy.others)},
                              {"reason", policy.reason}};
    j["warnings"] = clip.warnings;
    out = j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
  } else {
    out += fmt::format("file: {}\n", clip.source);
    out += fmt::format("frames: {} (declared {}), frame time {} s ({:.3f} fps)\n", clip.num_frames,
                       clip.declared_frames, clip.frame_time, 1.0 / clip.frame_time);
    out += fmt::format("position channels: root {}, others {}: {}\n",
                       skeleton::PositionModeName(policy.root),
                       skeleton::PositionModeName(policy.others), policy.reason);
    out += fmt::format("joints: {}, channels: {}\n", clip.joints.size(), clip.num_channels);
    for (const bvh::Joint& bj : clip.joints) {
      const std::string parent =
          bj.parent == kNoParent ? "-" : clip.joints[static_cast<std::size_t>(bj.parent)].name;
      out += fmt::format("  {:<24} parent {:<24} {}\n", bj.name, parent, ChannelList(bj));
    }
    out += "roles:\n";
    for (int i = 0; i < figure::kNumRoles; ++i) {
      const Role role = static_cast<Role>(i);
      const std::string joint = map[role] >= 0 ? skel.joint(map[role]).name : "- (not mapped)";
      out += fmt::format("  {:<15} {}{}\n", figure::RoleKey(role), joint,
                         map.overridden[static_cast<std::size_t>(i)] ? " (override)" : "");
    }
    if (measures) {
      out += "measures (frame 0, file units):\n";
      for (const Limb& l : Limbs(*measures)) {
        out += fmt::format("  {:<10} upper {:.6g}  lower {:.6g}  reach {:.6g}\n", l.name, l.upper,
                           l.lower, l.upper + l.lower);
      }
      out += fmt::format("  height     {:.6g} along {} (up axis guess: feet to head)\n",
                         measures->height, measures->up_label);
    }
  }
  WriteStdout(out);

  if (!missing.empty()) {
    std::string names;
    for (Role role : missing) {
      if (!names.empty()) names += ", ";
      names += figure::RoleKey(role);
    }
    spdlog::error("{}: error: could not map {} of {} roles: {} (map them with --roles FILE)",
                  clip.source, missing.size(), figure::kNumRoles, names);
    return ExitCode::kRolesIncomplete;
  }
  return ExitCode::kOk;
}

namespace {

std::string VectorText(const Vec3& v) {
  return fmt::format("{:.6g} {:.6g} {:.6g}", v.x(), v.y(), v.z());
}

// "constraints[0]: right_hand at frame 120 (1.5 s), k 24 (0.2 s), offset 17.1 0 0 from head,
// orientation keep".
std::string ResolvedLine(const constraints::Constraint& c) {
  std::string s = fmt::format("{}: {} at frame {}", constraints::PathOf(c),
                              constraints::EffectorName(c.effector), c.frame);
  if (c.time) s += fmt::format(" ({:g} s)", *c.time);
  s += fmt::format(", k {}", c.k);
  if (c.k_seconds) s += fmt::format(" ({:g} s)", *c.k_seconds);
  s += c.hold ? std::string(", hold (its captured position)")
              : fmt::format(", {} {}", c.is_offset ? "offset" : "position", VectorText(c.target));
  if (c.relative_to) s += " from " + c.relative_to->name;
  if (c.orientation) {
    const Quat& q = *c.orientation;
    s += fmt::format(", orientation quaternion {:.6g} {:.6g} {:.6g} {:.6g}", q.w(), q.x(), q.y(),
                     q.z());
  } else if (c.relative) {
    s += c.relative->rotation.isZero(0.0)
             ? std::string(", orientation keep")
             : fmt::format(", orientation turned {} deg ({})",
                           VectorText(c.relative->rotation * kRadToDeg),
                           c.relative->parent_frame ? "parent" : "world");
  }
  if (c.elbow) s += ", elbow " + VectorText(*c.elbow);
  return s;
}

}  // namespace

ExitCode RunCheck(const CheckOptions& options) {
  const bvh::Clip clip = bvh::ReadFile(options.clip_path);
  LogClipWarnings(clip);
  constraints::ConstraintSet set = constraints::ReadFile(options.constraints_path);
  const bool height_units = set.units == constraints::Units::kHeight;
  const figure::Figure fig(clip, FigureSpec(options.position_channels, set.role_overrides,
                                            options.constraints_path, options.roles_path));
  const constraints::ClipScale scale = edit::ScaleOf(fig);
  constraints::ResolveOnClip(scale, &set);
  constraints::ApplyDefaultK(options.k, &set);
  constraints::CheckAgainstClip(set, clip.num_frames, fig.roles(), fig.skeleton());
  if (options.json) {
    WriteStdout(constraints::ToJson(set));
    return ExitCode::kOk;
  }

  std::map<constraints::Effector, int> per_effector;
  int first = 0, last = 0;
  for (std::size_t i = 0; i < set.constraints.size(); ++i) {
    const constraints::Constraint& c = set.constraints[i];
    ++per_effector[c.effector];
    first = i == 0 ? c.frame : std::min(first, c.frame);
    last = i == 0 ? c.frame : std::max(last, c.frame);
  }
  std::string effectors;
  for (const auto& [e, n] : per_effector) {
    effectors +=
        fmt::format("{}{} {}", effectors.empty() ? "" : ", ", constraints::EffectorName(e), n);
  }
  std::string out =
      fmt::format("{}: ok: {} constraint{} on {} ({} frames)", set.source, set.constraints.size(),
                  set.constraints.size() == 1 ? "" : "s", clip.source, clip.num_frames);
  if (!set.constraints.empty()) {
    out += fmt::format(", frames {}..{}, effectors: {}", first, last, effectors);
  }
  out += fmt::format(
      "\nresolved on {}: lengths {} (figure height {:.6g} file units), frame time {:g} s ({:.6g} "
      "fps)\n",
      clip.source, height_units ? "in heights, x the figure's height" : "in file units",
      scale.height, clip.frame_time, 1.0 / clip.frame_time);
  for (const constraints::Constraint& c : set.constraints) out += "  " + ResolvedLine(c) + "\n";
  WriteStdout(out);
  return ExitCode::kOk;
}

namespace {

void LogWarnings(const edit::Outcome& o) {
  for (const std::string& w : o.warnings) spdlog::warn("{}", w);
}

}  // namespace

ExitCode RunEdit(const EditOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  batch::CheckPaths(options, {{"--plot", options.plot_path}});
  // The page needs every frame of both clips: the clip is decoded whole and the job keeps the
  // edited values.
  const bool plot = !options.plot_path.empty();
  batch::EditRun run = batch::RunEditJob(options, /*hash_inputs=*/false, /*full_values=*/plot);
  edit::Outcome& outcome = run.outcome;
  LogWarnings(outcome);

  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const std::string summary =
      fmt::format("{}: {}, {:.1f} ms", options.output_path, edit::Summary(outcome), ms);
  if (options.strict && outcome.exit != ExitCode::kOk) {
    for (const std::string& m : edit::UnmetMessages(outcome)) {
      spdlog::error("{}: error: {}", options.constraints_path, m);
    }
    spdlog::error("{} (--strict: nothing written)", summary);
    return outcome.exit;
  }
  std::vector<std::pair<std::string, std::string>> page;
  if (plot) page.emplace_back(options.plot_path, EditPage(options, outcome));
  batch::CommitEditJob(options, &outcome, std::move(page));
  spdlog::info("{}", summary);
  // Every unmet constraint named (unless -q), every constraint with -v.
  for (const std::string& m : edit::ConstraintMessages(outcome)) spdlog::debug("{}", m);
  for (const std::string& m : edit::UnmetMessages(outcome)) {
    spdlog::warn("{}: warning: {}", options.constraints_path, m);
  }
  return outcome.exit;
}

ExitCode RunSolve(const SolveOptions& options) {
  const bool orientation = options.quaternion || options.euler_deg;
  if (!options.position && !options.offset && !orientation) {
    throw UsageError(
        "mwarp solve: give a target: --position X Y Z, --offset X Y Z, or an orientation alone "
        "(--quaternion W X Y Z or --euler A B C)");
  }
  const bvh::Clip clip = bvh::ReadFile(options.clip_path);
  // The command line becomes a one-constraint file, validated like any other.
  nlohmann::json c = {{"frame", options.frame}, {"effector", options.effector}, {"k", 0}};
  if (options.position) c["position"] = *options.position;
  if (options.offset) c["offset"] = *options.offset;
  if (options.quaternion) c["orientation"] = {{"quaternion", *options.quaternion}};
  if (options.euler_deg) {
    c["orientation"] = {{"euler_deg", *options.euler_deg}, {"order", options.order}};
  }
  if (options.elbow) c["elbow"] = *options.elbow;
  const nlohmann::json file = {{"version", 1}, {"constraints", nlohmann::json::array({c})}};
  batch::EditJob job;
  job.clip_path = options.clip_path;
  job.swivel = options.swivel;
  job.soft_reach = options.soft_reach;
  job.roles_path = options.roles_path;
  job.limits_path = options.limits_path;
  job.position_channels = options.position_channels;
  edit::Request request = batch::BaseRequest(job);
  request.clip = &clip;
  request.keep_values = true;
  // The constraint is made from flags: an error names the flag, not a JSON path.
  edit::Outcome result;
  try {
    request.constraints = constraints::Parse(file.dump(), "mwarp solve");
    result = edit::RunJob(request);
  } catch (const InputError& e) {
    if (e.file() != "mwarp solve") throw;
    std::string m = e.message();
    for (const auto& [path, flag] : std::initializer_list<std::pair<std::string, std::string>>{
             {"constraints[0].orientation.quaternion", "--quaternion"},
             {"constraints[0].orientation.euler_deg", "--euler"},
             {"constraints[0].orientation.order", "--order"},
             {"constraints[0].orientation", "--quaternion/--euler"},
             {"constraints[0].position", "--position"},
             {"constraints[0].offset", "--offset"},
             {"constraints[0].elbow", "--elbow"},
             {"constraints[0].frame", "--frame"},
             {"constraints[0].effector", "--effector"}}) {
      if (m.starts_with(path)) {
        m = flag + m.substr(path.size());
        break;
      }
    }
    throw InputError("mwarp solve", 0, 0, m);
  }
  LogWarnings(result);

  nlohmann::ordered_json out;
  out["clip"] = options.clip_path;
  out["result"] = report::ConstraintToJson(result.record.constraint_records.at(0));
  nlohmann::ordered_json joints = nlohmann::ordered_json::object();
  const std::span<const double> before = clip.Frame(options.frame);
  const std::size_t nc = static_cast<std::size_t>(clip.num_channels);
  for (const bvh::Joint& j : clip.joints) {
    nlohmann::ordered_json channels = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < j.channels.size(); ++i) {
      const std::size_t ch = static_cast<std::size_t>(j.first_channel) + i;
      const double v = result.values[static_cast<std::size_t>(options.frame) * nc + ch];
      // Re-deriving Euler angles from a recomposed matrix moves an untouched channel by ~1e-13
      // degrees (2.01 -> 2.0099999999999993); only changes beyond 1e-9 (degrees or file units)
      // are changes.
      if (std::abs(v - before[ch]) > 1e-9) {
        channels[std::string(bvh::ChannelName(j.channels[i]))] = v;
      }
    }
    if (!channels.empty()) joints[j.name] = std::move(channels);
  }
  out["changed_channels"] = std::move(joints);
  WriteStdout(out.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n");
  return result.exit;
}

}  // namespace mwarp::cli
