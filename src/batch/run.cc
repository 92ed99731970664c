// Running a batch: plan (shard, resume), worker threads, the results file, merging (batch.h).
#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <new>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "batch/batch.h"
#include "core/version.h"
#include "hash/sha256.h"
#include "io/io.h"
#include "load/load.h"
#include "retarget/retarget.h"

namespace mwarp::batch {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

std::string PositionName(const std::optional<skeleton::PositionMode>& m) {
  if (!m) return "detect";
  return std::string(skeleton::PositionModeName(*m));
}

ordered_json Options(const load::EditFiles& j) {
  const edit::Options& e = j.options;
  ordered_json o;
  o["k"] = e.k ? ordered_json(*e.k) : ordered_json(nullptr);
  o["swivel"] = ik::SwivelModeName(e.swivel);
  o["soft_reach"] = e.soft_reach;
  o["strict"] = e.strict;
  o["roles"] = j.roles;
  o["limits"] = j.limits;
  o["position_channels"] = PositionName(e.position_channels);
  o["numbers"] = NameOf(edit::kNumberFormats, e.numbers);
  // Written only when not the default, so that results of earlier runs keep their bytes.
  if (e.out_of_range != constraints::OutOfRange::kError) {
    o["out_of_range"] = NameOf(constraints::kOutOfRanges, e.out_of_range);
  }
  if (e.far_targets_error) o["far_targets"] = "error";
  return o;
}

// The input hashes as a results line and a fingerprint hold them (a retarget job's with "to"
// and "map"; an edit job's exactly as before retarget jobs existed).
ordered_json Inputs(const load::InputHashes& h, const load::RetargetHashes* retarget) {
  ordered_json o = {
      {"clip", h.clip}, {"constraints", h.constraints}, {"roles", h.roles}, {"limits", h.limits}};
  if (retarget) {
    o["to"] = retarget->to;
    o["map"] = retarget->map;
  }
  return o;
}

// The retarget options of a batch's retarget job (retarget::Options' defaults: a manifest sets
// none of them), by name, for its fingerprint.
ordered_json RetargetOptions() {
  const retarget::Options o;
  return {{"source_pose", retarget::PoseChoiceName(o.source_pose)},
          {"target_pose", retarget::PoseChoiceName(o.target_pose)},
          {"scale", retarget::ScaleChoiceName(o.scale)},
          {"contacts", NameOf(retarget::kContactsModes, o.contacts)},
          {"hands", NameOf(retarget::kHandsModes, o.hands)},
          {"fps", retarget::FpsChoiceName(o.fps)},
          {"hold_seconds", o.hold_seconds}};
}

// The files of a retarget job, as `mwarp retarget` takes them (batch.h).
load::RetargetFiles RetargetFilesOf(const Job& job) {
  load::RetargetFiles f;
  f.source = job.edit.clip;
  f.target = job.retarget->to;
  f.map = job.retarget->map;
  f.output = job.edit.output;
  f.report = job.edit.report;
  f.source_roles = job.edit.roles;
  f.limits = job.edit.limits;
  f.position_channels = job.edit.options.position_channels;
  f.base = job.edit.base;
  return f;
}

// SHA-256 of a regular file's bytes; empty when it is not one or cannot be read.
std::string HashFile(const std::string& path) {
  std::error_code ec;
  if (path.empty() || !fs::is_regular_file(path, ec)) return "";
  try {
    return hash::Sha256Hex(io::ReadWholeFile(path));
  } catch (const std::exception&) {
    return "";
  }
}

// The input hashes of a job, as load::LoadEdit computes them; nullopt when a file cannot be read.
struct Hashes {
  load::InputHashes inputs;
  load::RetargetHashes retarget;
};
std::optional<Hashes> HashInputs(const Job& j) {
  const load::EditFiles& job = j.edit;
  Hashes h;
  const std::string none;
  const std::string& to = j.retarget ? j.retarget->to : none;
  const std::string& map = j.retarget ? j.retarget->map : none;
  for (auto [path, out] :
       {std::pair{&job.clip, &h.inputs.clip}, std::pair{&job.constraints, &h.inputs.constraints},
        std::pair{&job.roles, &h.inputs.roles}, std::pair{&job.limits, &h.inputs.limits},
        std::pair{&to, &h.retarget.to}, std::pair{&map, &h.retarget.map}}) {
    if (path->empty()) continue;
    *out = HashFile(job.At(*path));
    if (out->empty()) return std::nullopt;
  }
  return h;
}

// The folders of a job's output or report (opened at `path`), created when missing (a batch's
// outputs may go to new folders): inside the job's --contain folder, and only after the path
// passed the refusals of an output (io::MakeOutputFolders).
void MakeOutputFolders(const Job& job, const std::string& path) {
  if (path.empty() || path == "-") return;
  if (!job.contain.empty()) {
    io::PathResolver resolver;
    const std::string where = resolver.Where(path);
    if (!io::IsInside(where, job.contain)) {
      throw IoError(path + ": error: refusing to write " + where + ": outside " + job.contain +
                    " (--contain)");
    }
  }
  io::MakeOutputFolders(path);
}

// An edit job (RunOne): `mwarp edit`'s calls, its outcome into `r`.
void RunEdit(const Job& job, bool record, io::FolderSyncs* folder_syncs, JobResult* out) {
  JobResult& r = *out;
  load::CheckEditPaths(job.edit);
  const load::LoadedEdit loaded = load::LoadEdit(job.edit, /*hash_inputs=*/record);
  r.inputs = loaded.inputs;
  if (record) r.fingerprint = Fingerprint(job.edit, loaded.inputs);
  edit::Outcome o = edit::Run(loaded.request);
  const report::Report& rep = o.record;
  r.exit = o.exit;
  r.constraints = static_cast<int>(rep.constraint_records.size());
  r.met = rep.met;
  r.unreachable = rep.unreachable;
  r.limited = rep.limited;
  r.unmet = o.unmet;
  r.worst_error = rep.worst_error;
  r.frames = o.frames;
  r.frames_changed = rep.frames_changed;
  r.warnings = o.warnings;
  r.summary = edit::Summary(o);
  r.unmet_messages = edit::UnmetMessages(o);
  if (load::HasOutputs(job.edit, o)) {
    if (record && rep.output) {
      r.output_sha256 = rep.output->sha256;  // the report's hash of the BVH (edit.h)
    } else if (record) {
      hash::Sha256 sha;
      for (const std::string_view piece : o.bvh.Views()) sha.Update(piece);
      r.output_sha256 = hash::Hex(sha.Finish());
    }
    if (record && !job.edit.report.empty()) r.report_sha256 = hash::Sha256Hex(o.report);
    MakeOutputFolders(job, job.edit.At(job.edit.output));
    MakeOutputFolders(job, job.edit.At(job.edit.report));
    load::CommitEdit(job.edit, &o, {}, folder_syncs);
  }
}

// A retarget job (RunOne): `mwarp retarget`'s calls, its outcome into `r`: the hold keys count
// as its constraints.
void RunRetarget(const Job& job, bool record, JobResult* out) {
  JobResult& r = *out;
  const load::RetargetFiles files = RetargetFilesOf(job);
  load::CheckRetargetPaths(files);
  const load::LoadedRetarget loaded = load::LoadRetarget(files, /*hash_inputs=*/record);
  r.inputs = loaded.inputs;
  r.retarget_inputs = loaded.retarget_inputs;
  if (record) {
    r.fingerprint = Fingerprint(job.edit, loaded.inputs, job.retarget, loaded.retarget_inputs);
  }
  retarget::Outcome o = retarget::Run(loaded.request);
  const retarget::Summary& s = o.summary;
  r.exit = o.exit;
  r.constraints = s.keys;
  r.met = s.keys_met;
  r.unreachable = s.keys - s.keys_met;
  r.limited = s.frames_limit_held;
  r.worst_error = s.worst_hold_error;
  r.frames = s.frames;
  r.warnings = o.warnings;
  r.summary = o.summary_line;
  if (record) {
    r.output_sha256 = hash::Sha256Hex(o.bvh);
    if (!job.edit.report.empty()) r.report_sha256 = hash::Sha256Hex(o.report);
  }
  MakeOutputFolders(job, files.At(files.output));
  MakeOutputFolders(job, files.At(files.report));
  load::CommitRetarget(files, &o);
}

// Runs one job and commits its outputs. `record` (a results file is kept): hash the inputs and
// what was written, for the fingerprint and for --resume.
JobResult RunOne(const Job& job, int index, int of, const Shard& shard, bool record,
                 io::FolderSyncs* folder_syncs) {
  const auto start = std::chrono::steady_clock::now();
  JobResult r;
  r.index = index;
  r.of = of;
  r.key = job.key;
  r.shard = shard;
  r.job = job.edit;
  r.retarget = job.retarget;
  r.version = std::string(kVersion);
  auto fail = [&](ExitCode code, std::string message) {
    r.exit = code;
    r.error = std::move(message);
  };
  try {
    if (job.retarget) {
      RunRetarget(job, record, &r);
    } else {
      RunEdit(job, record, folder_syncs, &r);
    }
  } catch (const InputError& e) {
    fail(ExitCode::kBadInput, e.what());
  } catch (const UsageError& e) {
    fail(ExitCode::kUsage, std::string("error: ") + e.what());
  } catch (const IoError& e) {
    fail(ExitCode::kIo, e.what());
  } catch (const ResourceError& e) {
    fail(ExitCode::kResource, e.what());
  } catch (const std::bad_alloc&) {
    fail(ExitCode::kResource, job.edit.At(job.edit.clip) + ": error: out of memory");
  } catch (const std::exception& e) {
    fail(ExitCode::kInternal, std::string("internal error: ") + e.what());
  }
  if (r.exit != ExitCode::kOk && r.exit != ExitCode::kUnreachable) {
    r.output_sha256.clear();
    r.report_sha256.clear();
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace

std::string Fingerprint(const load::EditFiles& job, const load::InputHashes& inputs,
                        const std::optional<RetargetJob>& retarget,
                        const load::RetargetHashes& retarget_inputs) {
  ordered_json j = {{"version", kVersion},
                    {"clip", job.clip},
                    {"constraints", job.constraints},
                    {"output", job.output},
                    {"report", job.report},
                    {"options", Options(job)},
                    {"inputs", Inputs(inputs, retarget ? &retarget_inputs : nullptr)}};
  if (retarget) {
    j["to"] = retarget->to;
    j["map"] = retarget->map;
    j["retarget"] = RetargetOptions();
  }
  return hash::Sha256Hex(j.dump(-1, ' ', false, ordered_json::error_handler_t::replace));
}

std::string BatchId(const std::vector<Job>& jobs) {
  hash::Sha256 sha;
  auto field = [&](std::string_view v) {  // length-prefixed: no two job lists hash alike
    sha.Update(std::to_string(v.size()));
    sha.Update(":");
    sha.Update(v);
  };
  for (const Job& j : jobs) {
    const load::EditFiles& e = j.edit;
    for (const std::string* p :
         {&j.key, &e.clip, &e.constraints, &e.output, &e.report, &e.roles, &e.limits}) {
      field(*p);
    }
    field(Options(e).dump(-1, ' ', false, ordered_json::error_handler_t::replace));
    if (j.retarget) {  // (edit jobs hash as they did before retarget jobs)
      field("retarget");
      field(j.retarget->to);
      field(j.retarget->map);
    }
  }
  return hash::Hex(sha.Finish());
}

JobStatus JobResult::status() const {
  if (exit == ExitCode::kOk) return JobStatus::kOk;
  if (exit == ExitCode::kUnreachable) return JobStatus::kUnmet;
  return JobStatus::kFailed;
}

std::string JobResult::ToJson() const {
  static constexpr const char* kStatus[] = {"ok", "unmet", "failed"};
  auto text_or_null = [](const std::string& s) {
    return s.empty() ? ordered_json(nullptr) : ordered_json(s);
  };
  ordered_json j;
  j["index"] = index;
  j["of"] = of;
  j["key"] = key;
  j["shard"] = std::to_string(shard.index) + "/" + std::to_string(shard.count);
  j["clip"] = job.clip;
  j["constraints"] = job.constraints;
  if (retarget) {
    j["to"] = retarget->to;
    j["map"] = text_or_null(retarget->map);
  }
  j["output"] = job.output;
  j["report"] = text_or_null(job.report);
  j["options"] = Options(job);
  j["status"] = kStatus[static_cast<int>(status())];
  j["exit"] = static_cast<int>(exit);
  j["error"] = text_or_null(error);
  j["constraints_total"] = constraints;
  j["met"] = met;
  j["unmet"] = unmet;
  j["unreachable"] = unreachable;
  j["limited"] = limited;
  j["worst_error"] = worst_error;
  j["frames"] = frames;
  j["frames_changed"] = frames_changed;
  j["summary"] = summary;
  j["unmet_messages"] = unmet_messages;
  j["warnings"] = warnings;
  j["output_sha256"] = text_or_null(output_sha256);
  j["report_sha256"] = text_or_null(report_sha256);
  j["inputs"] = Inputs(inputs, retarget ? &retarget_inputs : nullptr);
  j["fingerprint"] = fingerprint;
  j["version"] = version;
  j["seconds"] = seconds;
  j["resumed"] = resumed;
  j["batch"] = batch;
  j["base"] = base;
  return j.dump(-1, ' ', false, ordered_json::error_handler_t::replace);
}

std::optional<JobResult> JobResult::FromJson(std::string_view line) {
  const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  try {
    auto text = [&](const char* k) {
      const auto& v = j.at(k);
      return v.is_null() ? std::string() : v.get<std::string>();
    };
    JobResult r;
    r.index = j.at("index").get<int>();
    r.of = j.at("of").get<int>();
    r.key = j.at("key").get<std::string>();
    const std::string shard = j.at("shard").get<std::string>();
    r.shard = ParseShard(shard);
    r.job.clip = text("clip");
    r.job.constraints = text("constraints");
    if (j.contains("to")) r.retarget = RetargetJob{text("to"), text("map")};
    r.job.output = text("output");
    r.job.report = text("report");
    const auto& o = j.at("options");
    edit::Options& opt = r.job.options;
    if (!o.at("k").is_null()) opt.k = o.at("k").get<int>();
    const std::optional<ik::SwivelMode> swivel =
        ValueOf(ik::kSwivelModes, o.at("swivel").get<std::string>());
    if (!swivel) return std::nullopt;
    opt.swivel = *swivel;
    opt.soft_reach = o.at("soft_reach").get<double>();
    opt.strict = o.at("strict").get<bool>();
    r.job.roles = o.at("roles").get<std::string>();
    r.job.limits = o.at("limits").get<std::string>();
    const std::string pc = o.at("position_channels").get<std::string>();
    opt.position_channels = ValueOf(skeleton::kPositionModes, pc);
    const std::optional<edit::NumberFormat> numbers =
        ValueOf(edit::kNumberFormats, o.value("numbers", std::string("input")));
    if (!numbers) return std::nullopt;
    opt.numbers = *numbers;
    const std::optional<constraints::OutOfRange> out_of_range =
        ValueOf(constraints::kOutOfRanges, o.value("out_of_range", std::string("error")));
    if (!out_of_range) return std::nullopt;
    opt.out_of_range = *out_of_range;
    opt.far_targets_error = o.value("far_targets", std::string("warn")) == "error";
    r.exit = static_cast<ExitCode>(j.at("exit").get<int>());
    r.error = text("error");
    r.constraints = j.at("constraints_total").get<int>();
    r.met = j.at("met").get<int>();
    r.unmet = j.at("unmet").get<std::vector<int>>();
    r.unreachable = j.at("unreachable").get<int>();
    r.limited = j.at("limited").get<int>();
    r.worst_error = j.at("worst_error").get<double>();
    r.frames = j.at("frames").get<int>();
    r.frames_changed = j.at("frames_changed").get<int>();
    r.summary = j.at("summary").get<std::string>();
    r.unmet_messages = j.at("unmet_messages").get<std::vector<std::string>>();
    r.warnings = j.at("warnings").get<std::vector<std::string>>();
    r.output_sha256 = text("output_sha256");
    r.report_sha256 = text("report_sha256");
    const auto& in = j.at("inputs");
    r.inputs = {in.at("clip").get<std::string>(), in.at("constraints").get<std::string>(),
                in.at("roles").get<std::string>(), in.at("limits").get<std::string>()};
    r.retarget_inputs = {in.value("to", std::string()), in.value("map", std::string())};
    r.fingerprint = j.at("fingerprint").get<std::string>();
    r.version = j.at("version").get<std::string>();
    r.seconds = j.at("seconds").get<double>();
    r.resumed = j.at("resumed").get<bool>();
    r.batch = j.at("batch").get<std::string>();
    r.base = j.at("base").get<std::string>();
    if (r.index < 0 || r.of <= r.index) return std::nullopt;
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::string ResultsText(const std::vector<JobResult>& results) {
  std::string out;
  for (const JobResult& r : results) out += r.ToJson() + "\n";
  return out;
}

int Plan::to_run() const {
  return static_cast<int>(
      std::count_if(carried.begin(), carried.end(), [](const auto& c) { return !c.has_value(); }));
}

void CheckOptions(const BatchOptions& options) {
  if (options.resume && options.results_path.empty()) {
    throw UsageError("--resume needs --results FILE (the results of the run to resume)");
  }
  if (options.results_path == "-") {
    throw UsageError("--results must name a file (it is read back by --resume)");
  }
  if (options.threads < 1) throw UsageError("--jobs must be at least 1");
}

namespace {

// Every readable results line in `text`, the last one per key (a line without its newline, cut
// by a kill, is not read).
void ReadLines(std::string_view text, std::map<std::string, JobResult>* last) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;
    if (auto r = JobResult::FromJson(text.substr(pos, nl - pos))) {
      std::string key = r->key;
      last->insert_or_assign(std::move(key), std::move(*r));
    }
    pos = nl + 1;
  }
}

// UsageError when the results file is the manifest or one of the jobs' files (as files: a
// symbolic or hard link to an input is the input).
void CheckResultsPath(const std::vector<Job>& jobs, const BatchOptions& options) {
  io::PathResolver resolver;
  const std::string results = resolver.Identity(options.results_path);
  if (results.empty()) return;
  if (!options.manifest.empty() && options.manifest != "-" &&
      resolver.Identity(options.manifest) == results) {
    throw UsageError("--results " + options.results_path +
                     " is the manifest; choose another results file");
  }
  for (const Job& j : jobs) {
    const std::string none;
    const std::string& to = j.retarget ? j.retarget->to : none;
    const std::string& map = j.retarget ? j.retarget->map : none;
    for (const std::string* p : {&j.edit.clip, &j.edit.constraints, &j.edit.output, &j.edit.report,
                                 &j.edit.roles, &j.edit.limits, &to, &map}) {
      if (!p->empty() && *p != "-" && resolver.Identity(j.edit.At(*p)) == results) {
        throw UsageError("--results " + options.results_path + " is the file " + j.edit.At(*p) +
                         " of job '" + j.key + "'; choose another results file");
      }
    }
  }
}

// The folder of the jobs' paths (`base`, "" = the current one) relative to the results file's.
std::string BaseFromResults(const std::string& base, const std::string& results) {
  io::PathResolver resolver;
  const fs::path from = fs::path(resolver.Where(results)).parent_path();
  const fs::path to = resolver.Where(base.empty() ? "." : base);
  const fs::path relative = to.lexically_relative(from);
  return relative.empty() ? to.generic_string() : relative.generic_string();
}

}  // namespace

Plan MakePlan(std::vector<Job> jobs, const BatchOptions& options) {
  CheckOptions(options);
  Plan plan;
  plan.total = static_cast<int>(jobs.size());
  plan.batch = BatchId(jobs);
  std::string previous;  // earlier results lines, for resume
  if (!options.results_path.empty()) {
    CheckResultsPath(jobs, options);
    plan.base = BaseFromResults(jobs.empty() ? "" : jobs.front().edit.base, options.results_path);
    if (options.resume) {
      std::error_code ec;
      if (fs::is_regular_file(options.results_path, ec)) {
        previous = io::ReadWholeFile(options.results_path);
      }
    }
    if (!options.dry_run) {
      // The run lock from here to the end: a second run on this results file stops now.
      plan.journal = std::make_shared<io::Journal>(options.results_path, options.resume);
      previous += plan.journal->previous();
    } else if (options.resume) {
      previous += io::Journal::Peek(options.results_path);
    }
  }
  for (int i = 0; i < plan.total; ++i) {
    const Job& j = jobs[static_cast<std::size_t>(i)];
    if (options.shard.count == 1 || ShardOf(j.key, options.shard.count) == options.shard.index) {
      plan.indices.push_back(i);
    }
  }
  plan.carried.resize(plan.indices.size());
  if (options.resume) {
    std::map<std::string, JobResult> last;  // key -> the last readable line for it
    ReadLines(previous, &last);
    for (std::size_t n = 0; n < plan.indices.size(); ++n) {
      const int i = plan.indices[n];
      const Job& j = jobs[static_cast<std::size_t>(i)];
      const auto it = last.find(j.key);
      if (it == last.end()) continue;
      const JobResult& r = it->second;
      if (r.status() == JobStatus::kFailed || r.output_sha256.empty()) continue;
      const std::optional<Hashes> hashes = HashInputs(j);
      if (!hashes ||
          Fingerprint(j.edit, hashes->inputs, j.retarget, hashes->retarget) != r.fingerprint) {
        continue;
      }
      if (HashFile(j.edit.At(j.edit.output)) != r.output_sha256) continue;
      if (!j.edit.report.empty() && HashFile(j.edit.At(j.edit.report)) != r.report_sha256) {
        continue;
      }
      JobResult carried = r;
      carried.index = i;
      carried.of = plan.total;
      carried.shard = options.shard;
      carried.resumed = true;
      carried.job.base = j.edit.base;
      carried.batch = plan.batch;
      carried.base = plan.base;
      plan.carried[n] = std::move(carried);
    }
  }
  plan.jobs = std::move(jobs);
  return plan;
}

namespace {

// The carried jobs' records into `results` (and `progress`), their targets recovered; the entries
// of plan.indices left to run, in plan order (a carried job whose targets cannot be recovered runs
// again).
std::vector<std::size_t> CarryOver(const Plan& plan, std::vector<JobResult>* results,
                                   Progress* progress) {
  std::vector<std::size_t> todo;
  for (std::size_t n = 0; n < plan.indices.size(); ++n) {
    if (plan.carried[n]) {
      // A carried job's outputs are complete, but a later run of the same job may have been killed
      // inside its own commit (after an output was deleted, say), leaving a commit record and
      // temporaries: finish or remove them as the job's own commit would (the bytes are the same,
      // the job being deterministic). A job whose targets cannot be recovered runs again.
      const load::EditFiles& e = plan.jobs[static_cast<std::size_t>(plan.indices[n])].edit;
      try {
        std::vector<std::string> targets{e.At(e.output)};
        if (!e.report.empty()) targets.push_back(e.At(e.report));
        io::Recover(targets);
      } catch (const IoError&) {
        todo.push_back(n);
        continue;
      } catch (const UsageError&) {
        todo.push_back(n);
        continue;
      }
      (*results)[n] = *plan.carried[n];
      ++progress->done;
      if ((*results)[n].status() == JobStatus::kUnmet) ++progress->unmet;
    } else {
      todo.push_back(n);
    }
  }
  return todo;
}

// A group of jobs whose output folders are fsync()ed together (RunPlan): at most this many jobs,
// or this long since the first of them finished.
constexpr int kJobsPerSync = 8;
constexpr auto kSyncInterval = std::chrono::milliseconds(100);

// `todo` ordered largest clip first (by file size; ties in plan order), so that the batch does
// not end waiting on one long job (results and outputs do not depend on the order).
std::vector<std::size_t> LargestFirst(const Plan& plan, const std::vector<std::size_t>& todo) {
  std::vector<std::uintmax_t> size(todo.size(), 0);
  for (std::size_t t = 0; t < todo.size(); ++t) {
    std::error_code ec;
    const load::EditFiles& e = plan.jobs[static_cast<std::size_t>(plan.indices[todo[t]])].edit;
    const std::uintmax_t s = fs::file_size(e.At(e.clip), ec);
    size[t] = ec ? 0 : s;
  }
  std::vector<std::size_t> order(todo.size());
  for (std::size_t t = 0; t < order.size(); ++t) order[t] = t;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return size[a] > size[b]; });
  std::vector<std::size_t> sorted;
  for (std::size_t t : order) sorted.push_back(todo[t]);
  return sorted;
}

}  // namespace

std::vector<JobResult> RunPlan(
    const Plan& plan, const BatchOptions& options,
    const std::function<void(const JobResult*, const Progress&)>& on_done) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<JobResult> results(plan.indices.size());
  Progress progress;
  progress.total = static_cast<int>(plan.indices.size());
  const std::vector<std::size_t> todo = LargestFirst(plan, CarryOver(plan, &results, &progress));
  io::Journal* const journal = plan.journal.get();
  for (JobResult& r : results) r.base = plan.base;  // the carried ones: this run's base
  if (on_done) on_done(nullptr, progress);

