// The files of a job (load.h): readers, path checks, paths -> requests, outcomes -> files.
#include "load/load.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>

#include "core/text.h"
#include "hash/sha256.h"
#include "io/io.h"

namespace mwarp::load {

namespace {

// The edited BVH as its report names it (report::OutputRecord::path): relative to the report's
// folder when both are files (from the paths as opened), as given when the report goes to
// standard output or a descriptor.
// `output` and `report` are the names, `output_at` and `report_at` the paths as opened.
std::string OutputPathInReport(const std::string& output, const std::string& report,
                               const std::string& output_at, const std::string& report_at) {
  namespace fs = std::filesystem;
  if (output == "-" || report.empty() || report == "-") return output;
  std::error_code eo, er;
  const fs::path o = fs::absolute(output_at, eo).lexically_normal();
  const fs::path r = fs::absolute(report_at, er).lexically_normal();
  if (eo || er || r.string().starts_with("/dev/") || r.string().starts_with("/proc/")) {
    return output;
  }
  const fs::path relative = o.lexically_relative(r.parent_path());
  return relative.empty() ? output : relative.generic_string();
}

}  // namespace

// ---- Inputs ----

std::string ReadBytes(const std::string& path, std::string* sha256) {
  std::string text = io::ReadWholeFile(path);
  if (sha256) *sha256 = hash::Sha256Hex(text);
  return text;
}

bvh::Clip ReadClip(const std::string& path, bvh::Decode decode, std::string* sha256) {
  return bvh::Parse(ReadBytes(path, sha256), path, decode);
}

constraints::ConstraintSet ReadConstraints(const std::string& path, std::string* sha256) {
  return constraints::Parse(ReadBytes(path, sha256), path);
}

figure::RoleOverrides ReadRoles(const std::string& path, std::string* sha256) {
  return figure::ParseRolesFile(ReadBytes(path, sha256), path);
}

figure::JointLimits ReadLimits(const std::string& path, std::string* sha256) {
  return figure::ParseJointLimits(ReadBytes(path, sha256), path);
}

ground::Terrain ReadTerrain(const std::string& path) {
  return ground::Parse(io::ReadWholeFile(path), path,
                       [](const std::string& p) { return io::ReadWholeFile(p); });
}

// ---- Paths ----

bool SamePath(const std::string& a, const std::string& b) {
  if (a == "-" || b == "-") return a == b;
  if (a == b) return true;
  io::PathResolver resolver;
  const std::string ia = resolver.Identity(a);
  return !ia.empty() && ia == resolver.Identity(b);
}

void CheckOutputs(const std::vector<std::string>& inputs, const std::vector<FlaggedPath>& outputs) {
  for (const auto& [what, output] : outputs) {
    if (output.empty() || output == "-") continue;
    for (const std::string& in : inputs) {
      if (in.empty() || in == "-") continue;
      if (SamePath(output, in)) {
        throw UsageError(what + " would overwrite the input '" + in + "' (" + output +
                         "); choose another output path");
      }
    }
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const auto& [a_flag, a] = outputs[j];
      const auto& [b_flag, b] = outputs[i];
      if (a.empty() || b.empty() || !SamePath(a, b)) continue;
      if (j == 0 && i == 1) {  // the classic pair, in `mwarp edit`'s words
        throw UsageError(a == "-" ? a_flag + " - and " + b_flag +
                                        " - cannot both write to standard output"
                                  : a_flag + " and " + b_flag + " name the same file '" + b + "'");
      }
      throw UsageError(b == "-"
                           ? b_flag + " - and another output cannot both write to standard output"
                           : b_flag + " and another output name the same file '" + b + "'");
    }
  }
}

// ---- One edit ----

std::string EditFiles::At(const std::string& path) const {
  namespace fs = std::filesystem;
  if (base.empty() || path.empty() || path == "-" || fs::path(path).is_absolute()) return path;
  return (fs::path(base) / path).lexically_normal().generic_string();
}

