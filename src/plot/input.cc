// The page's inputs besides the clips: a report file read back, or rows made from a constraint
// file (plot.h).
#include <spdlog/fmt/fmt.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "json/json.h"
#include "plot/plot.h"

namespace mwarp::plot {

namespace {

// A JSON value with its path, for "<path>: expected ..., found ..." messages.
struct Field {
  const nlohmann::json* v;
  std::string path;
  const std::string* source;

  [[noreturn]] void Fail(std::string_view expected) const {
    std::string found = v->is_null()      ? "null"
                        : v->is_string()  ? "a string"
                        : v->is_array()   ? "an array"
                        : v->is_object()  ? "an object"
                        : v->is_boolean() ? "a boolean"
                                          : v->dump();
    throw InputError(*source, 0, 0,
                     fmt::format("{}: expected {}, found {}", path, expected, found));
  }
  Field At(std::string_view key) const {
    if (!v->is_object()) Fail("an object");
    const auto it = v->find(std::string(key));
    const std::string p = path.empty() ? std::string(key) : path + "." + std::string(key);
    if (it == v->end()) throw InputError(*source, 0, 0, p + ": missing");
    return {&*it, p, source};
  }
  bool Has(std::string_view key) const { return v->is_object() && v->contains(std::string(key)); }
  Field Index(std::size_t i) const { return {&(*v)[i], fmt::format("{}[{}]", path, i), source}; }
  double Number() const {
    if (!v->is_number()) Fail("a number");
    return v->get<double>();
  }
  std::optional<double> NumberOrNull() const {
    if (v->is_null()) return std::nullopt;
    return Number();
  }
  int Int() const {
    if (!v->is_number_integer()) Fail("an integer");
    const auto i = v->get<long long>();
    if (i < -2147483647 || i > 2147483647) Fail("an integer of 32 bits");
    return static_cast<int>(i);
  }
  bool Bool() const {
    if (!v->is_boolean()) Fail("true or false");
    return v->get<bool>();
  }
  std::string String() const {
    if (!v->is_string()) Fail("a string");
    return v->get<std::string>();
  }
  std::size_t ArraySize() const {
    if (!v->is_array()) Fail("an array");
    return v->size();
  }
  Vec3 Vector() const {
    if (ArraySize() != 3) Fail("3 numbers");
    return {Index(0).Number(), Index(1).Number(), Index(2).Number()};
  }
  std::vector<std::string> Strings() const {
    std::vector<std::string> out;
    const std::size_t n = ArraySize();
    for (std::size_t i = 0; i < n; ++i) out.push_back(Index(i).String());
    return out;
  }
};

// A terrain report (`mwarp terrain --report`, terrain/terrain.h): one row per planted contact,
// its span as the window and its middle as the frame; the contact's target, its largest error over
// the span, met, and the joints a limit held. The summary: contacts met / not met, limited
// contacts, worst error, frames changed.
report::Report ParseTerrainReport(const Field& top, report::Report r) {
  const Field summary = top.At("summary");
  summary.At("limited_contacts").Int();  // checked; the rows give limited (unmet at a limit)
  r.worst_error = summary.At("worst_error").Number();
  r.frames_changed = summary.At("frames_changed").Int();
  const Field list = top.At("contacts");
  const std::size_t n = list.ArraySize();
  for (std::size_t i = 0; i < n; ++i) {
    const Field c = list.Index(i);
    report::ConstraintRecord rec;
    rec.index = static_cast<int>(i);
    rec.window_first = c.At("start").Int();
    rec.window_last = c.At("end").Int();
    rec.frame = rec.window_first + (rec.window_last - rec.window_first) / 2;
    rec.effector = c.At("effector").String();
    rec.target = c.At("target").Vector();
    rec.achieved = rec.target;
    rec.error = c.At("max_error").Number();
    rec.met = c.At("met").Bool();
    rec.status = rec.met ? "met" : "unmet";
    rec.clamped = c.At("limited").Strings();
    rec.adjustments.push_back(fmt::format("rise {:.4g}", c.At("rise").Number()));
    (rec.met ? r.met : rec.clamped.empty() ? r.unreachable : r.limited) += 1;
    r.constraint_records.push_back(std::move(rec));
  }
  return r;
}

}  // namespace

report::Report ParseReport(std::string_view text, const std::string& source) {
  // The project's strict reader gives broken JSON its line and column; nlohmann reads the rest.
  const json_text::Document doc = json_text::ParseJsonText(text, source);
  const nlohmann::json j = json_text::Value(doc).ToNlohmann();
  const Field top{&j, "", &source};
  if (!j.is_object()) top.Fail("a JSON object at the top level (a report of mwarp edit)");
  report::Report r;
  if (top.Has("clip")) r.clip = top.At("clip").String();
  if (top.Has("terrain")) return ParseTerrainReport(top, r);
  if (top.Has("constraints_file")) r.constraints = top.At("constraints_file").String();
  const Field summary = top.At("summary");
  r.met = summary.At("met").Int();
  r.limited = summary.At("limited").Int();
  r.unreachable = summary.At("unreachable").Int();
  r.worst_error = summary.At("worst_error").Number();
  r.frames_changed = summary.At("frames_changed").Int();
  const Field list = top.At("constraints");
  const std::size_t n = list.ArraySize();
  for (std::size_t i = 0; i < n; ++i) {
    const Field c = list.Index(i);
    report::ConstraintRecord rec;
    rec.index = c.At("index").Int();
    rec.frame = c.At("frame").Int();
    rec.k = c.At("k").Int();
    const Field window = c.At("window");
    if (window.ArraySize() != 2) window.Fail("[first, last]");
    rec.window_first = window.Index(0).Int();
    rec.window_last = window.Index(1).Int();
    rec.effector = c.At("effector").String();
    rec.joint = c.At("joint").String();
    rec.target = c.At("target").Vector();
    rec.achieved = c.At("achieved").Vector();
    rec.error = c.At("error").Number();
    rec.orientation_error_deg = c.At("orientation_error_deg").NumberOrNull();
    rec.status = c.At("status").String();
    rec.met = c.At("met").Bool();
    rec.adjustments = c.At("adjustments").Strings();
    rec.clamped = c.At("clamped").Strings();
    if (c.Has("warnings")) rec.warnings = c.At("warnings").Strings();
    r.constraint_records.push_back(std::move(rec));
  }
  return r;
}

std::vector<Key> KeysFromReport(const report::Report& report, const skeleton::Skeleton& skeleton,
                                int frames, const std::string& source) {
  std::vector<Key> keys;
  for (std::size_t i = 0; i < report.constraint_records.size(); ++i) {
    const report::ConstraintRecord& r = report.constraint_records[i];
    const auto fail = [&](std::string_view field, const std::string& what) {
      throw InputError(source, 0, 0,
                       fmt::format("constraints[{}].{}: {} (the clip has {} frames and {} joints)",
                                   i, field, what, frames, skeleton.size()));
    };
    if (r.frame < 0 || r.frame >= frames)
      fail("frame", fmt::format("{} is outside the clip", r.frame));
    if (r.window_first < 0 || r.window_last >= frames || r.window_first > r.window_last) {
      fail("window", fmt::format("[{}, {}] is not a range of frames of the clip", r.window_first,
                                 r.window_last));
    }
    if (!r.joint.empty() && skeleton.Find(r.joint) < 0) {
      fail("joint", fmt::format("'{}' is not a joint of the clip", r.joint));
    }
    keys.push_back({r, true});
  }
  return keys;
}

std::vector<Key> KeysFromConstraints(const constraints::ConstraintSet& set,
                                     const skeleton::Skeleton& skeleton,
                                     const figure::RoleMap& roles, int frames,
                                     std::span<const double> original,
                                     std::span<const double> edited) {
  const auto n = static_cast<std::size_t>(skeleton.num_channels());
  const auto frame = [&](std::span<const double> values, int f) {
    return values.subspan(static_cast<std::size_t>(f) * n, n);
  };
  // The joint a constraint's target is on: its effector's role, the first ROOT for root.
  const auto joint_of = [&](const constraints::Constraint& c) {
    const std::optional<figure::Role> role = constraints::EffectorRole(c.effector);
    return role ? roles[*role] : 0;
  };
  skeleton::Pose pose_o, pose_e;
  std::vector<Key> keys;
  for (const constraints::Constraint& c : set.constraints) {
    skeleton::ComputePose(skeleton, frame(original, c.frame), &pose_o);
    skeleton::ComputePose(skeleton, frame(edited, c.frame), &pose_e);
    // The frame's root move: what its root constraints ask of the first ROOT joint.
    Vec3 root_move = Vec3::Zero();
    for (const constraints::Constraint& r : set.constraints) {
      if (r.frame != c.frame || r.effector != constraints::Effector::kRoot) continue;
      root_move += r.is_offset ? r.target : Vec3(r.target - pose_o.p_world[0]);
    }
    const int j = joint_of(c);
    const auto uj = static_cast<std::size_t>(j);
    Key key;
    report::ConstraintRecord& rec = key.record;
    rec.index = c.index;
    rec.frame = c.frame;
    rec.k = c.k;
    rec.window_first = std::max(0, c.frame - c.k);
    rec.window_last = static_cast<int>(std::min<long long>(frames - 1, 1LL * c.frame + c.k));
    rec.effector = std::string(constraints::EffectorName(c.effector));
    rec.joint = skeleton.joint(j).name;  // root: the first ROOT joint, as the report names it
    if (c.effector == constraints::Effector::kRoot) {
      rec.target = pose_o.p_world[0] + root_move;
    } else if (c.is_offset) {
      rec.target = pose_o.p_world[uj] + root_move + c.target;
    } else if (c.relative_to) {
      // Relative to another joint of the captured pose, once the frame's root move is applied.
      const int ref = c.relative_to->role ? roles[*c.relative_to->role] : 0;
      rec.target =
          pose_o.p_world[static_cast<std::size_t>(std::max(ref, 0))] + root_move + c.target;
    } else {
      rec.target = c.target;
    }
    rec.achieved = pose_e.p_world[uj];
    rec.error = (rec.achieved - rec.target).norm();
    keys.push_back(std::move(key));
  }
  return keys;
}

}  // namespace mwarp::plot
