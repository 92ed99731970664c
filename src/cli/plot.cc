// `mwarp plot`: the page of an edit from its files, the page of `mwarp edit --plot`, and the
// overview of a batch (cli.h AddPlot; plot/plot.h draws).
#include "plot/plot.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <new>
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
  // --read-from DIR: with --batch, folders whose files the overview may also read (beside the
  // batch's own: the results file's folder and the folder its lines name files from).
  std::vector<std::string> read_from;
};

// One line of a batch's results file (the batch module's JobResult::ToJson: src/batch/batch.h,
// "Results"), the fields the overview shows.
struct ResultLine {
  int index = 0;
  std::string key, status, error, summary;
  std::string clip, constraints, output, report, roles, limits;
  std::optional<std::string> base;  // the folder of the names, relative to the results file's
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
  if (j.contains("base") && j["base"].is_string()) r.base = j["base"].get<std::string>();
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

// The job files of a results line as `plot` reads them: the names of the line, taken from the
// folder the line names them from (its "base", relative to the results file's folder; a line
// without one: the results file's folder).
load::PlotFiles JobFiles(const ResultLine& r, const std::string& results_folder) {
  namespace fs = std::filesystem;
  load::PlotFiles job;
  const fs::path folder = results_folder.empty() ? fs::path(".") : fs::path(results_folder);
  job.base =
      (r.base ? (fs::path(*r.base).is_absolute() ? fs::path(*r.base) : folder / *r.base) : folder)
          .lexically_normal()
          .generic_string();
  job.original = r.clip;
  job.edited = r.output;
  job.constraints = r.constraints;
  // A CSV report has no reader here: the rows then come from the constraint file.
  const bool json_report =
      !r.report.empty() && !r.report.ends_with(".csv") && !r.report.ends_with(".CSV");
  if (json_report) job.report = r.report;
  job.roles = r.roles;
  job.limits = r.limits;
  job.position_channels = r.position_channels;
  return job;
}

// Whether the folder a line names its files from is one of the batch's own folders: the results
// file's folder or below it, or at most one level up ("..", "../lib": a manifest beside the
// folder of the results files, as the Slurm example has it). A base farther away (absolute, or
// "../.." and up) is what a forged line would give to reach any file: its files are read only
// inside --read-from folders.
bool TrustedBase(const ResultLine& r) {
  namespace fs = std::filesystem;
  if (!r.base) return true;  // the results file's folder
  const fs::path b = fs::path(*r.base).lexically_normal();
  if (b.is_absolute()) return false;
  int ups = 0;
  for (const fs::path& part : b) {
    if (part == "..") ++ups;
  }
  return ups <= 1 && (ups == 0 || *b.begin() == "..");
}

// The files of `job` that are given, as opened.
std::vector<std::string> FilesOf(const load::PlotFiles& job) {
  std::vector<std::string> files;
  for (const std::string* p :
       {&job.original, &job.edited, &job.constraints, &job.report, &job.roles, &job.limits}) {
    if (!p->empty() && *p != "-") files.push_back(job.At(*p));
  }
  return files;
}

// The overview of a batch (cli.h, RunPlot with --batch). It reads only the results file and the
// files its lines name inside the batch's folders (the results file's folder, the folder each
// line names its files from, and --read-from), and writes only the overview and the job pages
// (checked like -o, never over a file a line names).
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
  const std::string results_folder = fs::path(options.batch).parent_path().string();
  io::PathResolver resolver;
  // Every file a line names, by identity: no page may replace one (-o naming a job's BVH).
  std::map<std::string, std::string> named;  // identity -> the file as opened
  std::vector<load::PlotFiles> jobs;
  for (const ResultLine& r : lines) {
    jobs.push_back(JobFiles(r, results_folder));
    for (const std::string& f : FilesOf(jobs.back())) {
      const std::string id = resolver.Identity(f);
      if (!id.empty()) named.emplace(id, f);
    }
  }
  named.emplace(resolver.Identity(options.batch), options.batch);
  const auto check_page = [&](const std::string& page, const std::string& flag) {
    const auto it = named.find(resolver.Identity(page));
    if (it != named.end()) {
      throw UsageError(flag + " " + page + " would overwrite " + it->second +
                       ", a file of the batch; choose another output path");
    }
  };
  if (options.output != "-") check_page(options.output, "-o");
  // The folders the overview may read from.
  std::vector<std::string> readable = {
      resolver.Where(results_folder.empty() ? "." : results_folder)};
  for (const std::string& dir : options.read_from) readable.push_back(resolver.Where(dir));
  io::AtomicOutputs out;
  std::vector<plot::OverviewRow> rows;
  std::string first_page;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const ResultLine& r = lines[n];
    const load::PlotFiles& job = jobs[n];
    plot::OverviewRow row;
    row.job = r.key;
    row.status = r.status;
    row.detail = !r.error.empty() ? r.error : r.summary;
    row.clip = r.clip;
    row.constraints = r.constraints;
    if (r.status == "ok" || r.status == "unmet") {
      try {
        std::vector<std::string> allowed = readable;
        if (TrustedBase(r)) allowed.push_back(resolver.Where(job.base));
        for (const std::string& f : FilesOf(job)) {
          const std::string where = resolver.Where(f);
          if (std::none_of(allowed.begin(), allowed.end(),
                           [&](const std::string& a) { return io::IsInside(where, a); })) {
            throw IoError(f + ": error: not read: it lies outside the batch's folders (" +
                          allowed[0] + ", " + allowed.back() + "; --read-from DIR adds one)");
          }
        }
        const std::unique_ptr<const load::LoadedPlot> edit = load::LoadPlot(job);
        LogClipWarnings(edit->original);
        LogClipWarnings(edit->edited);
        plot::SetThumbnail(edit->request, &row);
        if (pages) {
          const std::string name = folder + "/" + PageName(r);
          const std::string page = (index_path.parent_path() / name).string();
          check_page(page, "the page");
          if (first_page.empty()) first_page = page;
          row.link = name;
          out.Add(page, plot::Run(edit->request).html);
        }
      } catch (const UsageError&) {
        throw;  // a page over a file of the batch: the command's error
      } catch (const std::exception& e) {
        // A job whose files are gone, unreadable, outside the batch's folders or do not fit
        // (InputError, IoError, ResourceError, std::bad_alloc) costs its page only; anything else
        // is not a job's problem.
        const bool job_error =
            dynamic_cast<const InputError*>(&e) || dynamic_cast<const IoError*>(&e) ||
            dynamic_cast<const ResourceError*>(&e) || dynamic_cast<const std::bad_alloc*>(&e);
        if (!job_error) throw;
        const std::string why =
            dynamic_cast<const std::bad_alloc*>(&e) ? "out of memory" : e.what();
        spdlog::warn("{}: warning: job '{}' is not drawn: {}", options.batch, r.key, why);
        row.detail += (row.detail.empty() ? "" : "; ") + std::string("not drawn: ") + why;
      }
    }
    rows.push_back(std::move(row));
  }
  // The pages' folder (or, with no job drawn, the overview's), created only after the path passed
  // the refusals of an output.
  io::MakeOutputFolders(first_page.empty() ? options.output : first_page);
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
  cmd->add_option("--read-from", args->read_from,
                  "With --batch: also read job files inside DIR (default: only the batch's "
                  "folders)");
  cmd->add_option("--paths", f.paths,
                  "Also draw these effectors' trajectories, e.g. left_foot,right_foot")
      ->delimiter(',');
  cmd->add_option("-o,--output", args->output, "The page, HTML ('-' = standard output)")
      ->required();
  AddPositionChannels(cmd, &f.position_channels);
  commands->push_back({cmd, [args] { return Run(*args); }});
}

}  // namespace mwarp::cli
