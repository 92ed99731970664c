// `mwarp batch`: many edits from a manifest or a folder (cli.h AddBatch; batch.h).
#include "batch/batch.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli/cli.h"
#include "cli/common.h"
#include "io/io.h"

namespace mwarp::cli {

namespace {

struct Args {
  // The jobs: a manifest (JSON Lines, or CSV when it ends ".csv"; batch.h), or the folder form
  // --clips DIR --constraints FILE --out DIR [--reports DIR]; exactly one of the two.
  std::string manifest;
  std::string clips_dir, constraints_path, out_dir, reports_dir;
  // Folder form of retarget jobs: --to TARGET (instead of --constraints) [--map MAP].
  std::string to, map;
  load::EditFiles defaults;        // --k, --swivel, --soft-reach, --strict, --roles, --limits, ...
  std::optional<int> jobs;         // --jobs N; default: the cores
  std::string shard;               // --shard I/N; empty = the whole batch
  std::string results_path;        // --results FILE
  bool resume = false;             // --resume
  bool dry_run = false;            // --dry-run: list what would run on standard output, run nothing
  std::vector<std::string> merge;  // --merge FILES: merge shards' results instead of running
  std::string contain;             // --contain DIR; empty = the manifest's folder (batch.h)
};

// "75 jobs: 70 ok, 3 unmet, 2 failed (12 resumed)".
std::string Counts(const batch::Totals& t) {
  std::string s = fmt::format("{} job{}: {} ok, {} unmet, {} failed", t.jobs + t.missing,
                              t.jobs + t.missing == 1 ? "" : "s", t.ok, t.unmet, t.failed);
  if (t.missing > 0) s += fmt::format(", {} missing", t.missing);
  if (t.resumed > 0) s += fmt::format(" ({} resumed)", t.resumed);
  return s;
}

// The progress bar on standard error: "[=====>    ] 120/1000 jobs, 2 failed, 35.2 jobs/s, 25 s
// left", redrawn in place at most every 100 ms and cleared before any other line.
class Bar {
 public:
  explicit Bar(bool on) : on_(on) {}
  void Clear() {
    if (on_ && drawn_) std::fputs("\r\033[K", stderr);
    drawn_ = false;
  }
  void Draw(const batch::Progress& p, bool force) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && drawn_ && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    constexpr int kWidth = 30;
    const int filled = p.total > 0 ? kWidth * p.done / p.total : kWidth;
    std::string bar(static_cast<std::size_t>(filled), '=');
    if (filled < kWidth)
      bar += '>' + std::string(static_cast<std::size_t>(kWidth - filled - 1), ' ');
    const double rate = p.seconds > 0 ? p.ran / p.seconds : 0.0;
    std::string left = "";
    if (rate > 0 && p.done < p.total)
      left = fmt::format(", {:.0f} s left", (p.total - p.done) / rate);
    std::fprintf(stderr, "\r\033[K[%s] %d/%d jobs, %d failed, %.1f jobs/s%s", bar.c_str(), p.done,
                 p.total, p.failed, rate, left.c_str());
    std::fflush(stderr);
    drawn_ = true;
  }

