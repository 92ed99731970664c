// The jobs of a batch: manifests (JSON Lines, CSV), the folder form, shards (batch.h).
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "batch/batch.h"
#include "core/text.h"
#include "hash/sha256.h"
#include "io/io.h"
#include "json/json.h"

namespace mwarp::batch {

namespace fs = std::filesystem;

namespace {

// A path as a manifest writes it, lexically normalised with '/' separators ("-" and "" as they
// are): how the job's report and results name the file (load::EditFiles::base opens it).
std::string Normal(const std::string& path) {
  if (path.empty() || path == "-") return path;
  return fs::path(path).lexically_normal().generic_string();
}

// `path` as named from the current folder: relative when it lies inside it (so an absolute
// spelling of a folder here names its files as a relative one does), else absolute; normalised.
std::string FromHere(const std::string& path) {
  if (path.empty() || path == "-") return path;
  const fs::path p = fs::path(path).lexically_normal();
  if (!p.is_absolute()) return p.generic_string();
  std::error_code ec;
  const fs::path relative = p.lexically_relative(fs::current_path(ec));
  if (ec || relative.empty() || *relative.begin() == "..") return p.generic_string();
  return relative.generic_string();
}

// The offset of the first byte of `t` that is not well-formed UTF-8 (RFC 3629: no overlong
// forms, no surrogates, nothing beyond U+10FFFF), or npos.
std::size_t FirstBadUtf8(std::string_view t) {
  std::size_t i = 0;
  while (i < t.size()) {
    const auto c = static_cast<unsigned char>(t[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t n = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the second byte's range
    if (c >= 0xC2 && c <= 0xDF) {
      n = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 2;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 3;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    for (std::size_t k = 1; k <= n; ++k) {
      if (i + k >= t.size()) return i;
      const auto b = static_cast<unsigned char>(t[i + k]);
      if (k == 1 ? (b < lo || b > hi) : (b < 0x80 || b > 0xBF)) return i;
    }
    i += n + 1;
  }
  return std::string_view::npos;
}

// InputError at the first byte of `text` that is not UTF-8, with its line and column.
void CheckUtf8(std::string_view text, const std::string& source) {
  const std::size_t bad = FirstBadUtf8(text);
  if (bad == std::string_view::npos) return;
  const std::string_view before = text.substr(0, bad);
  const int line = 1 + static_cast<int>(std::count(before.begin(), before.end(), '\n'));
  const std::size_t start = before.rfind('\n');
  const int column = static_cast<int>(bad - (start == std::string_view::npos ? 0 : start + 1)) + 1;
  throw InputError(source, line, column,
                   fmt::format("byte 0x{:02X} is not UTF-8 (a manifest is UTF-8 text)",
                               static_cast<unsigned char>(text[bad])));
}

// The text of a path for a message: JSON-quoted, control characters escaped.
std::string Shown(const std::string& path) {
  return nlohmann::json(path).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// A path key of a manifest line, normalised (Normal); a control character in it is an error.
std::string PathOf(const json_text::Object& o, std::string_view key) {
  const std::string p = o.String(key);
  for (const char ch : p) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7F) {
      o.FailAt(key, fmt::format("a control character (U+{:04X}) in the path {}: paths in a "
                                "manifest hold none",
                                c, Shown(p)));
    }
  }
  return Normal(p);
}

constexpr auto kSwivels = Names(ik::kSwivelModes);
constexpr auto kPositionModes = Names(skeleton::kPositionModes);
constexpr auto kNumbers = Names(edit::kNumberFormats);
constexpr auto kOutOfRanges = Names(constraints::kOutOfRanges);
constexpr std::string_view kFarTargets[] = {"warn", "error"};

// The keys of a manifest job, in the order they are checked.
constexpr json_text::Key kJobKeys[] = {
    {"clip", json_text::kRequired, json_text::type::String()},
    {"constraints", json_text::kOptional, json_text::type::String()},  // edit jobs: required
    {"output", json_text::kRequired, json_text::type::String()},
    {"report", json_text::kOptional, json_text::type::String()},
    {"roles", json_text::kOptional, json_text::type::String()},
    {"limits", json_text::kOptional, json_text::type::String()},
    {"k", json_text::kOptional, json_text::type::Integer(0, 2147483647, "an integer >= 0")},
    {"swivel", json_text::kOptional, json_text::type::OneOf(kSwivels)},
    {"soft_reach", json_text::kOptional, json_text::type::Number()},
    {"strict", json_text::kOptional, json_text::type::Any()},
    {"position_channels", json_text::kOptional, json_text::type::OneOf(kPositionModes)},
    {"numbers", json_text::kOptional, json_text::type::OneOf(kNumbers)},
    {"out_of_range", json_text::kOptional, json_text::type::OneOf(kOutOfRanges)},
    {"far_targets", json_text::kOptional, json_text::type::OneOf(kFarTargets)},
    {"to", json_text::kOptional, json_text::type::String()},  // retarget jobs (batch.h)
    {"map", json_text::kOptional, json_text::type::String()},
};

// The job from a checked JSON object.
Job JobFromObject(const json_text::Object& o, const std::string& base,
                  const load::EditFiles& defaults, int line) {
  Job job;
  job.line = line;
  job.edit = defaults;
  job.edit.base = base;
  job.edit.clip = PathOf(o, "clip");
  if (o.Has("to")) {
    // A retarget job (batch.h): the edit's keys mean nothing to it.
    for (const char* key : {"constraints", "k", "swivel", "soft_reach", "strict", "numbers",
                            "out_of_range", "far_targets"}) {
      if (o.Has(key)) {
        o.FailAt(key, "a retarget job (with \"to\") takes no " + std::string(key) +
                          ": it is a key of edit jobs");
      }
    }
    RetargetJob r;
    r.to = PathOf(o, "to");
    if (r.to.empty()) o.FailAt("to", "expected a path, found an empty string");
    if (o.Has("map")) r.map = PathOf(o, "map");
    if (o.Has("map") && r.map.empty()) o.FailAt("map", "expected a path, found an empty string");
    job.retarget = std::move(r);
    // The batch's edit options are not a retarget's; its position channels are.
    const auto channels = job.edit.options.position_channels;
    job.edit.options = edit::Options{};
    job.edit.options.position_channels = channels;
  } else {
    if (o.Has("map")) o.FailAt("map", "a map belongs to a retarget job: give \"to\" too");
    job.edit.constraints = PathOf(o, "constraints");
  }
  const std::string output = PathOf(o, "output");
  if (output.empty()) o.FailAt("output", "expected a path, found an empty string");
  job.edit.output = output;
  job.key = output;
  job.edit.report = o.Has("report") ? PathOf(o, "report") : "";
  if (o.Has("roles")) job.edit.roles = PathOf(o, "roles");
  if (o.Has("limits")) job.edit.limits = PathOf(o, "limits");
  edit::Options& opt = job.edit.options;
  if (job.retarget) {
    if (o.Has("position_channels")) {
      opt.position_channels = skeleton::kPositionModes[o.OneOf("position_channels")].value;
    }
    return job;
  }
  if (o.Has("k")) opt.k = static_cast<int>(o.Integer("k"));
  if (o.Has("swivel")) opt.swivel = ik::kSwivelModes[o.OneOf("swivel")].value;
  if (o.Has("soft_reach")) opt.soft_reach = o.Number("soft_reach");
  if (o.Has("strict")) {
    const json_text::Value v = o.Get("strict");
    if (!v.is_boolean()) o.FailAt("strict", "expected true or false, found " + v.Describe());
    opt.strict = v.ToNlohmann().get<bool>();
  }
  if (o.Has("position_channels")) {
    opt.position_channels = skeleton::kPositionModes[o.OneOf("position_channels")].value;
  }
  if (o.Has("numbers")) opt.numbers = edit::kNumberFormats[o.OneOf("numbers")].value;
  if (o.Has("out_of_range")) {
    opt.out_of_range = constraints::kOutOfRanges[o.OneOf("out_of_range")].value;
  }
  if (o.Has("far_targets")) opt.far_targets_error = o.OneOf("far_targets") == 1;
  // The ranges of edit::Options, in its words ("soft_reach: expected a number from 0 to 0.5").
  if (const std::string m = opt.Validate(); !m.empty()) {
    const std::size_t colon = m.find(": ");
    o.FailAt(m.substr(0, colon), m.substr(colon + 2));
  }
  return job;
}

// Rethrows a line's error with the manifest's line (a JSON error's column is kept).
[[noreturn]] void FailLine(const InputError& e, const std::string& source, int line) {
  throw InputError(source, line, e.line() == 1 ? e.column() : 0, e.message());
}

std::vector<Job> ParseJsonLines(std::string_view text, const std::string& source,
                                const std::string& base, const load::EditFiles& defaults) {
  std::vector<Job> jobs;
  int line = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view row = text.substr(pos, nl == std::string_view::npos ? nl : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line;
    if (row.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    try {
      const json_text::Document doc = json_text::ParseJsonText(row, source);
      jobs.push_back(JobFromObject(json_text::Value(doc).AsObject(kJobKeys), base, defaults, line));
    } catch (const InputError& e) {
      FailLine(e, source, line);
    }
  }
  return jobs;
}

// RFC 4180 rows: fields separated by commas, optionally double-quoted ("" is a quote); a row
// ends at LF, CRLF or a lone CR outside quotes. Each row with its 1-based line.
std::vector<std::pair<int, std::vector<std::string>>> CsvRows(std::string_view text,
                                                              const std::string& source) {
  std::vector<std::pair<int, std::vector<std::string>>> rows;
  std::vector<std::string> row;
  std::string field;
  int line = 1, row_line = 1;
  bool quoted = false, any = false;
  std::size_t i = 0;
  if (text.starts_with("\xEF\xBB\xBF")) i = 3;
  auto end_row = [&] {
    row.push_back(std::move(field));
    field.clear();
    const bool blank = row.size() == 1 && row[0].empty();
    if (!blank) rows.emplace_back(row_line, std::move(row));
    row.clear();
    any = false;
  };
  int column = 1;
  for (; i < text.size(); ++i, ++column) {
    const char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        if (c == '\n') {
          ++line;
          column = 0;
        }
        field += c;
      }
      continue;
    }
    if (c == '"') {
      if (!field.empty()) {
        throw InputError(source, line, column,
                         "a quote inside an unquoted field (quote the "
                         "whole field and write \"\" for a quote)");
      }
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(std::move(field));
      field.clear();
      any = true;
    } else if (c == '\n' || c == '\r') {  // LF, CRLF, or a lone CR (old Mac files, a last row)
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      end_row();
      ++line;
      row_line = line;
      column = 0;
    } else {
      field += c;
      any = true;
    }
  }
  if (quoted) throw InputError(source, row_line, 0, "a quoted field is not closed");
  if (any || !field.empty()) end_row();
  return rows;
}

std::vector<Job> ParseCsv(std::string_view text, const std::string& source, const std::string& base,
                          const load::EditFiles& defaults) {
  CheckUtf8(text, source);
  const auto rows = CsvRows(text, source);
  if (rows.empty()) throw InputError(source, 0, 0, "no header row (clip,constraints,output,...)");
  const std::vector<std::string>& header = rows[0].second;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const bool known = std::any_of(std::begin(kJobKeys), std::end(kJobKeys),
                                   [&](const json_text::Key& k) { return k.name == header[c]; });
    if (!known) {
      std::string names;
      for (const json_text::Key& k : kJobKeys)
        names += (names.empty() ? "" : ", ") + std::string(k.name);
      throw InputError(source, rows[0].first, 0,
                       fmt::format("column {} '{}': unknown column; expected one of {}", c + 1,
                                   header[c], names));
    }
    if (std::find(header.begin(), header.begin() + static_cast<std::ptrdiff_t>(c), header[c]) !=
        header.begin() + static_cast<std::ptrdiff_t>(c)) {
      throw InputError(source, rows[0].first, 0,
                       fmt::format("column {} '{}': the column appears twice", c + 1, header[c]));
    }
  }
  std::vector<Job> jobs;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto& [line, cells] = rows[r];
    if (cells.size() != header.size()) {
      throw InputError(
          source, line, 0,
          fmt::format("expected {} fields (as the header), found {}", header.size(), cells.size()));
    }
    // The row as a JSON object (numbers and booleans as JSON reads them), checked like a line
    // of JSON Lines, so both forms say the same things.
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (cells[c].empty()) continue;
      const std::string& h = header[c];
      if (h == "k" || h == "soft_reach" || h == "strict") {
        nlohmann::ordered_json v = nlohmann::ordered_json::parse(cells[c], nullptr, false);
        o[h] = v.is_discarded() ? nlohmann::ordered_json(cells[c]) : v;
      } else {
        o[h] = cells[c];
      }
    }
    try {
      const std::string json = o.dump();
      const json_text::Document doc = json_text::ParseJsonText(json, source);
      jobs.push_back(JobFromObject(json_text::Value(doc).AsObject(kJobKeys), base, defaults, line));
    } catch (const InputError& e) {
      throw InputError(source, line, 0, e.message());
    }
  }
  return jobs;
}