void CheckEditPaths(const EditFiles& f, const std::vector<FlaggedPath>& extra) {
  if (f.clip == "-" && f.constraints == "-") {
    throw UsageError("the clip and the constraints cannot both come from standard input");
  }
  std::vector<FlaggedPath> outputs = {{"-o", f.At(f.output)}, {"--report", f.At(f.report)}};
  outputs.insert(outputs.end(), extra.begin(), extra.end());
  CheckOutputs({f.At(f.clip), f.At(f.constraints), f.At(f.roles), f.At(f.limits)}, outputs);
}

void LoadOptionFiles(const EditFiles& files, edit::Request* request, InputHashes* hashes) {
  if (!files.roles.empty()) {
    request->roles = figure::ParseRolesFile(
        ReadBytes(files.At(files.roles), hashes ? &hashes->roles : nullptr), files.roles);
    request->roles_source = files.roles;
  }
  if (!files.limits.empty()) {
    request->limits = figure::ParseJointLimits(
        ReadBytes(files.At(files.limits), hashes ? &hashes->limits : nullptr), files.limits);
    request->limits_source = files.limits;
  }
}

LoadedEdit LoadEdit(const EditFiles& files, bool hash_inputs, bool full_values) {
  LoadedEdit run;
  InputHashes* hashes = hash_inputs ? &run.inputs : nullptr;
  edit::Request& request = run.request;
  request.clip_name = files.clip;
  request.options = files.options;
  LoadOptionFiles(files, &request, hashes);
  request.constraints = constraints::Parse(
      ReadBytes(files.At(files.constraints), hashes ? &hashes->constraints : nullptr),
      files.constraints);
  if (!files.report.empty()) {
    request.report =
        EndsWithNoCase(files.report, ".csv") ? edit::ReportFormat::kCsv : edit::ReportFormat::kJson;
  }
  request.output_name = OutputPathInReport(files.output, files.report, files.At(files.output),
                                           files.At(files.report));
  run.clip = std::make_shared<const bvh::Clip>(
      bvh::Parse(ReadBytes(files.At(files.clip), hashes ? &hashes->clip : nullptr), files.clip,
                 full_values ? bvh::Decode::kAll : bvh::Decode::kLazy));
  request.clip = run.clip.get();
  request.keep_values = full_values;
  return run;
}

bool HasOutputs(const EditFiles& files, const edit::Outcome& outcome) {
  return !(files.options.strict && outcome.exit != ExitCode::kOk);
}

void CommitEdit(const EditFiles& files, edit::Outcome* outcome,
                std::vector<std::pair<std::string, std::string>> extra,
                io::FolderSyncs* folder_syncs) {
  if (!HasOutputs(files, *outcome)) return;
  io::AtomicOutputs out;
  out.Add(files.At(files.output), outcome->bvh.Views());
  if (!files.report.empty()) out.Add(files.At(files.report), std::move(outcome->report));
  for (auto& [path, bytes] : extra) out.Add(path, std::move(bytes));
  out.Commit(folder_syncs);
}

// ---- The terrain walk ----

void CheckTerrainPaths(const TerrainFiles& f, const std::vector<FlaggedPath>& extra) {
  std::vector<FlaggedPath> outputs = {{"-o", f.output}, {"--report", f.report}};
  outputs.insert(outputs.end(), extra.begin(), extra.end());
  CheckOutputs({f.clip, f.terrain, f.roles, f.limits}, outputs);
}

LoadedTerrain LoadTerrain(const TerrainFiles& files) {
  LoadedTerrain out;
  out.clip = std::make_shared<const bvh::Clip>(ReadClip(files.clip));
  terrain::Request& r = out.request;
  r.clip = out.clip.get();
  r.ground = ReadTerrain(files.terrain);
  r.terrain_name = files.terrain;
  r.plan = files.options;
  if (!files.roles.empty()) {
    r.roles = ReadRoles(files.roles);
    r.roles_source = files.roles;
  }
  if (!files.limits.empty()) {
    r.limits = ReadLimits(files.limits);
    r.limits_source = files.limits;
  }
  r.position_channels = files.position_channels;
  r.output_name = OutputPathInReport(files.output, files.report, files.output, files.report);
  return out;
}

