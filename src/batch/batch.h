// Edits from files, one or many: `mwarp edit` and `mwarp batch` (README "Editing a library").
//
// One edit (EditJob): the files and options `mwarp edit` takes on its command line. RunEditJob
// reads the files (--roles, --limits, the constraints, then the clip, in that order, as `mwarp
// edit` always has) and calls edit::RunJob; CommitEditJob writes its outputs atomically
// (io::AtomicOutputs). `mwarp edit` is exactly these two calls, and so is every batch job: a
// job's output bytes are those of `mwarp edit` given the same paths, whatever the thread count.
//
// Many edits (a batch):
// - Jobs come from a manifest (ReadManifest) or a folder (FolderJobs), each with a key: the
//   manifest's "output" as written (lexically normalised, '/' separators), or the clip's path
//   relative to --clips in the folder form. Keys are unique within a batch.
// - Paths. A manifest's relative paths are taken from the manifest's folder (a manifest
//   "lib/m.jsonl" with "clip": "a.bvh" reads "lib/a.bvh"; absolute paths stay as they are), but
//   a job names its files as the manifest writes them (lexically normalised): its report, its
//   results line, its fingerprint and the messages about the files' contents say "a.bvh"
//   however the manifest's own path is spelt ("lib/m.jsonl", "$PWD/lib/m.jsonl", from another
//   folder), exactly as `mwarp edit a.bvh ...` run in the manifest's folder would (load::EditFiles
//   base and At). A file that cannot be opened is named by the path opened. The folder form names
//   its files from the current folder: --clips, --constraints, --out and --reports given as
//   absolute paths inside the current folder are named relatively, as if so given.
// - What a manifest may name: control characters (U+0000..U+001F, U+007F) in a path are an error
//   of its line ("\u0000" in JSON, a raw NUL or a quoted line break in CSV); so is a byte that
//   is not UTF-8 (file:line:column). Outputs and reports must lie inside the folder of --contain
//   DIR, where they resolve (symbolic links of existing folders followed): by default the
//   manifest's folder (the current folder for a manifest on standard input), as tar and rsync
//   refuse ".." and absolute names unless told, since a manifest is often written by another
//   program; `--contain /` allows anywhere. The folder form writes --out/<path> and
//   --reports/<path> by construction; --contain checks it too when given. Inputs may be read
//   from anywhere.
// - Manifest, JSON Lines: one object per line; blank lines are skipped. Keys: "clip",
//   "constraints", "output" (strings, required), "report" (string: ".csv" gives CSV, else JSON),
//   "roles", "limits" (paths), "k" (integer >= 0), "swivel" ("keep" | "relative" | "table"),
//   "soft_reach" (number in [0, 0.5]), "strict" (true | false), "position_channels" ("add" |
//   "replace"), "numbers" ("input" | "shortest"), "out_of_range" ("error" | "skip" | "clamp"),
//   "far_targets" ("warn" | "error"). A key a line does not set takes the batch's value
//   (the command line's --k,
//   --swivel, ...). Unknown keys are errors.
// - Retarget jobs: a line with "to" (the target character's BVH, `mwarp retarget --to`) is a
//   retarget of its "clip" onto that character (load::RetargetFiles, retarget::Run with the
//   default retarget::Options), optionally with "map" (an earlier run's --write-map); it takes no
//   "constraints" and none of the edit's options (k, swivel, soft_reach, strict, numbers); its
//   "roles" are the source's role overrides (--source-roles), "limits" and
//   "position_channels" as `mwarp retarget`'s. The folder form with --to TARGET (and --map MAP)
//   instead of --constraints retargets every clip. A retarget job's outputs are those of `mwarp
//   retarget CLIP --to TO [--map MAP] -o OUTPUT [--report REPORT]` given the same paths; its
//   results line has "to" and "map" (edit lines have neither), "constraints_total" and "met"
//   count the hold keys, "worst_error" is the worst hold error, "summary" the retarget's line;
//   its fingerprint covers "to", "map" and their bytes too. Resume, shards and merge treat both
//   kinds alike.
// - Manifest, CSV (a name ending ".csv", any case): RFC 4180 (commas, double quotes, "" inside
//   quotes; LF or CRLF), a header row naming columns from the keys above (any order; "clip",
//   "constraints" and "output" required), one job per row; an empty cell leaves that key unset.
// - A manifest error (syntax, unknown or missing key, a bad value, an output or report that two
//   jobs share or that names another job's input, compared as files: io::PathResolver identities,
//   so symbolic links, symlinked folders and hard links are seen) is an InputError
//   "manifest:line[:column]: error: ..." and nothing runs. Errors found while running (a bad clip
//   or constraint file, an output that names its own input, a full disk) cost that job only
//   (JobResult::exit).
// - Folder form: every regular file named *.bvh (any case) under `clips` (recursing, symbolic
//   links to files followed, not to folders; not into the output and report folders), sorted by
//   relative path (bytes); the output is
//   out/<relative path>, the report (when `reports` is given) reports/<relative path without
//   .bvh>.report.json; one constraint file for all.
// - Output folders: a batch creates the folders of each job's output and report when missing
//   (`mwarp edit` does not), through io::MakeOutputFolders: only after the output path passed the
//   refusals of `-o` (no folder is created in /dev, /proc, /sys or through a link into /etc ...).
// - Shards (Shard, "I/N", 0 <= I < N): job j belongs to shard ShardOf(key_j, N) =
//   (the first 8 bytes of SHA-256(key_j), big-endian) mod N. So a job's shard depends on its key
//   and N alone: the same on every machine and run, whatever the job's line or the other jobs.
//   Shards are disjoint and their union is the batch; their sizes are balanced only on average.
// - Threads: `jobs` workers take the jobs largest clip first (by file size; ties in batch order),
//   so a batch does not end waiting on one long job; each worker holds one job's clip, outcome
//   and report at a time (at most `jobs` clips in memory), and a job's memory is freed before its
//   worker takes the next. A job throwing InputError, UsageError, IoError, ResourceError or
//   std::bad_alloc fails alone; a MWARP_ASSERT still aborts the process (it is a bug).
// - Results (JSON Lines, JobResult::ToJson), written like an output (io::Journal): a run holds
//   the results file's run lock from start to end (a second run, another shard on the same
//   file, is refused at once: exit 5); while running, one line is appended per finished job to
//   the journal beside it (one write(2) each, after the job's outputs are committed); at the end
//   the results file is replaced atomically by one line per job of this shard, in job order, and
//   the journal removed. The previous complete results file stays until then, also when the run
//   is killed. The results file may not be any job's file nor the manifest (compared as files).
//   A job's "fingerprint" is SHA-256 over the mwarp version, the job's paths as it names them,
//   the SHA-256 of each input file's bytes (clip, constraints, roles, limits) and its options.
//   Each line also holds "batch", the batch's id (BatchId: the same for every shard), and
//   "base", the manifest's folder relative to the results file's folder (where the names are
//   taken from). Without a results file nothing is hashed (JobResult's hashes and fingerprint
//   stay empty).
// - Resume: a job is skipped (its old line kept, with "resumed": true) when the last readable
//   line for its key, in the results file and then in a journal an interrupted run left, has the
//   same fingerprint, exit 0 or 4, and output (and report) whose SHA-256 on disk equals the one
//   recorded. Lines that do not parse (a kill during an append) are ignored: that job runs again.
//   Since a line is appended only after the job's commit and io::AtomicOutputs removes stale
//   temporaries of a target at its next commit, a batch killed at any moment (SIGKILL included)
//   and resumed ends with the outputs of an uninterrupted run and no temporary file. The journal
//   is not fsync()ed per line: after a power loss a job may run again, never be skipped wrongly
//   (its outputs are checked by hash).
// - Exit status of a batch (BatchExit): 0 every job met every constraint; 4 every job wrote its
//   outputs, some with unmet constraints (or, with strict, wrote nothing because of them);
//   8 (ExitCode::kJobsFailed) some jobs failed (bad input, I/O, resources): their outputs are not
//   written, every other job's are. Errors of the batch itself: 2 (command line), 3 (manifest),
//   5 (the results file), 7 (a worker thread that cannot be started: a thread or process limit).
// - Merge (MergeResults): the results files of the shards of one batch into one, by job index.
//   Every line must be a results line of one batch (the same "batch" id and "of"), with an index
//   below "of" and the shard its key hashes to; a job in two files is an error; jobs missing from
//   all of them count as failed. Memory follows the inputs' size, never "of" (a forged "of": 2e9
//   costs nothing: missing jobs are counted, the first ten named). The merged file is written
//   like a results file (io::Journal, so not while a shard writes it) and may not be one of the
//   inputs.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bvh/bvh.h"
#include "core/error.h"
#include "edit/edit.h"
#include "io/io.h"
#include "load/load.h"
#include "skeleton/skeleton.h"

