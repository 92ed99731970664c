// Measures of the written clip and the report (plan.h Measure, ReportJson, ReportCsv,
// SummaryLine).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "edit/edit.h"
#include "figure/anatomy.h"
#include "retarget/plan.h"

namespace mwarp::retarget::detail {

namespace {

using figure::Role;
using J = nlohmann::ordered_json;

int R(Role r) { return static_cast<int>(r); }

double Lowest(const skeleton::Skeleton& s, int ankle, const skeleton::Pose& pose, const Vec3& up) {
  double low = std::numeric_limits<double>::infinity();
  for (const Vec3& q : contacts::FootPoints(s, ankle, pose)) low = std::min(low, q.dot(up));
  return low;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double x = p / 100.0 * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(x));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (x - static_cast<double>(i)) * (v[j] - v[i]);
}

std::vector<double> V(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

struct Effector {
  const char* name;
  Role role;
};
constexpr Effector kEffectors[] = {{"left_hand", Role::kLeftWrist},
                                   {"right_hand", Role::kRightWrist},
                                   {"left_foot", Role::kLeftAnkle},
                                   {"right_foot", Role::kRightAnkle},
                                   {"head", Role::kHead}};
constexpr Role kAnkle[2] = {Role::kLeftAnkle, Role::kRightAnkle};
constexpr const char* kFoot[2] = {"left_foot", "right_foot"};

}  // namespace

void Measure(const Written& w, Outcome* out) {
  const Plan& plan = *w.plan;
  const skeleton::Skeleton& ts = w.output->skeleton();
  const skeleton::Skeleton& ss = w.source->skeleton();
  const std::vector<skeleton::Pose>& poses = w.output->CapturedPoses();
  const std::vector<skeleton::Pose>& sposes = w.source->CapturedPoses();
  const int n = w.output->clip().num_frames;
  const Vec3& up = plan.target_up;
  const Vec3& sup = plan.source_up;
  auto horizontal = [&](const Vec3& v, const Vec3& u) { return Vec3(v - v.dot(u) * u); };
  Summary& sum = out->summary;
  sum = Summary{};
  sum.frames = n;
  sum.source_frames = w.request->source->num_frames;
  sum.joints = ts.size();
  sum.kept = static_cast<int>(plan.kept.size());
  sum.height = w.output->measures().height;

  // Holds, per contact.
  out->contacts.clear();
  std::vector<int> contact_index(w.found->contacts.size(), -1);
  for (const Hold& h : w.holds) {
    if (contact_index[U(h.contact)] < 0) {
      const contacts::Contact& c = w.found->contacts[U(h.contact)];
      contact_index[U(h.contact)] = static_cast<int>(out->contacts.size());
      out->contacts.push_back(ContactHold{kFoot[h.side], c.start, c.end, 0, 0, 0.0});
    }
    ContactHold& ch = out->contacts[U(contact_index[U(h.contact)])];
    const int ankle = plan.target_roles[U(R(kAnkle[h.side]))];
    const double e = (poses[U(h.frame)].p_world[U(ankle)] - h.target).norm();
    ++ch.keys;
    if (e <= edit::kPositionTolerance * w.leg[U(h.side)]) ++ch.met;
    ch.worst_error = std::max(ch.worst_error, e);
    sum.worst_hold_error = std::max(sum.worst_hold_error, e);
  }
  for (const ContactHold& c : out->contacts) {
    sum.keys += c.keys;
    sum.keys_met += c.met;
  }
  sum.contacts = static_cast<int>(out->contacts.size());

  // Feet.
  out->feet.clear();
  std::vector<double> slides, source_slides, depths;
  for (int side = 0; side < 2; ++side) {
    FootSeries fs;
    fs.effector = kFoot[side];
    const int ankle = plan.target_roles[U(R(kAnkle[side]))];
    const int sankle = plan.source_roles[U(R(kAnkle[side]))];
    fs.joint = ts.joint(ankle).name;
    fs.contact = contacts::Mask(
        *w.found, side == 0 ? contacts::Part::kLeftFoot : contacts::Part::kRightFoot, n);
    for (int f = 0; f < n; ++f) {
      const Vec3 p = poses[U(f)].p_world[U(ankle)];
      const double slide =
          f == 0 ? 0.0 : horizontal(p - poses[U(f - 1)].p_world[U(ankle)], up).norm();
      const double height = Lowest(ts, ankle, poses[U(f)], up) - w.ground_target;
      fs.slide.push_back(slide);
      fs.height.push_back(height);
      fs.penetration.push_back(std::max(0.0, -height));
      depths.push_back(std::max(0.0, -height));
      if (f > 0 && fs.contact[U(f)] && fs.contact[U(f - 1)]) {
        slides.push_back(slide);
        const Vec3 d = sposes[U(f)].p_world[U(sankle)] - sposes[U(f - 1)].p_world[U(sankle)];
        source_slides.push_back(plan.s_h * horizontal(d, sup).norm());
      }
    }
    out->feet.push_back(std::move(fs));
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  };
  sum.slide_mean = mean(slides);
  sum.slide_max = slides.empty() ? 0.0 : *std::max_element(slides.begin(), slides.end());
  sum.source_slide_mean = mean(source_slides);
  sum.penetration_p95 = Percentile(depths, 95);
  sum.penetration_max = depths.empty() ? 0.0 : *std::max_element(depths.begin(), depths.end());

  // Effectors against the scaled source.
  out->effectors.clear();
  for (const Effector& e : kEffectors) {
    EffectorSeries es;
    es.effector = e.name;
    const int tj = plan.target_roles[U(R(e.role))];
    const int sj = plan.source_roles[U(R(e.role))];
    es.target_joint = ts.joint(tj).name;
    es.source_joint = ss.joint(sj).name;
    for (int f = 0; f < n; ++f) {
      const double d =
          (poses[U(f)].p_world[U(tj)] - ToTarget(plan, sposes[U(f)].p_world[U(sj)])).norm();
      es.error.push_back(d);
      es.max = std::max(es.max, d);
      es.mean += d / n;
    }
    out->effectors.push_back(std::move(es));
  }

  // Limits: held by the transfer, and left in the output (against the source's frame).
  out->limits.clear();
  const figure::Anatomy& ta = (w.limits_anatomy ? w.limits_anatomy : w.output)->anatomy();
  const figure::Anatomy& sa = w.source->anatomy();
  const figure::JointLimits& limits = w.output->limits();
  const double tol = kLimitToleranceDeg * kDegToRad;
  for (int f = 0; f < n; ++f) {
    LimitRecord rec;
    rec.frame = f;
    if (U(f) < w.held.size()) rec.held = w.held[U(f)];
    const figure::LimitAngles source = sa.Measure(sposes[U(f)], limits);
    const figure::LimitAngles angles = ta.Measure(poses[U(f)], limits);
    for (const figure::LimitViolation& v : figure::CheckLimits(limits, source, angles, tol)) {
      rec.left.push_back(std::string(v.angle) + (v.side < 0    ? ""
                                                 : v.side == 0 ? " left"
                                                               : " right"));
    }
    if (!rec.held.empty()) ++sum.frames_limit_held;
    sum.limit_violations += static_cast<int>(rec.left.size());
    if (!rec.held.empty() || !rec.left.empty()) out->limits.push_back(std::move(rec));
  }
}

std::string SummaryLine(const Written& w, const Outcome& out) {
  const Summary& s = out.summary;
  std::string line = fmt::format("{} frames onto {}: ", s.frames, w.request->target_name);
  if (w.request->options.contacts == ContactsMode::kOff) {
    line += "contacts off";
  } else {
    line += fmt::format("{} contacts held ({} of {} keys met, worst error {:.3g})", s.contacts,
                        s.keys_met, s.keys, s.worst_hold_error);
  }
  line += fmt::format(", slide {:.3g} (source {:.3g}), penetration p95 {:.3g}", s.slide_mean,
                      s.source_slide_mean, s.penetration_p95);
  if (s.frames_limit_held > 0)
    line += fmt::format(", limits held on {} frames", s.frames_limit_held);
  if (s.limit_violations > 0) line += fmt::format(", {} limit violations left", s.limit_violations);
  line += fmt::format(", {} of {} joints kept from the target's pose", s.kept, s.joints);
  return line;
}

std::string ReportJson(const Written& w, const Outcome& out) {
  const Request& rq = *w.request;
  const Plan& plan = *w.plan;
  const Options& o = rq.options;
  J rep;
  rep["source"] = rq.source_name;
  rep["target"] = rq.target_name;
  rep["output"] = rq.output_name;
  rep["map"] = rq.map ? J(rq.map_name) : J(nullptr);
  rep["units"] = "target file";
  rep["options"] = {{"source_pose", PoseChoiceName(o.source_pose)},
                    {"target_pose", PoseChoiceName(o.target_pose)},
                    {"scale", ScaleChoiceName(o.scale)},
                    {"contacts", NameOf(kContactsModes, o.contacts)},
                    {"hands", NameOf(kHandsModes, o.hands)},
                    {"fps", FpsChoiceName(o.fps)},
                    {"hold_seconds", o.hold_seconds},
                    {"source_roles", rq.source_roles ? J(rq.source_roles_name) : J(nullptr)},
                    {"target_roles", rq.target_roles ? J(rq.target_roles_name) : J(nullptr)},
                    {"limits", rq.limits ? J(rq.limits_name) : J("built-in")}};
  auto pose = [](const PoseRecord& p) {
    J j;
    j["pose"] = p.kind == PoseKind::kFrame ? "frame" : "rest";
    j["frame"] = p.kind == PoseKind::kFrame ? J(p.frame) : J(nullptr);
    j["reason"] = p.reason;
    return j;
  };
  rep["poses"] = {{"source", pose(plan.source_ref.record)},
                  {"target", pose(plan.target_ref.record)}};
  static constexpr const char* kScaleModes[] = {"auto", "none", "factor"};
  rep["scale"] = {{"mode", kScaleModes[static_cast<int>(plan.map.scale_mode)]},
                  {"horizontal", plan.s_h},
                  {"vertical", plan.s_v},
                  {"reason", plan.scale_reason}};
  const Quat q(plan.axes);
  const Quat qc = q.w() < 0 ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
  rep["axes"] = {{"source_up", V(plan.source_up)},
                 {"target_up", V(plan.target_up)},
                 {"rotation", {qc.w(), qc.x(), qc.y(), qc.z()}}};
  rep["ground"] = {{"source", w.ground_source}, {"target", w.ground_target}};
  rep["frames"] = {{"count", out.summary.frames},
                   {"frame_time", w.output->clip().frame_time},
                   {"source_count", out.summary.source_frames},
                   {"source_frame_time", rq.source->frame_time},
                   {"resampled", out.summary.frames != out.summary.source_frames ||
                                     w.output->clip().frame_time != rq.source->frame_time},
                   {"how", w.resampling}};
  J roles = J::array();
  for (int r = 0; r < figure::kNumRoles; ++r) {
    roles.push_back({{"role", figure::RoleKey(static_cast<Role>(r))},
                     {"source", plan.map.source_roles[U(r)].second},
                     {"target", plan.map.target_roles[U(r)].second}});
  }
  J joints = J::array();
  for (const JointRule& r : plan.map.joints) {
    J e;
    e["target"] = r.target;
    e["rule"] = NameOf(kRules, r.rule);
    e["role"] = r.role.empty() ? J(nullptr) : J(r.role);
    e["source"] = r.source.empty() ? J(nullptr) : J(r.source);
    e["next"] = r.next.empty() ? J(nullptr) : J(r.next);
    e["share"] = r.share;
    joints.push_back(std::move(e));
  }
  rep["mapping"] = {{"roles", roles},
                    {"joints", joints},
                    {"kept", plan.kept},
                    {"unused_source", plan.unused_source},
                    {"same_skeleton", plan.same_skeleton}};
  J contacts = J::array();
  for (const ContactHold& c : out.contacts) {
    contacts.push_back({{"effector", c.effector},
                        {"start", c.start},
                        {"end", c.end},
                        {"keys", c.keys},
                        {"met", c.met},
                        {"worst_error", c.worst_error}});
  }
  rep["contacts"] = std::move(contacts);
  J feet = J::array();
  for (const FootSeries& f : out.feet) {
    J c = J::array();
    for (std::uint8_t x : f.contact) c.push_back(x != 0);
    feet.push_back({{"effector", f.effector},
                    {"joint", f.joint},
                    {"contact", c},
                    {"slide", f.slide},
                    {"height", f.height},
                    {"penetration", f.penetration}});
  }
  rep["feet"] = std::move(feet);
  J effectors = J::array();
  for (const EffectorSeries& e : out.effectors) {
    effectors.push_back({{"effector", e.effector},
                         {"source_joint", e.source_joint},
                         {"target_joint", e.target_joint},
                         {"mean", e.mean},
                         {"max", e.max},
                         {"error", e.error}});
  }
  rep["effectors"] = std::move(effectors);
  J limits = J::array();
  for (const LimitRecord& l : out.limits) {
    limits.push_back({{"frame", l.frame}, {"held", l.held}, {"left", l.left}});
  }
  rep["limits"] = std::move(limits);
  rep["edit"] = {{"keys", w.edit_keys}, {"frames_changed", w.edit_frames_changed}};
  const Summary& s = out.summary;
  rep["summary"] = {{"frames", s.frames},
                    {"source_frames", s.source_frames},
                    {"joints", s.joints},
                    {"kept", s.kept},
                    {"contacts", s.contacts},
                    {"keys", s.keys},
                    {"keys_met", s.keys_met},
                    {"worst_hold_error", s.worst_hold_error},
                    {"slide_mean", s.slide_mean},
                    {"slide_max", s.slide_max},
                    {"source_slide_mean", s.source_slide_mean},
                    {"penetration_p95", s.penetration_p95},
                    {"penetration_max", s.penetration_max},
                    {"height", s.height},
                    {"frames_limit_held", s.frames_limit_held},
                    {"limit_violations", s.limit_violations}};
  return rep.dump(2, ' ', false, J::error_handler_t::replace) + "\n";
}

std::string ReportCsv(const Written& w, const Outcome& out) {
  std::string csv = "frame,time";
  for (const FootSeries& f : out.feet) {
    csv += fmt::format(",{0}_contact,{0}_slide,{0}_height,{0}_penetration", f.effector);
  }
  for (const EffectorSeries& e : out.effectors) csv += fmt::format(",{}_error", e.effector);
  csv += "\n";
  const double dt = w.output->clip().frame_time;
  for (int f = 0; f < out.summary.frames; ++f) {
    csv += fmt::format("{},{}", f, f * dt);
    for (const FootSeries& s : out.feet) {
      csv += fmt::format(",{},{},{},{}", s.contact[U(f)] ? 1 : 0, s.slide[U(f)], s.height[U(f)],
                         s.penetration[U(f)]);
    }
    for (const EffectorSeries& e : out.effectors) csv += fmt::format(",{}", e.error[U(f)]);
    csv += "\n";
  }
  return csv;
}

}  // namespace mwarp::retarget::detail