void CommitTerrain(const TerrainFiles& files, terrain::Outcome* outcome,
                   std::vector<std::pair<std::string, std::string>> extra) {
  io::AtomicOutputs out;
  out.Add(files.output, outcome->bvh.Views());
  if (!files.report.empty()) out.Add(files.report, std::move(outcome->report));
  for (auto& [path, bytes] : extra) out.Add(path, std::move(bytes));
  out.Commit();
}

// ---- Retargeting ----

std::string RetargetFiles::At(const std::string& path) const {
  namespace fs = std::filesystem;
  if (base.empty() || path.empty() || path == "-" || fs::path(path).is_absolute()) return path;
  return (fs::path(base) / path).lexically_normal().generic_string();
}

void CheckRetargetPaths(const RetargetFiles& f) {
  if (f.source == "-" && f.target == "-") {
    throw UsageError("the source and the target clip cannot both come from standard input");
  }
  CheckOutputs(
      {f.At(f.source), f.At(f.target), f.At(f.map), f.At(f.source_roles), f.At(f.target_roles),
       f.At(f.limits)},
      {{"-o", f.At(f.output)}, {"--report", f.At(f.report)}, {"--write-map", f.At(f.write_map)}});
}

LoadedRetarget LoadRetarget(const RetargetFiles& files, bool hash_inputs) {
  LoadedRetarget out;
  InputHashes* h = hash_inputs ? &out.inputs : nullptr;
  RetargetHashes* rh = hash_inputs ? &out.retarget_inputs : nullptr;
  retarget::Request& r = out.request;
  if (!files.source_roles.empty()) {
    r.source_roles = figure::ParseRolesFile(
        ReadBytes(files.At(files.source_roles), h ? &h->roles : nullptr), files.source_roles);
    r.source_roles_name = files.source_roles;
  }
  if (!files.target_roles.empty()) {
    r.target_roles =
        figure::ParseRolesFile(ReadBytes(files.At(files.target_roles)), files.target_roles);
    r.target_roles_name = files.target_roles;
  }
  if (!files.limits.empty()) {
    r.limits = figure::ParseJointLimits(ReadBytes(files.At(files.limits), h ? &h->limits : nullptr),
                                        files.limits);
    r.limits_name = files.limits;
  }
  if (!files.map.empty()) {
    r.map = retarget::ParseMap(ReadBytes(files.At(files.map), rh ? &rh->map : nullptr), files.map);
    r.map_name = files.map;
  }
  out.target = std::make_shared<const bvh::Clip>(
      bvh::Parse(ReadBytes(files.At(files.target), rh ? &rh->to : nullptr), files.target));
  out.source = std::make_shared<const bvh::Clip>(
      bvh::Parse(ReadBytes(files.At(files.source), h ? &h->clip : nullptr), files.source));
  r.source = out.source.get();
  r.target = out.target.get();
  r.source_name = files.source;
  r.target_name = files.target;
  r.output_name = OutputPathInReport(files.output, files.report, files.At(files.output),
                                     files.At(files.report));
  r.options = files.options;
  r.position_channels = files.position_channels;
  if (!files.report.empty()) {
    r.report = EndsWithNoCase(files.report, ".csv") ? retarget::ReportFormat::kCsv
                                                    : retarget::ReportFormat::kJson;
  }
  r.write_map = !files.write_map.empty();
  return out;
}

void CommitRetarget(const RetargetFiles& files, retarget::Outcome* outcome) {
  io::AtomicOutputs out;
  out.Add(files.At(files.output), std::move(outcome->bvh));
  if (!files.report.empty()) out.Add(files.At(files.report), std::move(outcome->report));
  if (!files.write_map.empty()) out.Add(files.At(files.write_map), std::move(outcome->map_json));
  out.Commit();
}

// ---- The page of an edit ----

void CheckPlotPaths(const PlotFiles& f, const std::string& output) {
  CheckOutputs({f.original, f.edited, f.constraints, f.report, f.roles, f.limits},
               {{"-o", output}});
  if (f.original == "-" && f.edited == "-") {
    throw UsageError("the original and the edited clip cannot both come from standard input");
  }
}

