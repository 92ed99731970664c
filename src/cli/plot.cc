// `mwarp plot` and the page of `mwarp edit --plot` (cli.h, RunPlot; plot/plot.h draws).
#include "plot/plot.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "cli/plot_page.h"
#include "constraints/constraints.h"
#include "io/io.h"

namespace mwarp::cli {

std::string EditPage(const EditOptions& options, const edit::Outcome& outcome) {
  const figure::Figure& fig = *outcome.figure;
  const bvh::Clip& clip = fig.clip();
  plot::Input input;
  input.original_name = options.clip_path;
  input.edited_name = options.output_path;
  input.constraints_name = options.constraints_path;
  input.report_name = options.report_path;
  input.original = clip.values;
  input.edited = outcome.values;
  input.keys =
      plot::KeysFromReport(outcome.record, fig.skeleton(), clip.num_frames, options.output_path);
  input.report = outcome.record;
  input.figure = &fig;
  return plot::RenderHtml(input);
}

namespace {

// An edit read from its files: both clips, the skeleton and roles, the page's input (which views
// the clips: the object stays where it is made).
struct LoadedEdit {
  bvh::Clip original, edited;
  std::unique_ptr<const figure::Figure> fig;
  plot::Input input;

  explicit LoadedEdit(const PlotOptions& options);
  LoadedEdit(const LoadedEdit&) = delete;
  LoadedEdit& operator=(const LoadedEdit&) = delete;
  std::string Html() const { return plot::RenderHtml(input); }
};

LoadedEdit::LoadedEdit(const PlotOptions& options)
    : original(bvh::ReadFile(options.original_path)), edited(bvh::ReadFile(options.edited_path)) {
  LogClipWarnings(original);
  LogClipWarnings(edited);
  const std::vector<std::string> structure = StructureDifferences(original, edited);
  if (!structure.empty()) {
    throw InputError(
        options.edited_path, 0, 0,
        fmt::format("not an edit of {}: {}{}", options.original_path, structure.front(),
                    structure.size() > 1
                        ? fmt::format(" (and {} more differences)", structure.size() - 1)
                        : ""));
  }
  std::optional<constraints::ConstraintSet> set;
  if (!options.constraints_path.empty()) set = constraints::ReadFile(options.constraints_path);
  figure::Spec spec =
      FigureSpec(options.position_channels, set ? set->role_overrides : figure::RoleOverrides{},
                 options.constraints_path, options.roles_path);
  if (!options.limits_path.empty()) {
    spec.limits =
        figure::ParseJointLimits(io::ReadWholeFile(options.limits_path), options.limits_path);
  }
  fig = std::make_unique<const figure::Figure>(original, spec);
  const skeleton::Skeleton& skel = fig->skeleton();
  const figure::RoleMap& roles = fig->roles();
  input.original_name = options.original_path;
  input.edited_name = options.edited_path;
  input.constraints_name = options.constraints_path;
  input.report_name = options.report_path;
  input.figure = fig.get();
  input.original = original.values;
  input.edited = edited.values;
  if (set) {
    // Times, seconds and height units become frames and file units on this clip, as the edit
    // resolved them.
    constraints::ResolveOnClip(edit::ScaleOf(*fig), &*set);
    constraints::CheckAgainstClip(*set, original.num_frames, roles, skel);
  }
  for (const std::string& name : options.paths) {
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
      throw InputError(options.original_path, 0, 0,
                       "--paths: " + name + " needs the role " +
                           std::string(figure::RoleKey(*role)) + ", which is not mapped");
    }
    input.paths.emplace_back(j, name);
  }
  if (!options.report_path.empty()) {
    input.report = plot::ParseReport(io::ReadWholeFile(options.report_path), options.report_path);
    input.keys =
        plot::KeysFromReport(*input.report, skel, original.num_frames, options.report_path);
  } else if (set) {
    input.keys = plot::KeysFromConstraints(*set, skel, roles, original.num_frames, original.values,
                                           edited.values);
  }
}

// One line of a batch's results file (the batch module's JobResult::ToJson: src/batch/batch.h,
// "Results"), the fields the overview shows.
struct ResultLine {
  int index = 0;
  std::string key, status, error, summary;
  std::string clip, constraints, output, report, roles, limits;
  std::optional<skeleton::PositionMode> position_channels;
};

std::optional<ResultLine> ReadResultLine(std::string_view line) {
  const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  const auto text = [&](const nlohmann::json& o, const char* k) {
    const auto it = o.find(k);
    return it == o.end() || !it->is_string() ? std::string() : it->get<std::string>();
  };
  if (!j.contains("key") || !j["key"].is_string() || !j.contains("index") ||
      !j["index"].is_number_integer()) {
    return std::nullopt;
  }
  ResultLine r;
  r.index = j["index"].get<int>();
  r.key = text(j, "key");
  r.status = text(j, "status");
  r.error = text(j, "error");
  r.summary = text(j, "summary");
  r.clip = text(j, "clip");
  r.constraints = text(j, "constraints");
  r.output = text(j, "output");
  r.report = text(j, "report");
  if (j.contains("options") && j["options"].is_object()) {
    const nlohmann::json& o = j["options"];
    r.roles = text(o, "roles");
    r.limits = text(o, "limits");
    const std::string p = text(o, "position_channels");
    if (p == "add") r.position_channels = skeleton::PositionMode::kAdd;
    if (p == "replace") r.position_channels = skeleton::PositionMode::kReplace;
  }
  return r;
}

// A file name for a job's page: its index and key, other characters than [A-Za-z0-9._-] as '_'.
std::string PageName(const ResultLine& r) {
  std::string name = fmt::format("{:04}_", r.index);
  for (const char c : r.key) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '-' || c == '_';
    name += keep ? c : '_';
  }
  if (name.size() > 200) name.resize(200);
  return name + ".html";
}