  std::mutex mutex;  // results, progress, journal, on_done, held
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};  // a worker could not be started: take no more jobs
  std::exception_ptr results_error;
  // The jobs' output folders are fsync()ed once per group of jobs rather than once per job
  // (io::FolderSyncs); a job's line goes to the journal only after the sync that made its renames
  // durable, so that a line --resume trusts names outputs that a power loss cannot undo.
  io::FolderSyncs folder_syncs;
  std::string held;  // lines of jobs whose renames wait for the next sync
  int held_jobs = 0;
  auto held_since = std::chrono::steady_clock::now();
  auto sync_held = [&] {  // with `mutex` held
    folder_syncs.Sync();
    if (journal && !results_error && !held.empty()) {
      try {
        journal->Append(held);
      } catch (...) {
        results_error = std::current_exception();
      }
    }
    held.clear();
    held_jobs = 0;
  };
  auto work = [&] {
    for (;;) {
      if (stop.load()) return;
      const std::size_t t = next.fetch_add(1);
      if (t >= todo.size()) return;
      const std::size_t n = todo[t];
      const int index = plan.indices[n];
      JobResult r = RunOne(plan.jobs[static_cast<std::size_t>(index)], index, plan.total,
                           options.shard, journal != nullptr, &folder_syncs);
      r.batch = plan.batch;
      r.base = plan.base;
      const std::lock_guard<std::mutex> lock(mutex);
      if (journal && !results_error) {
        if (held_jobs == 0) held_since = std::chrono::steady_clock::now();
        held += r.ToJson() + "\n";
        ++held_jobs;
        if (held_jobs >= kJobsPerSync ||
            std::chrono::steady_clock::now() - held_since >= kSyncInterval) {
          sync_held();
        }
      }
      ++progress.done;
      ++progress.ran;
      if (r.status() == JobStatus::kFailed) ++progress.failed;
      if (r.status() == JobStatus::kUnmet) ++progress.unmet;
      progress.seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      results[n] = std::move(r);
      if (on_done) on_done(&results[n], progress);
    }
  };
  const int threads = std::max(
      1, std::min(options.threads, static_cast<int>(std::max<std::size_t>(todo.size(), 1))));
  std::string thread_error;
  {
    std::vector<std::jthread> pool;
    for (int t = 1; t < threads; ++t) {
      try {
        pool.emplace_back(work);
      } catch (const std::system_error& e) {
        // A thread or process limit (EAGAIN) or no memory for its stack: a resource, exit 7. The
        // workers already started finish their jobs (their lines are in the journal).
        thread_error = fmt::format(
            "batch: error: cannot start worker thread {} of {}: {} (a limit on threads or "
            "processes: ulimit -u, a container's pids limit; or memory); run with fewer --jobs",
            t + 1, threads, e.code().message());
        stop = true;
        break;
      }
    }
    if (!stop) work();
  }
  sync_held();
  if (!thread_error.empty()) throw ResourceError(thread_error);
  if (results_error) std::rethrow_exception(results_error);
  if (journal) journal->Commit(ResultsText(results));
  return results;
}