namespace {

// The joints of `paths` (effector names) on the figure, with their names.
std::vector<std::pair<int, std::string>> PathJoints(const PlotFiles& files,
                                                    const figure::RoleMap& roles) {
  std::vector<std::pair<int, std::string>> out;
  for (const std::string& name : files.paths) {
    const auto info =
        std::find_if(constraints::Effectors().begin(), constraints::Effectors().end(),
                     [&](const constraints::EffectorInfo& e) { return e.name == name; });
    if (info == constraints::Effectors().end()) {
      throw UsageError("--paths: unknown effector '" + name + "'; expected " +
                       constraints::EffectorNames([](const auto&) { return true; }));
    }
    const std::optional<figure::Role> role = constraints::EffectorRole(info->effector);
    const int j = role ? roles[*role] : 0;
    if (j < 0) {
      throw InputError(files.original, 0, 0,
                       "--paths: " + name + " needs the role " +
                           std::string(figure::RoleKey(*role)) + ", which is not mapped");
    }
    out.emplace_back(j, name);
  }
  return out;
}

}  // namespace

std::string PlotFiles::At(const std::string& path) const {
  EditFiles e;
  e.base = base;
  return e.At(path);
}

std::unique_ptr<const LoadedPlot> LoadPlot(const PlotFiles& files) {
  auto loaded = std::make_unique<LoadedPlot>();
  LoadedPlot& l = *loaded;
  l.original = bvh::Parse(ReadBytes(files.At(files.original), nullptr), files.original);
  l.edited = bvh::Parse(ReadBytes(files.At(files.edited), nullptr), files.edited);
  const std::vector<std::string> structure = bvh::StructureDifferences(l.original, l.edited);
  if (!structure.empty()) {
    throw InputError(files.edited, 0, 0,
                     fmt::format("not an edit of {}: {}{}", files.original, structure.front(),
                                 structure.size() > 1 ? fmt::format(" (and {} more differences)",
                                                                    structure.size() - 1)
                                                      : ""));
  }
  std::optional<constraints::ConstraintSet> set;
  if (!files.constraints.empty()) {
    set = constraints::Parse(ReadBytes(files.At(files.constraints), nullptr), files.constraints);
  }
  figure::Spec spec;
  spec.position_channels = files.position_channels;
  spec.roles.push_back(
      {set ? set->role_overrides : figure::RoleOverrides{}, files.constraints, "skeleton.roles"});
  if (!files.roles.empty()) {
    spec.roles.push_back(
        {figure::ParseRolesFile(ReadBytes(files.At(files.roles), nullptr), files.roles),
         files.roles, "roles"});
  }
  if (!files.limits.empty()) {
    spec.limits =
        figure::ParseJointLimits(ReadBytes(files.At(files.limits), nullptr), files.limits);
  }
  l.figure = std::make_unique<const figure::Figure>(l.original, spec);
  const skeleton::Skeleton& skel = l.figure->skeleton();
  const figure::RoleMap& roles = l.figure->roles();
  plot::Request& r = l.request;
  r.original_name = files.original;
  r.edited_name = files.edited;
  r.constraints_name = files.constraints;
  r.report_name = files.report;
  r.figure = l.figure.get();
  r.original = l.original.values;
  r.edited = l.edited.values;
  if (set) {
    // Times, seconds and height units become frames and file units on this clip, as the edit
    // resolved them.
    constraints::ResolveOnClip(edit::ScaleOf(*l.figure), &*set);
    constraints::CheckAgainstClip(*set, l.original.num_frames, roles, skel);
  }
  r.paths = PathJoints(files, roles);
  if (!files.report.empty()) {
    r.report = plot::ParseReport(ReadBytes(files.At(files.report), nullptr), files.report);
    r.keys = plot::KeysFromReport(*r.report, skel, l.original.num_frames, files.report);
  } else if (set) {
    r.keys = plot::KeysFromConstraints(*set, skel, roles, l.original.num_frames, l.original.values,
                                       l.edited.values);
  }
  return loaded;
}

}  // namespace mwarp::load