// The overview of a batch (cli.h, RunPlot with --batch).
ExitCode RunPlotBatch(const PlotOptions& options) {
  if (!options.original_path.empty() || !options.edited_path.empty()) {
    throw UsageError("mwarp plot --batch takes no clips (the results file names them)");
  }
  namespace fs = std::filesystem;
  const std::string text = io::ReadWholeFile(options.batch_path);
  // The last readable line per key (a results file being written appends; a line cut by a kill
  // does not parse), in batch order.
  std::map<std::string, ResultLine> by_key;
  int number = 0;
  for (std::size_t at = 0; at < text.size();) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + at, end - at);
    ++number;
    at = end + 1;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    if (std::optional<ResultLine> r = ReadResultLine(line)) {
      by_key[r->key] = std::move(*r);
    } else {
      spdlog::warn("{}:{}: warning: not a result line, skipped", options.batch_path, number);
    }
  }
  std::vector<ResultLine> lines;
  for (auto& [key, r] : by_key) lines.push_back(std::move(r));
  std::stable_sort(lines.begin(), lines.end(),
                   [](const ResultLine& a, const ResultLine& b) { return a.index < b.index; });

  // Job pages beside the overview, in <stem>_jobs/ (none when the overview goes to a descriptor).
  const bool pages = options.output_path != "-" && !options.output_path.starts_with("/dev/") &&
                     !options.output_path.starts_with("/proc/");
  const fs::path index_path(options.output_path);
  const std::string folder = index_path.stem().string() + "_jobs";
  const fs::path base = fs::path(options.batch_path).parent_path();
  // A path of the results file: as given when it exists from here, else relative to the results
  // file's folder (a batch run from there).
  const auto resolve = [&](const std::string& p) {
    std::error_code ec;
    if (p.empty() || fs::path(p).is_absolute() || fs::exists(p, ec) || base.empty()) return p;
    return (base / p).lexically_normal().string();
  };
  io::AtomicOutputs out;
  std::vector<plot::OverviewRow> rows;
  for (const ResultLine& r : lines) {
    plot::OverviewRow row;
    row.job = r.key;
    row.status = r.status;
    row.detail = !r.error.empty() ? r.error : r.summary;
    if (r.status == "ok" || r.status == "unmet") {
      PlotOptions job;
      job.original_path = resolve(r.clip);
      job.edited_path = resolve(r.output);
      job.constraints_path = resolve(r.constraints);
      // A CSV report has no reader here: the rows then come from the constraint file.
      const bool json_report =
          !r.report.empty() && !r.report.ends_with(".csv") && !r.report.ends_with(".CSV");
      if (json_report) job.report_path = resolve(r.report);
      job.roles_path = resolve(r.roles);
      job.limits_path = resolve(r.limits);
      job.position_channels = r.position_channels;
      try {
        const LoadedEdit edit(job);
        plot::SetThumbnail(edit.input, &row);
        if (pages) {
          const std::string name = folder + "/" + PageName(r);
          row.link = name;
          out.Add((index_path.parent_path() / name).string(), edit.Html());
        }
      } catch (const std::runtime_error& e) {
        // A job whose files are gone or do not fit (InputError, IoError) costs its page only;
        // anything else is not a job's problem.
        if (!dynamic_cast<const InputError*>(&e) && !dynamic_cast<const IoError*>(&e)) throw;
        spdlog::warn("{}: warning: job '{}' is not drawn: {}", options.batch_path, r.key, e.what());
        row.detail += (row.detail.empty() ? "" : "; ") + std::string("not drawn: ") + e.what();
      }
    }
    rows.push_back(std::move(row));
  }
  if (pages) {
    std::error_code ec;
    fs::create_directories(index_path.parent_path() / folder, ec);
    if (ec) {
      throw IoError(fmt::format("{}: error: cannot create the folder of the job pages: {}",
                                (index_path.parent_path() / folder).string(), ec.message()));
    }
  }
  out.Add(options.output_path, plot::RenderOverviewHtml(options.batch_path, rows));
  out.Commit();
  return ExitCode::kOk;
}

}  // namespace

ExitCode RunPlot(const PlotOptions& options) {
  for (const std::string* in :
       {&options.original_path, &options.edited_path, &options.constraints_path,
        &options.report_path, &options.roles_path, &options.limits_path, &options.batch_path}) {
    if (!in->empty() && *in != "-" && options.output_path != "-" &&
        SamePath(options.output_path, *in)) {
      throw UsageError("-o would overwrite the input '" + *in + "' (" + options.output_path +
                       "); choose another output path");
    }
  }
  if (!options.batch_path.empty()) return RunPlotBatch(options);
  if (options.original_path.empty() || options.edited_path.empty()) {
    throw UsageError("mwarp plot: give the original and the edited clip (or --batch FILE)");
  }
  if (options.original_path == "-" && options.edited_path == "-") {
    throw UsageError("the original and the edited clip cannot both come from standard input");
  }
  const LoadedEdit edit(options);
  io::AtomicOutputs out;
  out.Add(options.output_path, edit.Html());
  out.Commit();
  return ExitCode::kOk;
}

}  // namespace mwarp::cli
