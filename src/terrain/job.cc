// The terrain walk as a job (terrain.h Run): plan -> constraints -> edit::Run -> per-contact
// report.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "hash/sha256.h"
#include "terrain/terrain.h"

namespace mwarp::terrain {

namespace {

using constraints::Constraint;
using constraints::Effector;

constraints::ConstraintSet ToConstraints(const Plan& plan, const Vec3& up, int k,
                                         const std::vector<Vec3> captured[2]) {
  constraints::ConstraintSet set;
  set.source = "mwarp terrain";
  set.default_k = k;
  const int n = static_cast<int>(plan.root_offset.size());
  auto add = [&](Constraint c) {
    c.index = c.entry = static_cast<int>(set.constraints.size());
    c.k = k;
    c.k_given = true;
    set.constraints.push_back(c);
  };
  for (int f = 0; f < n; ++f) {
    if (plan.root_offset[U(f)] == 0) continue;
    Constraint c;
    c.frame = f;
    c.effector = Effector::kRoot;
    c.is_offset = true;
    c.target = plan.root_offset[U(f)] * up;
    add(c);
  }
  for (int side = 0; side < 2; ++side) {
    for (int f = 0; f < n; ++f) {
      const FootGoal& g = plan.feet[side][U(f)];
      if (g.position == captured[side][U(f)] && plan.root_offset[U(f)] == 0 && !g.orientation) {
        continue;
      }
      Constraint c;
      c.frame = f;
      c.effector = side == 0 ? Effector::kLeftFoot : Effector::kRightFoot;
      c.target = g.position;
      c.orientation = g.orientation;
      add(c);
    }
  }
  return set;
}

std::vector<double> Vector(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::string Options::Validate() const {
  if (!(std::isfinite(hips_sigma) && hips_sigma > 0)) {
    return fmt::format("hips_sigma: expected a number of seconds > 0, found {}", hips_sigma);
  }
  return "";
}

std::string Request::Validate() const {
  if (std::string m = plan.Validate(); !m.empty()) return m;
  if (std::string m = contacts.Validate(); !m.empty()) return "contacts: " + m;
  if (!clip || !clip->decoded) return "the terrain walk needs a decoded clip (Request::clip)";
  return "";
}

namespace {

const figure::Role kAnkleRole[2] = {figure::Role::kLeftAnkle, figure::Role::kRightAnkle};

// The ankles' world positions on every frame of `values` (Clip::values layout), [0] left.
void AnklesOf(const figure::Figure& fig, std::span<const double> values, std::vector<Vec3> out[2]) {
  const std::size_t nc = static_cast<std::size_t>(fig.clip().num_channels);
  skeleton::Pose pose;
  for (int f = 0; f < fig.clip().num_frames; ++f) {
    skeleton::ComputePose(fig.skeleton(), values.subspan(U(f) * nc, nc), &pose);
    for (int s = 0; s < 2; ++s) out[s][U(f)] = pose.p_world[U(fig.roles()[kAnkleRole[s]])];
  }
}

// Per side and swing frame, how much of its captured clearance over the old ground the written
// foot (contacts::FootPoints) lost over the new ground (file units, >= 0); whether some loss is
// beyond kClearanceSlack x leg.
bool ClearanceLost(const figure::Figure& fig, const Plan& plan, const ground::Terrain& terrain,
                   std::span<const double> values, std::vector<double> (&lost)[2]) {
  const std::size_t nc = static_cast<std::size_t>(fig.clip().num_channels);
  const int n = fig.clip().num_frames;
  const Vec3& up = plan.axes.up;
  const figure::BodyMeasures& m = fig.measures();
  bool any = false;
  skeleton::Pose pose;
  for (int s = 0; s < 2; ++s) lost[s].assign(U(n), 0.0);
  for (int f = 0; f < n; ++f) {
    if (plan.feet[0][U(f)].planted && plan.feet[1][U(f)].planted) continue;
    skeleton::ComputePose(fig.skeleton(), values.subspan(U(f) * nc, nc), &pose);
    const skeleton::Pose& was = fig.CapturedPoses()[U(f)];
    for (int s = 0; s < 2; ++s) {
      if (plan.feet[s][U(f)].planted) continue;
      const int ankle = fig.roles()[kAnkleRole[s]];
      const std::vector<Vec3> a = contacts::FootPoints(fig.skeleton(), ankle, was);
      const std::vector<Vec3> b = contacts::FootPoints(fig.skeleton(), ankle, pose);
      for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
        const double loss = (up.dot(a[i]) - plan.old_ground) -
                            (up.dot(b[i]) - ground::HeightUnder(terrain, plan.axes, b[i]));
        lost[s][U(f)] = std::max(lost[s][U(f)], loss);
      }
      any = any || lost[s][U(f)] > kClearanceSlack * (m.upper_leg[s] + m.lower_leg[s]);
    }
  }
  return any;
}

// The plan's keys edited on the figure (edit::Run, every value kept).
edit::Outcome EditPlan(const Request& request, const figure::Figure& fig, const Plan& plan,
                       const Vec3& up, const std::vector<Vec3> captured[2]) {
  const bvh::Clip& clip = fig.clip();
  const int k = std::max(1, static_cast<int>(std::lround(kKeySeconds / clip.frame_time)));
  edit::Request r;
  r.clip_name = clip.source;
  r.figure = &fig;
  r.constraints = ToConstraints(plan, up, k, captured);
  r.roles = request.roles;
  r.roles_source = request.roles_source;
  r.limits = request.limits;
  r.limits_source = request.limits_source;
  r.options.position_channels = request.position_channels;
  r.keep_values = true;
  r.report = edit::ReportFormat::kNone;
  return edit::Run(r);
}

// Per contact: error and slide by FK of the written ankles; the keys' verdicts.
std::vector<ContactReport> ContactReports(const Outcome& out, const Vec3& up, int frames,
                                          const std::vector<Vec3> written[2]) {
  std::vector<const report::ConstraintRecord*> by_frame[2];
  by_frame[0].assign(U(frames), nullptr);
  by_frame[1].assign(U(frames), nullptr);
  for (const report::ConstraintRecord& rec : out.edit.record.constraint_records) {
    if (rec.effector == "left_foot") by_frame[0][U(rec.frame)] = &rec;
    if (rec.effector == "right_foot") by_frame[1][U(rec.frame)] = &rec;
  }
  std::vector<ContactReport> reports;
  for (const ContactGoal& g : out.plan.contacts) {
    ContactReport cr;
    cr.goal = g;
    cr.contact = out.found.contacts[U(g.contact)];
    for (int f = cr.contact.start; f <= cr.contact.end; ++f) {
      cr.max_error = std::max(
          cr.max_error, (written[g.side][U(f)] - out.plan.feet[g.side][U(f)].position).norm());
      if (f > cr.contact.start) {
        const Vec3 step = written[g.side][U(f)] - written[g.side][U(f - 1)];
        cr.max_slide = std::max(cr.max_slide, (step - up.dot(step) * up).norm());
      }
      if (const report::ConstraintRecord* rec = by_frame[g.side][U(f)]) {
        cr.met = cr.met && rec->met;
        for (const std::string& j : rec->clamped) {
          if (std::find(cr.limited.begin(), cr.limited.end(), j) == cr.limited.end()) {
            cr.limited.push_back(j);
          }
        }
      }
    }
    reports.push_back(std::move(cr));
  }
  return reports;
}

struct Totals {
  double worst = 0;  // largest ContactReport::max_error
  int limited = 0;   // contacts with a joint held at a limit
  int changed = 0;   // frames the edit changed
};

Totals Count(const Outcome& out) {
  Totals t;
  for (const ContactReport& cr : out.contacts) {
    t.worst = std::max(t.worst, cr.max_error);
    t.limited += cr.limited.empty() ? 0 : 1;
  }
  t.changed = out.plan.identity ? 0 : out.edit.record.frames_changed;
  return t;
}

std::string SummaryOf(const Outcome& out, const Totals& t, int frames) {
  if (out.plan.identity) {
    return fmt::format("terrain at the clip's own ground: {} contacts, clip written unchanged",
                       out.contacts.size());
  }
  return fmt::format(
      "{} contacts planted ({} with a joint held at a limit), {} of {} keys met, worst error "
      "{:.3g}, {} of {} frames changed",
      out.contacts.size(), t.limited,
      out.edit.record.constraint_records.size() - out.edit.unmet.size(),
      out.edit.record.constraint_records.size(), t.worst, t.changed, frames);
}

std::string ReportJson(const Request& request, const Outcome& out, const Totals& t, int frames) {
  const bvh::Clip& clip = *request.clip;
  using J = nlohmann::ordered_json;
  J rep;
  rep["clip"] = clip.source;
  rep["terrain"] = request.terrain_name;
  // The written BVH and its SHA-256, as an edit's report names its output (report.h OutputRecord):
  // sha256sum of the file at `path` (relative to the report's folder) prints `sha256`.
  hash::Sha256 sha;
  for (const std::string_view piece : out.bvh.Views()) sha.Update(piece);
  rep["output"] = {{"path", request.output_name}, {"sha256", hash::Hex(sha.Finish())}};
  rep["units"] = "file";
  rep["up_axis"] = out.found.ground.up_label;
  rep["old_ground"] = out.plan.old_ground;
  rep["identity"] = out.plan.identity;
  rep["summary"] = {{"contacts", out.contacts.size()}, {"worst_error", t.worst},
                    {"limited_contacts", t.limited},   {"unmet_keys", out.edit.unmet.size()},
                    {"frames_changed", t.changed},     {"frames", frames}};
  J list = J::array();
  for (const ContactReport& cr : out.contacts) {
    J e;
    e["effector"] = contacts::PartName(cr.contact.part);
    e["start"] = cr.contact.start;
    e["end"] = cr.contact.end;
    e["captured"] = Vector(cr.contact.position);
    e["target"] = Vector(cr.goal.target);
    e["new_ground"] = cr.goal.new_ground;
    e["rise"] = cr.goal.rise;
    e["normal"] = Vector(cr.goal.normal);
    e["max_error"] = cr.max_error;
    e["max_slide"] = cr.max_slide;
    e["met"] = cr.met;
    e["limited"] = cr.limited;
    list.push_back(std::move(e));
  }
  rep["contacts"] = std::move(list);
  J hips = J::array();
  for (double o : out.plan.root_offset) hips.push_back(o);
  rep["hips_offset"] = std::move(hips);
  return rep.dump(2, ' ', false, J::error_handler_t::replace) + "\n";
}

}  // namespace

Outcome Run(const Request& request) {
  if (const std::string m = request.Validate(); !m.empty()) throw UsageError(m);
  const bvh::Clip& clip = *request.clip;
  Outcome out;
  for (const std::string& w : clip.warnings)
    out.warnings.push_back(clip.source + ": warning: " + w);
  figure::Spec spec;
  spec.position_channels = request.position_channels;
  if (request.roles) spec.roles.push_back({*request.roles, request.roles_source, "roles"});
  if (request.limits) spec.limits = *request.limits;
  const figure::Figure fig(clip, spec);
  out.found = contacts::Find(fig, request.contacts);
  out.plan = MakePlan(fig, out.found, request.ground, request.plan);
  const Vec3 up = out.found.ground.up;
  const int n = clip.num_frames;

  // Captured ankles (the plan's reference), then the edit and the ankles it wrote.
  std::vector<Vec3> captured[2];
  for (const skeleton::Pose& pose : fig.CapturedPoses()) {
    for (int s = 0; s < 2; ++s) captured[s].push_back(pose.p_world[U(fig.roles()[kAnkleRole[s]])]);
  }
  std::vector<Vec3> written[2] = {captured[0], captured[1]};
  if (out.plan.identity) {
    bvh::FrameRows none;
    out.bvh = bvh::WriteRows(clip, none);
  } else {
    out.edit = EditPlan(request, fig, out.plan, up, captured);
    // Swing clearance the edit lost (an ankle limit turning a foot toe down): lifted, edited again.
    std::vector<double> lost[2];
    for (int pass = 0; pass < kClearancePasses &&
                       ClearanceLost(fig, out.plan, request.ground, out.edit.values, lost);
         ++pass) {
      LiftSwings(lost, clip.frame_time, &out.plan);
      out.edit = EditPlan(request, fig, out.plan, up, captured);
    }
    out.bvh = std::move(out.edit.bvh);
    out.exit = out.edit.exit;
    AnklesOf(fig, out.edit.values, written);
  }
  out.contacts = ContactReports(out, up, n, written);
  const Totals totals = Count(out);
  out.summary = SummaryOf(out, totals, n);
  out.report = ReportJson(request, out, totals, n);
  return out;
}

}  // namespace mwarp::terrain