namespace mwarp::batch {

// ---- A batch ----

// A retarget job's own files, as the job names them (paths as EditFiles' are): the target
// character ("to", --to) and an earlier run's map ("map", --map; empty = decide).
struct RetargetJob {
  std::string to, map;
};

struct Job {
  std::string key;       // unique in the batch: shard and resume key (see above)
  int line = 0;          // manifest line, 1-based; 0 in the folder form
  load::EditFiles edit;  // the job's files as it names them, with the folder they are in (base)
  // A retarget job (retarget jobs above): the source is edit.clip, the outputs edit.output and
  // edit.report, the source's role overrides edit.roles, the limits edit.limits; nullopt = an
  // edit job.
  std::optional<RetargetJob> retarget;
  // The place (io::PathResolver::Where) its output and report must lie in, checked again before
  // their folders are created; empty = anywhere.
  std::string contain;
};

// Jobs of the manifest at `path` ("-" = standard input, paths relative to the current folder).
// Keys the manifest does not set take the values of `defaults` (whose path fields other than
// roles and limits are ignored). `contain`: --contain DIR, empty = the manifest's folder.
// Throws InputError (see above), IoError.
std::vector<Job> ReadManifest(const std::string& path, const load::EditFiles& defaults,
                              const std::string& contain = "");
// Manifest jobs from text already read (`source` names it; paths relative to `base`; `contain`
// empty = `base`).
std::vector<Job> ParseManifest(std::string_view text, const std::string& source,
                               const std::string& base, const load::EditFiles& defaults,
                               const std::string& contain = "");
// The folder form. `reports` empty = no reports; `contain` empty = no containment beyond the
// form's own; `retarget` given (--to, --map): retarget jobs, `constraints` empty. Throws IoError (a
// folder that cannot be read), InputError (no clip found, a file name with a control character or
// not UTF-8).
std::vector<Job> FolderJobs(const std::string& clips, const std::string& constraints,
                            const std::string& out, const std::string& reports,
                            const load::EditFiles& defaults, const std::string& contain = "",
                            const std::optional<RetargetJob>& retarget = std::nullopt);
// The id of a batch: SHA-256 (64 hex digits) over its jobs in order (key, the paths as the jobs
// name them, options). The same for every shard and spelling of the manifest's path; another
// job, path or option gives another id.
std::string BatchId(const std::vector<Job>& jobs);

struct Shard {
  int index = 0;  // 0-based, < count
  int count = 1;
};
// "I/N" with 0 <= I < N; UsageError otherwise.
Shard ParseShard(const std::string& text);
// The shard of a job with this key among `count` shards (see above).
int ShardOf(const std::string& key, int count);

enum class JobStatus { kOk, kUnmet, kFailed };

// One line of a results file.
struct JobResult {
  int index = 0;  // the job's index in the batch (manifest order), 0-based
  int of = 0;     // the number of jobs in the batch (every shard)
  std::string key;
  Shard shard;
  load::EditFiles job;
  std::optional<RetargetJob> retarget;  // a retarget job's "to" and "map"
  load::InputHashes inputs;
  load::RetargetHashes retarget_inputs;  // a retarget job's: of "to" and "map"
  std::string fingerprint;               // empty when the inputs could not be read
  ExitCode exit = ExitCode::kOk;         // what `mwarp edit` would exit with for this job
  std::string error;                     // the error message (exit not 0 or 4), else empty
  int constraints = 0, met = 0, unreachable = 0, limited = 0;
  std::vector<int> unmet;    // indices of the unmet constraints, file order
  double worst_error = 0.0;  // file units
  int frames = 0, frames_changed = 0;
  std::string output_sha256, report_sha256;  // of what was written; empty if nothing
  std::vector<std::string> warnings;         // the clip's parse warnings
  std::string summary;  // edit::Summary, "5 of 5 constraints met, ..." (empty on failure)
  std::vector<std::string> unmet_messages;  // edit::UnmetMessages
  double seconds = 0.0;                     // wall time of the job
  bool resumed = false;                     // skipped by --resume: this is the earlier run's record
  std::string version;                      // mwarp version that ran it
  std::string batch;                        // BatchId of the batch it belongs to
  // The folder the paths in `job` are taken from (the manifest's), relative to the results
  // file's folder ("." for the same folder; absolute when no relative path leads there).
  std::string base;

