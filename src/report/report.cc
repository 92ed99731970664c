#include "report/report.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <initializer_list>
#include <iterator>

#include "core/text.h"

namespace mwarp::report {

namespace {

nlohmann::ordered_json Vec(const Vec3& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

template <typename T>
nlohmann::ordered_json Optional(const std::optional<T>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

// Shortest round-trip decimal, as in the JSON form.
std::string Num(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// Like Num, with ".0" on integral values, as nlohmann::json writes doubles.
std::string JsonNum(double v) {
  std::string s = Num(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string Join(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& item : items) {
    if (!s.empty()) s += ';';
    s += item;
  }
  return s;
}

// A CSV text field (RFC 4180): quoted when it holds a comma, a quote or a line break, and
// neutralised when a spreadsheet would read it as a formula (core/text.h CsvText).
std::string Field(const std::string& v) { return CsvText(v); }

std::string OptionalNum(const std::optional<double>& v) { return v ? Num(*v) : ""; }

}  // namespace

nlohmann::ordered_json ConstraintToJson(const ConstraintRecord& r) {
  nlohmann::ordered_json j;
  j["index"] = r.index;
  j["frame"] = r.frame;
  j["k"] = r.k;
  j["window"] = {r.window_first, r.window_last};
  j["effector"] = r.effector;
  j["joint"] = r.joint;
  j["target"] = Vec(r.target);
  j["achieved"] = Vec(r.achieved);
  j["error"] = r.error;
  j["orientation_error_deg"] = Optional(r.orientation_error_deg);
  j["status"] = r.status;
  j["met"] = r.met;
  j["adjustments"] = r.adjustments;
  j["clamped"] = r.clamped;
  j["phi_deg"] = Optional(r.phi_deg);
  j["beta_deg"] = Optional(r.beta_deg);
  j["warnings"] = r.warnings;
  return j;
}

std::string ToJson(const Report& r) {
  nlohmann::ordered_json j;
  j["clip"] = r.clip;
  j["constraints_file"] = r.constraints;
  if (r.output) j["output"] = {{"path", r.output->path}, {"sha256", r.output->sha256}};
  const Options& o = r.options;
  j["options"] = {{"swivel", o.swivel},
                  {"soft_reach", o.soft_reach},
                  {"limits", o.limits},
                  {"roles", Optional(o.roles)},
                  {"k", Optional(o.k)},
                  {"strict", o.strict},
                  {"position_channels", {{"root", o.position_root}, {"others", o.position_others}}},
                  {"numbers", o.numbers}};
  j["summary"] = {{"constraints", r.constraint_records.size()},
                  {"met", r.met},
                  {"limited", r.limited},
                  {"unreachable", r.unreachable},
                  {"worst_error", r.worst_error},
                  {"frames", r.frame_records.size()},
                  {"frames_changed", r.frames_changed},
                  {"max_fit_levels", r.max_fit_levels},
                  {"fit_tolerance_met", r.fit_tolerance_met},
                  {"max_fit_residual", r.max_fit_residual},
                  {"frames_limit_corrected", r.frames_limit_corrected}};
  nlohmann::ordered_json constraints = nlohmann::ordered_json::array();
  for (const ConstraintRecord& c : r.constraint_records) constraints.push_back(ConstraintToJson(c));
  j["constraints"] = std::move(constraints);
  if (!r.out_of_range.empty()) {
    nlohmann::ordered_json keys = nlohmann::ordered_json::array();
    for (const Report::OutOfRangeRecord& k : r.out_of_range) {
      nlohmann::ordered_json key;
      key["constraint"] = k.constraint;
      key["effector"] = k.effector;
      key["frame"] = k.frame;
      if (k.time) key["time"] = *k.time;
      key["action"] = k.skipped ? "skipped" : "clamped";
      if (!k.skipped) key["to"] = k.to;
      keys.push_back(std::move(key));
    }
    j["out_of_range"] = std::move(keys);
  }
  // The frames, one compact object per line: written directly, since a JSON tree of thousands of
  // small objects costs more than the whole edit (bench/edit). Numbers as in nlohmann's output.
  // Joint names come from the BVH file and may be any bytes: invalid UTF-8 becomes U+FFFD.
  std::string s = j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  s.pop_back();  // the closing brace
  s += ",\n  \"frames\": [";
  for (std::size_t i = 0; i < r.frame_records.size(); ++i) {
    const FrameRecord& f = r.frame_records[i];
    s += i ? ",\n    " : "\n    ";
    s += "{\"frame\": " + std::to_string(f.frame) +
         ", \"changed\": " + (f.changed ? "true" : "false") +
         ", \"channels_changed\": " + std::to_string(f.channels_changed) +
         ", \"max_angle_change_deg\": " + JsonNum(f.max_angle_change_deg) +
         ", \"root_displacement\": [" + JsonNum(f.root_displacement.x()) + ", " +
         JsonNum(f.root_displacement.y()) + ", " + JsonNum(f.root_displacement.z()) + "]";
    if (!f.limit_corrections.empty()) {
      s += ", \"limit_corrections\": " +
           nlohmann::ordered_json(f.limit_corrections)
               .dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
    }
    if (!f.warnings.empty()) {
      s += ", \"warnings\": " +
           nlohmann::ordered_json(f.warnings)
               .dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
    }
    s += '}';
  }
  s += r.frame_records.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return s;
}

namespace {

// The CSV's one table: the record kind, then the constraints' columns, the frames' (after the
// shared "frame") and the output's.
constexpr std::string_view kCsvColumns[] = {"record",
                                            "constraint",
                                            "frame",
                                            "k",
                                            "window_first",
                                            "window_last",
                                            "effector",
                                            "joint",
                                            "target_x",
                                            "target_y",
                                            "target_z",
                                            "achieved_x",
                                            "achieved_y",
                                            "achieved_z",
                                            "error",
                                            "orientation_error_deg",
                                            "status",
                                            "met",
                                            "adjustments",
                                            "clamped",
                                            "phi_deg",
                                            "beta_deg",
                                            "warnings",
                                            "changed",
                                            "channels_changed",
                                            "max_angle_change_deg",
                                            "root_dx",
                                            "root_dy",
                                            "root_dz",
                                            "limit_corrections",
                                            "output_path",
                                            "output_sha256"};
using CsvRow = std::array<std::string, std::size(kCsvColumns)>;
constexpr std::size_t kCsvFrame = 2;
constexpr std::size_t kCsvFrameFirst = 23;   // "changed" ... "limit_corrections"
constexpr std::size_t kCsvOutputFirst = 30;  // "output_path", "output_sha256"

// `row` with `cells` from column `first` on.
void Fill(CsvRow& row, std::size_t first, std::initializer_list<std::string> cells) {
  for (const std::string& cell : cells) row[first++] = cell;
}

void Append(const CsvRow& row, std::string& out) {
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (i > 0) out += ',';
    out += row[i];
  }
  out += '\n';
}

}  // namespace

std::string ToCsv(const Report& r) {
  CsvRow header;
  std::copy(std::begin(kCsvColumns), std::end(kCsvColumns), header.begin());
  std::string s;
  Append(header, s);
  for (const ConstraintRecord& c : r.constraint_records) {
    CsvRow row;
    row[0] = "constraint";
    Fill(row, 1,
         {std::to_string(c.index),
          std::to_string(c.frame),
          std::to_string(c.k),
          std::to_string(c.window_first),
          std::to_string(c.window_last),
          c.effector,
          Field(c.joint),
          Num(c.target.x()),
          Num(c.target.y()),
          Num(c.target.z()),
          Num(c.achieved.x()),
          Num(c.achieved.y()),
          Num(c.achieved.z()),
          Num(c.error),
          OptionalNum(c.orientation_error_deg),
          c.status,
          c.met ? "1" : "0",
          Join(c.adjustments),
          Field(Join(c.clamped)),
          OptionalNum(c.phi_deg),
          OptionalNum(c.beta_deg),
          Field(Join(c.warnings))});
    Append(row, s);
  }
  for (const FrameRecord& f : r.frame_records) {
    CsvRow row;
    row[0] = "frame";
    row[kCsvFrame] = std::to_string(f.frame);
    row[kCsvFrameFirst - 1] = Field(Join(f.warnings));  // the "warnings" column
    Fill(row, kCsvFrameFirst,
         {f.changed ? "1" : "0", std::to_string(f.channels_changed), Num(f.max_angle_change_deg),
          Num(f.root_displacement.x()), Num(f.root_displacement.y()), Num(f.root_displacement.z()),
          Field(Join(f.limit_corrections))});
    Append(row, s);
  }
  if (r.output) {
    CsvRow row;
    row[0] = "output";
    Fill(row, kCsvOutputFirst, {Field(r.output->path), r.output->sha256});
    Append(row, s);
  }
  return s;
}

}  // namespace mwarp::report
