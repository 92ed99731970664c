// One edit from files: what `mwarp edit` and every batch job run (batch.h).
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "batch/batch.h"
#include "batch/text.h"
#include "constraints/constraints.h"
#include "figure/limits.h"
#include "figure/roles.h"
#include "hash/sha256.h"
#include "io/io.h"

namespace mwarp::batch {

namespace {

using detail::EndsWithNoCase;

ik::SwivelMode ParseSwivel(const std::string& s) {
  if (s == "table") return ik::SwivelMode::kTable;
  if (s == "relative") return ik::SwivelMode::kRelative;
  return ik::SwivelMode::kKeep;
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

// The file's bytes, and their SHA-256 into `hash` when it is given.
std::string Read(const std::string& path, std::string* hash) {
  std::string text = io::ReadWholeFile(path);
  if (hash) *hash = hash::Sha256Hex(text);
  return text;
}

}  // namespace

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

edit::Request BaseRequest(const EditJob& job, InputHashes* hashes) {
  edit::Request r;
  r.clip_path = job.clip_path;
  r.swivel = ParseSwivel(job.swivel);
  r.soft_reach = job.soft_reach;
  r.position_channels = job.position_channels;
  if (!job.roles_path.empty()) {
    r.roles = figure::ParseRolesFile(Read(job.roles_path, hashes ? &hashes->roles : nullptr),
                                     job.roles_path);
    r.roles_source = job.roles_path;
  }
  if (!job.limits_path.empty()) {
    r.limits = figure::ParseJointLimits(Read(job.limits_path, hashes ? &hashes->limits : nullptr),
                                        job.limits_path);
    r.limits_source = job.limits_path;
  }
  return r;
}

// No output may be one of the inputs, and the outputs must be distinct places (standard output
// carries at most one of them).
void CheckPaths(const EditJob& o, const std::vector<std::pair<std::string, std::string>>& extra) {
  if (o.clip_path == "-" && o.constraints_path == "-") {
    throw UsageError("the clip and the constraints cannot both come from standard input");
  }
  std::vector<std::pair<std::string, std::string>> outputs = {{"-o", o.output_path},
                                                              {"--report", o.report_path}};
  outputs.insert(outputs.end(), extra.begin(), extra.end());
  for (const auto& [what, output] : outputs) {
    if (output.empty() || output == "-") continue;
    for (const std::string* in :
         {&o.clip_path, &o.constraints_path, &o.roles_path, &o.limits_path}) {
      if (in->empty() || *in == "-") continue;
      if (SamePath(output, *in)) {
        throw UsageError(what + " would overwrite the input '" + *in + "' (" + output +
                         "); choose another output path");
      }
    }
  }
  if (!o.report_path.empty() && SamePath(o.output_path, o.report_path)) {
    throw UsageError(o.output_path == "-"
                         ? "-o - and --report - cannot both write to standard output"
                         : "-o and --report name the same file '" + o.report_path + "'");
  }
  for (const auto& [what, path] : extra) {
    for (const std::string* other : {&o.output_path, &o.report_path}) {
      if (!path.empty() && !other->empty() && SamePath(path, *other)) {
        throw UsageError(path == "-"
                             ? what + " - and another output cannot both write to standard output"
                             : what + " and another output name the same file '" + path + "'");
      }
    }
  }
}

EditRun RunEditJob(const EditJob& job, bool hash_inputs, bool full_values) {
  EditRun run;
  InputHashes* hashes = hash_inputs ? &run.inputs : nullptr;
  edit::Request& request = run.request;
  request = BaseRequest(job, hashes);
  request.constraints = constraints::Parse(
      Read(job.constraints_path, hashes ? &hashes->constraints : nullptr), job.constraints_path);
  request.k = job.k;
  request.strict = job.strict;
  request.numbers =
      job.numbers == "shortest" ? edit::NumberFormat::kShortest : edit::NumberFormat::kInput;
  if (!job.report_path.empty()) {
    request.report = EndsWithNoCase(job.report_path, ".csv") ? edit::ReportFormat::kCsv
                                                             : edit::ReportFormat::kJson;
  }
  request.output_name = OutputPathInReport(job.output_path, job.report_path);
  // Read here rather than by RunJob (the same bvh::ReadFile) to hash its bytes.
  run.clip = std::make_shared<const bvh::Clip>(
      bvh::Parse(Read(job.clip_path, hashes ? &hashes->clip : nullptr), job.clip_path,
                 full_values ? bvh::Decode::kAll : bvh::Decode::kLazy));
  request.clip = run.clip.get();
  request.keep_values = full_values;
  run.outcome = edit::RunJob(request);
  return run;
}

bool HasOutputs(const EditJob& job, const edit::Outcome& outcome) {
  return !(job.strict && outcome.exit != ExitCode::kOk);
}

void CommitEditJob(const EditJob& job, edit::Outcome* outcome,
                   std::vector<std::pair<std::string, std::string>> extra) {
  if (!HasOutputs(job, *outcome)) return;
  io::AtomicOutputs out;
  out.Add(job.output_path, outcome->bvh.Views());
  if (!job.report_path.empty()) out.Add(job.report_path, std::move(outcome->report));
  for (auto& [path, bytes] : extra) out.Add(path, std::move(bytes));
  out.Commit();
}

}  // namespace mwarp::batch