  JobStatus status() const;
  // One line of JSON, no newline. Keys in a fixed order.
  std::string ToJson() const;
  // Reads a line written by ToJson; nullopt for anything else.
  static std::optional<JobResult> FromJson(std::string_view line);
};

// Fingerprint of a job (see above) from its input hashes; a retarget job's also over its "to"
// and "map" paths, their hashes and its retarget options.
std::string Fingerprint(const load::EditFiles& job, const load::InputHashes& inputs,
                        const std::optional<RetargetJob>& retarget = std::nullopt,
                        const load::RetargetHashes& retarget_inputs = {});

struct BatchOptions {
  int threads = 1;           // --jobs N (>= 1)
  Shard shard;               // --shard I/N
  std::string results_path;  // --results FILE; empty = none
  bool resume = false;       // --resume (needs results_path)
  std::string manifest;      // the manifest's path (the results file may not be it); "" = none
  bool dry_run = false;      // --dry-run: MakePlan reads the results but takes no lock
};

// What a run would do: the jobs of the shard, each either to run or carried over.
struct Plan {
  int total = 0;             // jobs in the batch (all shards)
  std::vector<int> indices;  // the shard's jobs, batch order
  // Per entry of `indices`: the earlier record when --resume skips the job.
  std::vector<std::optional<JobResult>> carried;
  std::vector<Job> jobs;  // the whole batch
  std::string batch;      // BatchId(jobs)
  std::string base;       // JobResult::base of this run's lines
  // The results file's journal, its run lock held (with a results file, not with dry_run).
  std::shared_ptr<io::Journal> journal;
  int to_run() const;
};

// UsageError for options that do not go together: resume without a results file, "-" as the
// results file, threads below 1.
void CheckOptions(const BatchOptions& options);
// CheckOptions, then selects the shard; with a results file (and not dry_run) opens its journal
// (io::Journal: creates its folders, takes its run lock: IoError when another run holds it);
// with resume, reads the results file and the journal an interrupted run left and checks each
// job (hashing its inputs and recorded outputs). UsageError: resume without a results file, a
// results file that is one of the jobs' files or the manifest.
Plan MakePlan(std::vector<Job> jobs, const BatchOptions& options);

struct Progress {
  int done = 0, total = 0;  // jobs of the shard finished (carried ones included) / all
  int failed = 0, unmet = 0;
  int ran = 0;         // jobs run by this process so far
  double seconds = 0;  // since the run started
};

// Runs the plan with options.threads workers. `on_done` is called (one at a time, from the
// worker threads) after each job that ran, and once with nothing for the carried ones at the
// start. Returns the shard's results in batch order. Throws IoError when the results file cannot
// be written (jobs already committed stay), ResourceError when a worker thread cannot be started
// (after the workers already started have finished).
std::vector<JobResult> RunPlan(
    const Plan& plan, const BatchOptions& options,
    const std::function<void(const JobResult*, const Progress&)>& on_done);

struct Totals {
  int jobs = 0, ok = 0, unmet = 0, failed = 0, missing = 0, resumed = 0;
  double seconds = 0.0;  // sum of the jobs' times
};
Totals Count(const std::vector<JobResult>& results);
// 0, 4 or 8 (see above).
ExitCode BatchExit(const Totals& totals);

struct Merged {
  std::vector<JobResult> results;  // by index
  int total = 0;                   // jobs in the batch (the records' "of")
  int missing = 0;                 // jobs no file holds
  std::vector<int> first_missing;  // the first (at most 10) of them, by index
};
// Reads results files (a line that does not parse is an InputError "file:line: error: ..."),
// keeps each file's last line per key; a key in two files, lines of different batches (another
// "batch" id or "of"), an index not below "of" or a line in a shard its key does not hash to is
// an InputError.
Merged MergeResults(const std::vector<std::string>& paths);
// One JSON line per result, newline-terminated (a results file's text).
std::string ResultsText(const std::vector<JobResult>& results);

}  // namespace mwarp::batch