Totals Count(const std::vector<JobResult>& results) {
  Totals t;
  for (const JobResult& r : results) {
    ++t.jobs;
    switch (r.status()) {
      case JobStatus::kOk:
        ++t.ok;
        break;
      case JobStatus::kUnmet:
        ++t.unmet;
        break;
      case JobStatus::kFailed:
        ++t.failed;
        break;
    }
    if (r.resumed) ++t.resumed;
    t.seconds += r.seconds;
  }
  return t;
}

ExitCode BatchExit(const Totals& t) {
  if (t.failed > 0 || t.missing > 0) return ExitCode::kJobsFailed;
  if (t.unmet > 0) return ExitCode::kUnreachable;
  return ExitCode::kOk;
}

Merged MergeResults(const std::vector<std::string>& paths) {
  Merged m;
  std::map<std::string, std::string> owner;  // key -> file
  std::map<int, JobResult> by_index;
  int of = -1;
  std::string batch, first_file;  // the batch id and "of" of the first line, and its file
  for (const std::string& path : paths) {
    const std::string text = io::ReadWholeFile(path);
    std::map<std::string, JobResult> last;
    std::size_t pos = 0;
    int line = 0;
    while (pos < text.size()) {
      std::size_t nl = text.find('\n', pos);
      if (nl == std::string::npos) nl = text.size();
      const std::string_view row = std::string_view(text).substr(pos, nl - pos);
      pos = nl + 1;
      ++line;
      if (row.find_first_not_of(" \t\r") == std::string_view::npos) continue;
      std::optional<JobResult> r = JobResult::FromJson(row);
      if (!r) {
        throw InputError(path, line, 0,
                         "not a line of a mwarp batch results file (--results); a shard killed "
                         "before its end leaves one: finish it with --resume");
      }
      if (of < 0) {
        of = r->of;
        batch = r->batch;
        first_file = path;
      } else if (r->batch != batch || r->of != of) {
        throw InputError(
            path, line, 0,
            fmt::format("a line of another batch (batch {} of {} jobs; {} holds "
                        "batch {} of {} jobs): merge the shards of one batch",
                        r->batch.substr(0, 12), r->of, first_file, batch.substr(0, 12), of));
      }
      if (ShardOf(r->key, r->shard.count) != r->shard.index) {
        throw InputError(
            path, line, 0,
            fmt::format("job '{}' is not in shard {}/{} (its key hashes to shard "
                        "{}): not a line mwarp batch wrote",
                        r->key, r->shard.index, r->shard.count, ShardOf(r->key, r->shard.count)));
      }
      std::string key = r->key;
      last.insert_or_assign(std::move(key), std::move(*r));
    }
    for (auto& [key, r] : last) {
      const auto [it, fresh] = owner.emplace(key, path);
      if (!fresh) {
        throw InputError(path, 0, 0,
                         fmt::format("job '{}' is also in {}: merge each shard's results once", key,
                                     it->second));
      }
      const int index = r.index;
      if (!by_index.emplace(index, std::move(r)).second) {
        throw InputError(path, 0, 0,
                         fmt::format("two jobs with index {}: the files come from different "
                                     "batches",
                                     index));
      }
    }
  }
  // Nothing here is sized by "of": the jobs found are counted and the first gaps named.
  m.total = std::max(of, 0);
  m.missing = m.total - static_cast<int>(by_index.size());
  int expected = 0;
  for (auto& [index, r] : by_index) {
    for (; expected < index && m.first_missing.size() < 10; ++expected) {
      m.first_missing.push_back(expected);
    }
    expected = index + 1;
    m.results.push_back(std::move(r));
  }
  for (; expected < m.total && m.first_missing.size() < 10; ++expected) {
    m.first_missing.push_back(expected);
  }
  return m;
}

}  // namespace mwarp::batch
