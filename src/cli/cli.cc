#include "cli/cli.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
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

using roles::Role;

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

std::vector<Limb> Limbs(const roles::BodyMeasures& m) {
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

roles::RoleMap MapRoles(const skeleton::Skeleton& s, const roles::RoleOverrides& file_overrides,
                        const std::string& file_source, const std::string& roles_path) {
  roles::RoleMap map = roles::DetectRoles(s);
  roles::ApplyOverrides(s, file_overrides, file_source, "skeleton.roles", &map);
  if (!roles_path.empty()) {
    roles::ApplyOverrides(s, roles::ParseRolesFile(io::ReadWholeFile(roles_path), roles_path),
                          roles_path, "roles", &map);
  }
  return map;
}

bool SamePath(const std::string& a, const std::string& b) {
  if (a == "-" || b == "-") return a == b;
  if (a == b || io::SameFile(a, b)) return true;
  std::error_code ea, eb;
  // absolute() first: weakly_canonical leaves a relative path with no existing prefix relative.
  const std::filesystem::path ca =
      std::filesystem::weakly_canonical(std::filesystem::absolute(a), ea);
  const std::filesystem::path cb =
      std::filesystem::weakly_canonical(std::filesystem::absolute(b), eb);
  return !ea && !eb && ca == cb;
}

void LogClipWarnings(const bvh::Clip& clip) {
  for (const std::string& w : clip.warnings) spdlog::warn("{}: warning: {}", clip.source, w);
}

ExitCode RunInfo(const InfoOptions& options) {
  const bvh::Clip clip = bvh::ReadFile(options.clip_path);
  LogClipWarnings(clip);
  const skeleton::Skeleton skel(clip, skeleton::ChoosePolicy(clip, options.position_channels));
  const roles::RoleMap map = MapRoles(skel, {}, "", options.roles_path);
  const std::vector<Role> missing = map.Missing();
  // Measured at frame 0; a clip without frames has nothing to measure.
  std::optional<roles::BodyMeasures> measures;
  if (clip.num_frames > 0) measures = roles::Measure(skel, map, clip.Frame(0));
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
    for (int i = 0; i < roles::kNumRoles; ++i) {
      const Role role = static_cast<Role>(i);
      if (map[role] >= 0) r[std::string(roles::RoleKey(role))] = skel.joint(map[role]).name;
      if (map.overridden[static_cast<std::size_t>(i)]) overridden.push_back(roles::RoleKey(role));
    }
    j["roles"] = r;
    nlohmann::ordered_json miss = nlohmann::ordered_json::array();
    for (Role role : missing) miss.push_back(roles::RoleKey(role));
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
    for (int i = 0; i < roles::kNumRoles; ++i) {
      const Role role = static_cast<Role>(i);
      const std::string joint = map[role] >= 0 ? skel.joint(map[role]).name : "- (not mapped)";
      out += fmt::format("  {:<15} {}{}\n", roles::RoleKey(role), joint,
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
      names += roles::RoleKey(role);
    }
    spdlog::error("{}: error: could not map {} of {} roles: {} (map them with --roles FILE)",
                  clip.source, missing.size(), roles::kNumRoles, names);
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
  std::string s = fmt::format("constraints[{}]: {} at frame {}", c.index,
                              constraints::EffectorName(c.effector), c.frame);
  if (c.time) s += fmt::format(" ({:g} s)", *c.time);
  s += fmt::format(", k {}", c.k);
  if (c.k_seconds) s += fmt::format(" ({:g} s)", *c.k_seconds);
  s += fmt::format(", {} {}", c.is_offset ? "offset" : "position", VectorText(c.target));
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
  const skeleton::Skeleton skel(clip, skeleton::ChoosePolicy(clip, options.position_channels));
  const roles::RoleMap map =
      MapRoles(skel, set.role_overrides, options.constraints_path, options.roles_path);
  const constraints::ClipScale scale = edit::ScaleOf(clip, skel, map);
  constraints::ResolveOnClip(scale, &set);
  constraints::ApplyDefaultK(options.k, &set);
  constraints::CheckAgainstClip(set, clip.num_frames, map, skel);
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

ik::SwivelMode ParseSwivel(const std::string& s) {
  if (s == "table") return ik::SwivelMode::kTable;
  if (s == "relative") return ik::SwivelMode::kRelative;
  return ik::SwivelMode::kKeep;
}

// Whether `s` ends with `suffix` (lower case ASCII), in any case: REPORT.CSV is a CSV report.
bool EndsWithNoCase(const std::string& s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i) {
    const char c = s[s.size() - suffix.size() + i];
    if ((c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c) != suffix[i]) return false;
  }
  return true;
}

// No output may be one of the inputs, and the two outputs must be two places (standard output
// carries at most one of them).
void CheckOutputs(const EditOptions& o) {
  const std::pair<const std::string*, const char*> outputs[] = {
      {&o.output_path, "-o"}, {&o.report_path, "--report"}, {&o.plot_path, "--plot"}};
  for (const auto& [output, what] : outputs) {
    if (output->empty() || *output == "-") continue;
    for (const std::string* in :
         {&o.clip_path, &o.constraints_path, &o.roles_path, &o.limits_path}) {
      if (in->empty() || *in == "-") continue;
      if (SamePath(*output, *in)) {
        throw UsageError(std::string(what) + " would overwrite the input '" + *in + "' (" +
                         *output + "); choose another output path");
      }
    }
  }
  if (!o.report_path.empty() && SamePath(o.output_path, o.report_path)) {
    throw UsageError(o.output_path == "-"
                         ? "-o - and --report - cannot both write to standard output"
                         : "-o and --report name the same file '" + o.report_path + "'");
  }
  for (const std::string* other : {&o.output_path, &o.report_path}) {
    if (!o.plot_path.empty() && !other->empty() && SamePath(o.plot_path, *other)) {
      throw UsageError(o.plot_path == "-"
                           ? "--plot - and another output cannot both write to standard output"
                           : "--plot and another output name the same file '" + o.plot_path + "'");
    }
  }
}

// The edited BVH as its report names it (report::OutputRecord::path): relative to the report's
// folder when both are files, as given when the report goes to standard output or a descriptor.
std::string OutputPathInReport(const std::string& output, const std::string& report) {
  namespace fs = std::filesystem;
  if (output == "-" || report.empty() || report == "-") return output;
  std::error_code eo, er;
  const fs::path o = fs::absolute(output, eo).lexically_normal();
  const fs::path r = fs::absolute(report, er).lexically_normal();
  if (eo || er || r.string().starts_with("/dev/") || r.string().starts_with("/proc/")) {
    return output;
  }
  const fs::path relative = o.lexically_relative(r.parent_path());
  return relative.empty() ? output : relative.generic_string();
}

// The request both edit and solve send: their shared options, the --roles and --limits files
// read and parsed here (the library opens no option files).
edit::Request MakeRequest(const std::string& clip_path, const std::string& swivel,
                          double soft_reach, const std::string& roles_path,
                          const std::string& limits_path,
                          std::optional<skeleton::PositionMode> position_channels) {
  edit::Request r;
  r.clip_path = clip_path;
  r.swivel = ParseSwivel(swivel);
  r.soft_reach = soft_reach;
  r.position_channels = position_channels;
  if (!roles_path.empty()) {
    r.roles = roles::ParseRolesFile(io::ReadWholeFile(roles_path), roles_path);
    r.roles_source = roles_path;
  }
  if (!limits_path.empty()) {
    r.limits = ik::ParseJointLimits(io::ReadWholeFile(limits_path), limits_path);
    r.limits_source = limits_path;
  }
  return r;
}

void LogWarnings(const edit::Outcome& o) {
  for (const std::string& w : o.warnings) spdlog::warn("{}", w);
}

}  // namespace

ExitCode RunEdit(const EditOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.clip_path == "-" && options.constraints_path == "-") {
    throw UsageError("the clip and the constraints cannot both come from standard input");
  }
  CheckOutputs(options);
  edit::Request request =
      MakeRequest(options.clip_path, options.swivel, options.soft_reach, options.roles_path,
                  options.limits_path, options.position_channels);
  request.constraints = constraints::ReadFile(options.constraints_path);
  request.k = options.k;
  request.strict = options.strict;
  request.numbers =
      options.numbers == "shortest" ? edit::NumberFormat::kShortest : edit::NumberFormat::kInput;
  if (!options.report_path.empty()) {
    request.report = EndsWithNoCase(options.report_path, ".csv") ? edit::ReportFormat::kCsv
                                                                 : edit::ReportFormat::kJson;
  }
  request.output_name = OutputPathInReport(options.output_path, options.report_path);
  // The page needs every frame of both clips: the clip is read here, decoded, and the job keeps
  // the edited values.
  std::optional<bvh::Clip> decoded;
  if (!options.plot_path.empty()) {
    decoded = bvh::ReadFile(options.clip_path);
    request.clip = &*decoded;
    request.keep_values = true;
  }
  edit::Outcome outcome = edit::RunJob(request);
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
  io::AtomicOutputs out;
  out.Add(options.output_path, outcome.bvh.Views());
  if (!options.report_path.empty()) out.Add(options.report_path, std::move(outcome.report));
  if (decoded) out.Add(options.plot_path, EditPage(options, request, outcome));
  out.Commit();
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
  edit::Request request =
      MakeRequest(options.clip_path, options.swivel, options.soft_reach, options.roles_path,
                  options.limits_path, options.position_channels);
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