// Keys, outputs and reports are unique; no output or report is another job's input (a job's own
// input is its own error when it runs: CheckEditPaths); files compared by identity
// (io::PathResolver: symbolic links, symlinked folders and hard links are seen). With `contain`
// (a place), every output and report lies inside it.
void CheckJobs(std::vector<Job>* jobs_in, const std::string& source, const std::string& contain,
               const std::string& contain_why) {
  std::vector<Job>& jobs = *jobs_in;
  auto where = [&](std::size_t i) {
    const Job& j = jobs[i];
    return j.line > 0 ? fmt::format("line {}", j.line) : "the job of " + j.edit.At(j.edit.clip);
  };
  io::PathResolver resolver;
  std::unordered_map<std::string, std::size_t> keys;
  std::unordered_map<std::string, std::size_t> written;  // identity -> the job writing it
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    Job& j = jobs[i];
    j.contain = contain;
    const auto [k, fresh_key] = keys.emplace(j.key, i);
    if (!fresh_key) {
      throw InputError(
          source, j.line, 0,
          fmt::format("output '{}' is also the output of {}", j.key, where(k->second)));
    }
    for (const std::string* p : {&j.edit.output, &j.edit.report}) {
      if (p->empty() || *p == "-") continue;
      const std::string at = j.edit.At(*p);
      if (!contain.empty() && !io::IsInside(resolver.Where(at), contain)) {
        throw InputError(
            source, j.line, 0,
            fmt::format("{} '{}' lies outside {} ({}); give --contain DIR to write "
                        "elsewhere",
                        p == &j.edit.output ? "output" : "report", *p, contain, contain_why));
      }
      const std::string id = resolver.Identity(at);
      if (id.empty()) continue;  // a descriptor path: no file
      const auto [it, fresh] = written.emplace(id, i);
      if (!fresh && it->second != i) {
        throw InputError(
            source, j.line, 0,
            fmt::format("'{}' is written by two jobs (also by {})", at, where(it->second)));
      }
    }
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const Job& j = jobs[i];
    const std::string none;
    const std::string& to = j.retarget ? j.retarget->to : none;
    const std::string& map = j.retarget ? j.retarget->map : none;
    for (const std::string* in :
         {&j.edit.clip, &j.edit.constraints, &j.edit.roles, &j.edit.limits, &to, &map}) {
      if (in->empty() || *in == "-") continue;
      const std::string at = j.edit.At(*in);
      const std::string id = resolver.Identity(at);
      const auto it = id.empty() ? written.end() : written.find(id);
      if (it != written.end() && it->second != i) {
        throw InputError(source, j.line, 0,
                         fmt::format("input '{}' is written by {}", at, where(it->second)));
      }
    }
  }
}

