// `mwarp plot`: the page of an edit from its files, the page of `mwarp edit --plot`, and the
// overview of a batch (cli.h AddPlot; plot/plot.h draws).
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
#include <system_error>
#include <utility>
#include <vector>

#include "cli/cli.h"
#include "cli/common.h"
#include "cli/plot_page.h"
#include "io/io.h"
#include "load/load.h"

namespace mwarp::cli {

std::string EditPage(const load::EditFiles& files, const edit::Outcome& outcome) {
  const figure::Figure& fig = *outcome.figure;
  const bvh::Clip& clip = fig.clip();
  plot::Request request;
  request.original_name = files.clip;
  request.edited_name = files.output;
  request.constraints_name = files.constraints;
  request.report_name = files.report;
  request.original = clip.values;
  request.edited = outcome.values;
  request.keys =
      plot::KeysFromReport(outcome.record, fig.skeleton(), clip.num_frames, files.output);
  request.report = outcome.record;
  request.figure = &fig;
  return plot::Run(request).html;
}

namespace {

struct Args {
  load::PlotFiles files;
  std::string batch;   // --batch results.jsonl: the batch overview instead of one edit
  std::string output;  // -o: the page, "-" = standard output. Required.
};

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
    r.position_channels = ValueOf(skeleton::kPositionModes, text(o, "position_channels"));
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
ExitCode RunBatchPage(const Args& options) {
  if (!options.files.original.empty() || !options.files.edited.empty()) {
    throw UsageError("mwarp plot --batch takes no clips (the results file names them)");
  }
  namespace fs = std::filesystem;
  const std::string text = load::ReadBytes(options.batch);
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
      spdlog::warn("{}:{}: warning: not a result line, skipped", options.batch, number);
    }
  }
  std::vector<ResultLine> lines;
  for (auto& [key, r] : by_key) lines.push_back(std::move(r));
  std::stable_sort(lines.begin(), lines.end(),
                   [](const ResultLine& a, const ResultLine& b) { return a.index < b.index; });

  // Job pages beside the overview, in <stem>_jobs/ (none when the overview goes to a descriptor).
  const bool pages = options.output != "-" && !options.output.starts_with("/dev/") &&
                     !options.output.starts_with("/proc/");
  const fs::path index_path(options.output);
  const std::string folder = index_path.stem().string() + "_jobs";
  const fs::path base = fs::path(options.batch).parent_path();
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
      load::PlotFiles job;
      job.original = resolve(r.clip);
      job.edited = resolve(r.output);
      job.constraints = resolve(r.constraints);
      // A CSV report has no reader here: the rows then come from the constraint file.
      const bool json_report =
          !r.report.empty() && !r.report.ends_with(".csv") && !r.report.ends_with(".CSV");
      if (json_report) job.report = resolve(r.report);
      job.roles = resolve(r.roles);
      job.limits = resolve(r.limits);
      job.position_channels = r.position_channels;
      try {
        const std::unique_ptr<const load::LoadedPlot> edit = load::LoadPlot(job);
        LogClipWarnings(edit->original);
        LogClipWarnings(edit->edited);
        plot::SetThumbnail(edit->request, &row);
        if (pages) {
          const std::string name = folder + "/" + PageName(r);
          row.link = name;
          out.Add((index_path.parent_path() / name).string(), plot::Run(edit->request).html);
        }
      } catch (const std::runtime_error& e) {
        // A job whose files are gone or do not fit (InputError, IoError) costs its page only;
        // anything else is not a job's problem.
        if (!dynamic_cast<const InputError*>(&e) && !dynamic_cast<const IoError*>(&e)) throw;
        spdlog::warn("{}: warning: job '{}' is not drawn: {}", options.batch, r.key, e.what());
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
  out.Add(options.output, plot::RenderOverviewHtml(options.batch, rows));
  out.Commit();
  return ExitCode::kOk;
}

// The page of one edit (plot/plot.h) from the original and the edited clip, with the rows of
// --report or --constraints, written atomically to -o. With --batch (no clips): the overview of a
// batch's results file and each drawable job's page in <-o's stem>_jobs/ beside it, all in one
// atomic commit; a job whose files cannot be drawn is listed with the reason (a warning), not
// drawn. kOk.
ExitCode Run(const Args& args) {
  load::CheckOutputs({args.batch}, {{"-o", args.output}});
  load::CheckPlotPaths(args.files, args.output);
  if (!args.batch.empty()) return RunBatchPage(args);
  if (args.files.original.empty() || args.files.edited.empty()) {
    throw UsageError("mwarp plot: give the original and the edited clip (or --batch FILE)");
  }
  const std::unique_ptr<const load::LoadedPlot> edit = load::LoadPlot(args.files);
  LogClipWarnings(edit->original);
  LogClipWarnings(edit->edited);
  io::AtomicOutputs out;
  out.Add(args.output, plot::Run(edit->request).html);
  out.Commit();
  return ExitCode::kOk;
}

}  // namespace

void AddPlot(CLI::App& app, Commands* commands) {
  auto args = std::make_shared<Args>();
  load::PlotFiles& f = args->files;
  CLI::App* cmd = app.add_subcommand(
      "plot", "Draw an edit (trajectories, curves, poses, speeds) as one self-contained HTML page");
  cmd->add_option("original", f.original, "Original BVH clip ('-' = standard input)");
  cmd->add_option("edited", f.edited, "Edited BVH clip");
  cmd->add_option("--constraints", f.constraints,
                  "Constraint file of the edit: rows, windows, targets");
  cmd->add_option("--report", f.report,
                  "JSON report of the edit (mwarp edit --report): rows with their status");
  cmd->add_option("--roles", f.roles, "Role overrides file");
  cmd->add_option("--limits", f.limits, "Joint limits file (the limits drawn)");
  cmd->add_option("--batch", args->batch,
                  "A batch's results file: draw the overview page of the batch instead");
  cmd->add_option("--paths", f.paths,
                  "Also draw these effectors' trajectories, e.g. left_foot,right_foot")
      ->delimiter(',');
  cmd->add_option("-o,--output", args->output, "The page, HTML ('-' = standard output)")
      ->required();
  AddPositionChannels(cmd, &f.position_channels);
  commands->push_back({cmd, [args] { return Run(*args); }});
}

}  // namespace mwarp::cli