 private:
  bool on_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_;
};

void LogJob(const batch::JobResult& r) {
  for (const std::string& w : r.warnings) spdlog::warn("{}", w);
  switch (r.status()) {
    case batch::JobStatus::kFailed:  // as mwarp edit prints it, and which job it was
      spdlog::error("{} (job {})", r.error, r.key);
      break;
    case batch::JobStatus::kUnmet:
      spdlog::warn("{}: warning: {}{}, {:.1f} ms", r.job.At(r.job.output), r.summary,
                   r.job.options.strict ? " (--strict: nothing written)" : "", r.seconds * 1e3);
      for (const std::string& m : r.unmet_messages) {
        spdlog::debug("{}: warning: {}", r.job.constraints, m);
      }
      break;
    case batch::JobStatus::kOk:
      spdlog::debug("{}: {}, {:.1f} ms", r.job.At(r.job.output), r.summary, r.seconds * 1e3);
      break;
  }
}

ExitCode Merge(const Args& o) {
  if (!o.manifest.empty() || !o.clips_dir.empty() || o.resume || o.dry_run || !o.shard.empty() ||
      !o.contain.empty()) {
    throw UsageError(
        "--merge takes results files only (with --results FILE for the merged file); no "
        "manifest, --clips, --resume, --dry-run, --shard or --contain");
  }
  if (o.results_path == "-") throw UsageError("--results must name a file");
  for (const std::string& in : o.merge) {
    if (!o.results_path.empty() && load::SamePath(in, o.results_path)) {
      throw UsageError("--results " + o.results_path + " is one of the files to merge (" + in +
                       "); choose another merged file");
    }
  }
  batch::Merged m = batch::MergeResults(o.merge);
  batch::Totals t = batch::Count(m.results);
  t.missing = m.missing;
  for (const int index : m.first_missing) {
    spdlog::error("batch: error: job {} of {} is in none of the results files", index, m.total);
  }
  const int unnamed = m.missing - static_cast<int>(m.first_missing.size());
  if (unnamed > 0) spdlog::error("batch: error: ... {} more", unnamed);
  if (!o.results_path.empty()) {
    io::Journal out(o.results_path, /*keep=*/false);  // not while another run writes it
    out.Commit(batch::ResultsText(m.results));
  }
  spdlog::info("batch: merged {} file{}: {}", o.merge.size(), o.merge.size() == 1 ? "" : "s",
               Counts(t));
  return batch::BatchExit(t);
}

// Runs the jobs (batch.h), prints one summary line on standard error (and a progress bar when it
// is a terminal and -q is not given), writes the results file. 0 / 4 / 8 (batch::BatchExit); with
// --merge, the merged batch's. Errors of the batch itself throw as the other commands do.
ExitCode Run(const Args& o) {
  if (!o.merge.empty()) return Merge(o);
  ValidateEditOptions(o.defaults.options);
  const auto start = std::chrono::steady_clock::now();
  const bool folder = !o.clips_dir.empty() || !o.out_dir.empty() || !o.constraints_path.empty() ||
                      !o.reports_dir.empty() || !o.to.empty() || !o.map.empty();
  if (o.manifest.empty() == !folder) {
    throw UsageError(
        "mwarp batch: give a manifest (mwarp batch MANIFEST) or the folder form (--clips DIR "
        "--constraints FILE or --to TARGET --out DIR [--reports DIR]), not both (a manifest's "
        "retarget jobs name their own \"to\" and \"map\")");
  }
  if (folder &&
      (o.clips_dir.empty() || o.out_dir.empty() || o.constraints_path.empty() == o.to.empty())) {
    throw UsageError(
        "mwarp batch: the folder form needs --clips DIR, --out DIR and one of --constraints "
        "FILE (edits) or --to TARGET (retargets)");
  }
  if (!o.map.empty() && o.to.empty()) {
    throw UsageError("mwarp batch: --map is a retarget's: give --to TARGET too");
  }
  std::optional<batch::RetargetJob> retarget;
  if (!o.to.empty()) retarget = batch::RetargetJob{o.to, o.map};
  batch::BatchOptions options;
  options.threads =
      o.jobs.value_or(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  if (!o.shard.empty()) options.shard = batch::ParseShard(o.shard);
  options.results_path = o.results_path;
  options.resume = o.resume;
  options.manifest = o.manifest;
  options.dry_run = o.dry_run;
  batch::CheckOptions(options);
  std::vector<batch::Job> jobs =
      folder ? batch::FolderJobs(o.clips_dir, o.constraints_path, o.out_dir, o.reports_dir,
                                 o.defaults, o.contain, retarget)
             : batch::ReadManifest(o.manifest, o.defaults, o.contain);
  const batch::Plan plan = batch::MakePlan(std::move(jobs), options);
  const std::string scope = options.shard.count > 1
                                ? fmt::format(" (shard {}/{}: {} of {} jobs)", options.shard.index,
                                              options.shard.count, plan.indices.size(), plan.total)
                                : "";

  if (o.dry_run) {
    std::string out;
    for (std::size_t n = 0; n < plan.indices.size(); ++n) {
      const batch::Job& j = plan.jobs[static_cast<std::size_t>(plan.indices[n])];
      out += fmt::format("{}\t{}\t{}\t{}\t{}\n", plan.carried[n] ? "skip" : "run", j.key,
                         j.edit.At(j.edit.clip),
                         j.retarget ? j.edit.At(j.retarget->to) : j.edit.At(j.edit.constraints),
                         j.edit.At(j.edit.output));
    }
    WriteStdout(out);
    spdlog::info("batch{}: dry run: {} job{} would run, {} done and unchanged (skipped)", scope,
                 plan.to_run(), plan.to_run() == 1 ? "" : "s",
                 static_cast<int>(plan.indices.size()) - plan.to_run());
    return ExitCode::kOk;
  }

  Bar bar(isatty(STDERR_FILENO) == 1 && spdlog::should_log(spdlog::level::info));
  const std::vector<batch::JobResult> results =
      batch::RunPlan(plan, options, [&](const batch::JobResult* r, const batch::Progress& p) {
        if (r) {
          bar.Clear();
          LogJob(*r);
        }
        bar.Draw(p, r == nullptr || p.done == p.total);
      });
  bar.Clear();
  const batch::Totals t = batch::Count(results);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int ran = t.jobs - t.resumed;
  spdlog::info("batch{}: {}; {:.1f} s, {:.1f} jobs/s", scope, Counts(t), seconds,
               seconds > 0 ? ran / seconds : 0.0);
  return batch::BatchExit(t);
}

}  // namespace

void AddBatch(CLI::App& app, Commands* commands) {
  auto options = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "Edit many clips: a manifest (JSON Lines or CSV) or a folder, in threads, resumable, "
      "shardable (exit 0 all met, 4 some unmet, 8 some jobs failed)");
  cmd->add_option("manifest", options->manifest,
                  "Jobs, one per line: JSON Lines {\"clip\", \"constraints\", \"output\", "
                  "\"report\", ...} (a retarget: \"to\" and \"map\" instead of "
                  "\"constraints\") or CSV (*.csv) with those columns; paths relative to its "
                  "folder");
  cmd->add_option("--clips", options->clips_dir, "Folder form: every *.bvh under DIR (recursing)");
  cmd->add_option("--constraints", options->constraints_path,
                  "Folder form: the constraint file for every clip");
  cmd->add_option("--to", options->to,
                  "Folder form: retarget every clip onto this character's BVH (instead of "
                  "--constraints; mwarp retarget --to)");
  cmd->add_option("--map", options->map,
                  "Folder form with --to: reuse this map of an earlier retarget (--write-map)");
  cmd->add_option("--out", options->out_dir, "Folder form: edited clips go to DIR/<same path>");
  cmd->add_option("--reports", options->reports_dir,
                  "Folder form: reports go to DIR/<same path>.report.json");
  cmd->add_option("--jobs", options->jobs, "Jobs run at once, in threads (default: the cores)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--shard", options->shard,
                  "Run only shard I of N (0-based, I/N): a job's shard is a hash of its key");
  cmd->add_option("--results", options->results_path,
                  "Results file, JSON Lines: one line per job (status, errors, hashes, time)");
  cmd->add_flag("--resume", options->resume,
                "Skip jobs the results file records as done whose inputs, options and outputs "
                "are unchanged");
  cmd->add_flag("--dry-run", options->dry_run, "List the jobs that would run (and skip); run none");
  cmd->add_option("--contain", options->contain,
                  "Outputs and reports must lie inside DIR (where they resolve; default: the "
                  "manifest's folder; --contain / allows anywhere)");
  cmd->add_option("--merge", options->merge,
                  "Merge the shards' results files into one summary (and --results FILE)")
      ->expected(1, -1);
  load::EditFiles& d = options->defaults;
  cmd->add_option("--roles", d.roles, "Role overrides for every job (a job's \"roles\" wins)");
  cmd->add_option("--limits", d.limits, "Joint limits file for every job");
  AddEditOptions(cmd, &d.options);  // every job's default; a job's own keys win
  commands->push_back({cmd, [options] { return Run(*options); }});
}

}  // namespace mwarp::cli