// The place of --contain DIR (or of the default folder, when `contain` is empty).
std::string ContainPlace(const std::string& contain, const std::string& default_folder) {
  io::PathResolver resolver;
  return resolver.Where(contain.empty() ? (default_folder.empty() ? "." : default_folder)
                                        : contain);
}

}  // namespace

std::vector<Job> ParseManifest(std::string_view text, const std::string& source,
                               const std::string& base, const load::EditFiles& defaults,
                               const std::string& contain) {
  std::vector<Job> jobs = EndsWithNoCase(source, ".csv")
                              ? ParseCsv(text, source, base, defaults)
                              : ParseJsonLines(text, source, base, defaults);
  CheckJobs(&jobs, source, ContainPlace(contain, base),
            contain.empty() ? "the manifest's folder, the default of --contain" : "--contain");
  return jobs;
}

std::vector<Job> ReadManifest(const std::string& path, const load::EditFiles& defaults,
                              const std::string& contain) {
  const std::string base = path == "-" ? "" : fs::path(path).parent_path().generic_string();
  return ParseManifest(io::ReadWholeFile(path), path, base, defaults, contain);
}

std::vector<Job> FolderJobs(const std::string& clips_given, const std::string& constraints_given,
                            const std::string& out_given, const std::string& reports_given,
                            const load::EditFiles& defaults, const std::string& contain,
                            const std::optional<RetargetJob>& retarget_given) {
  const std::string clips = FromHere(clips_given), constraints = FromHere(constraints_given);
  std::optional<RetargetJob> retarget = retarget_given;
  if (retarget) {
    retarget->to = FromHere(retarget->to);
    retarget->map = FromHere(retarget->map);
  }
  const std::string out = FromHere(out_given), reports = FromHere(reports_given);
  std::error_code ec;
  if (!fs::is_directory(clips, ec)) {
    throw IoError(clips + ": error: not a folder (--clips names the folder of the clips)");
  }
  std::vector<std::string> relative;
  fs::recursive_directory_iterator it(clips, ec), end;
  if (ec) throw IoError(clips + ": error: cannot list the folder: " + ec.message());
  // The output and report folders are not searched, also when they lie inside `clips`: a second
  // run must not take the first one's outputs for clips.
  auto absolute = [](const fs::path& p) {
    std::error_code e;
    return fs::weakly_canonical(fs::absolute(p, e), e);
  };
  const fs::path out_abs = absolute(out);
  const fs::path reports_abs = reports.empty() ? fs::path() : absolute(reports);
  for (; it != end; it.increment(ec)) {
    if (ec) throw IoError(clips + ": error: cannot list the folder: " + ec.message());
    std::error_code fe;
    if (it->is_directory(fe)) {
      const fs::path a = absolute(it->path());
      if (a == out_abs || (!reports_abs.empty() && a == reports_abs))
        it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file(fe) || !EndsWithNoCase(it->path().filename().string(), ".bvh")) {
      continue;
    }
    std::string rel = it->path().lexically_relative(clips).generic_string();
    const bool control = std::any_of(rel.begin(), rel.end(), [](char ch) {
      return static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F;
    });
    if (control || FirstBadUtf8(rel) != std::string_view::npos) {
      throw InputError(
          clips, 0, 0,
          fmt::format("the file name {} {}: rename it or move it out of the folder", Shown(rel),
                      control ? "holds a control character" : "is not UTF-8"));
    }
    relative.push_back(std::move(rel));
  }
  std::sort(relative.begin(), relative.end());
  if (relative.empty()) throw InputError(clips, 0, 0, "no *.bvh file in this folder");
  std::vector<Job> jobs;
  for (const std::string& rel : relative) {
    Job job;
    job.key = rel;
    job.edit = defaults;
    job.edit.clip = (fs::path(clips) / rel).generic_string();
    job.edit.constraints = constraints;
    if (retarget) {
      job.retarget = retarget;
      job.edit.constraints.clear();
      const auto channels = job.edit.options.position_channels;
      job.edit.options = edit::Options{};
      job.edit.options.position_channels = channels;
    }
    job.edit.output = (fs::path(out) / rel).generic_string();
    if (!reports.empty()) {
      job.edit.report =
          (fs::path(reports) / (rel.substr(0, rel.size() - 4) + ".report.json")).generic_string();
    }
    jobs.push_back(std::move(job));
  }
  CheckJobs(&jobs, clips, contain.empty() ? "" : ContainPlace(contain, ""), "--contain");
  return jobs;
}

Shard ParseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  auto number = [](std::string_view s, int* v) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string_view::npos) {
      return false;
    }
    *v = std::stoi(std::string(s));
    return true;
  };
  Shard s;
  if (slash == std::string::npos || !number(std::string_view(text).substr(0, slash), &s.index) ||
      !number(std::string_view(text).substr(slash + 1), &s.count) || s.count < 1 ||
      s.index >= s.count) {
    throw UsageError("--shard " + text +
                     ": expected I/N with 0 <= I < N (shards are 0-based: 0/4 ... 3/4)");
  }
  return s;
}

int ShardOf(const std::string& key, int count) {
  hash::Sha256 sha;
  sha.Update(key);
  const hash::Sha256Digest d = sha.Finish();
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | d[static_cast<std::size_t>(i)];
  return static_cast<int>(v % static_cast<std::uint64_t>(count));
}

}  // namespace mwarp::batch
