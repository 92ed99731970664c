// `mwarp edit` as one job (edit.h: Request, Validate, Run, Outcome).
#include <fmt/format.h>

#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "edit/edit.h"
#include "hash/sha256.h"

namespace mwarp::edit {

constraints::ClipScale ScaleOf(const figure::Figure& figure) {
  const bvh::Clip& clip = figure.clip();
  return {clip.num_frames, clip.frame_time, clip.num_frames > 0 ? figure.measures().height : 0.0};
}

std::string Options::Validate() const {
  if (!(soft_reach >= 0.0 && soft_reach <= kMaxSoftReach)) {
    return fmt::format("soft_reach: expected a number from 0 to {}, found {}", kMaxSoftReach,
                       soft_reach);
  }
  if (k && *k < 0) return fmt::format("k: expected an integer from 0 to 2147483647, found {}", *k);
  return "";
}

std::string Request::Validate() const {
  if (std::string m = options.Validate(); !m.empty()) return m;
  if (!clip && !figure) return "an edit needs a clip (Request::clip or Request::figure)";
  return "";
}

namespace {

figure::Spec FigureSpec(const Request& request, const constraints::ConstraintSet& set) {
  figure::Spec spec;
  spec.position_channels = request.options.position_channels;
  spec.roles.push_back({set.role_overrides, set.source, "skeleton.roles"});
  if (request.roles) spec.roles.push_back({*request.roles, request.roles_source, "roles"});
  if (request.limits) spec.limits = *request.limits;
  return spec;
}

// The report's record of the options (names from their tables).
report::Options ReportOptions(const Request& request, const skeleton::Skeleton& skel) {
  report::Options o;
  o.swivel = ik::SwivelModeName(request.options.swivel);
  o.soft_reach = request.options.soft_reach;
  if (request.limits) o.limits = request.limits_source;
  if (request.roles) o.roles = request.roles_source;
  o.k = request.options.k;
  o.strict = request.options.strict;
  o.position_root = skeleton::PositionModeName(skel.policy().root);
  o.position_others = skeleton::PositionModeName(skel.policy().others);
  o.numbers = NameOf(kNumberFormats, request.options.numbers);
  return o;
}

}  // namespace

Outcome Run(const Request& request) {
  if (const std::string m = request.Validate(); !m.empty()) throw UsageError(m);
  const bvh::Clip& clip = request.figure ? request.figure->clip() : *request.clip;
  Outcome out;
  out.frames = clip.num_frames;
  for (const std::string& w : clip.warnings) {
    out.warnings.push_back(clip.source + ": warning: " + w);
  }
  constraints::ConstraintSet set = request.constraints;
  if (!request.figure) {
    out.figure = std::make_shared<const figure::Figure>(clip, FigureSpec(request, set));
  }
  const figure::Figure& fig = request.figure ? *request.figure : *out.figure;
  const skeleton::Skeleton& skel = fig.skeleton();
  constraints::ResolveOnClip(ScaleOf(fig), &set);
  constraints::ApplyDefaultK(request.options.k, &set);
  constraints::CheckAgainstClip(set, clip.num_frames, fig.roles(), skel);

  EditOptions options;
  options.swivel = request.options.swivel;
  options.soft_reach = request.options.soft_reach;
  options.numbers = request.options.numbers;
  options.full_values = request.keep_values;
  options.frame_records = request.report != ReportFormat::kNone;
  EditResult result = Edit(fig, set, options);

  report::Report& rep = result.report;
  rep.clip = request.clip_name;
  rep.constraints = set.source;
  rep.options = ReportOptions(request, skel);
  for (const report::ConstraintRecord& r : rep.constraint_records) {
    if (!r.met) out.unmet.push_back(r.index);
  }
  out.exit = result.all_met ? ExitCode::kOk : ExitCode::kUnreachable;
  if (!(request.options.strict && !result.all_met)) {
    out.bvh = bvh::WriteRows(clip, result.changes);
    if (request.report != ReportFormat::kNone) {
      hash::Sha256 sha;
      for (const std::string_view piece : out.bvh.Views()) sha.Update(piece);
      rep.output = report::OutputRecord{request.output_name, hash::Hex(sha.Finish())};
    }
    if (request.report == ReportFormat::kJson) out.report = report::ToJson(rep);
    if (request.report == ReportFormat::kCsv) out.report = report::ToCsv(rep);
  }
  if (request.keep_values) out.values = std::move(result.values);
  out.record = std::move(rep);
  return out;
}

std::string Summary(const Outcome& o) {
  const report::Report& r = o.record;
  return fmt::format(
      "{} of {} constraints met, {} unreachable{}, worst error {:.3g}, {} of {} frames changed",
      r.met, r.constraint_records.size(), r.unreachable,
      r.limited > 0 ? fmt::format(", {} limited", r.limited) : "", r.worst_error, r.frames_changed,
      o.frames);
}

// "right_hand at frame 60: limited: position off by 6.19e-15 (within 0.0368), orientation off by
// 55.1 deg (more than 0.0001 deg)".
std::string Describe(const report::ConstraintRecord& r) {
  std::string out =
      fmt::format("constraints[{}] ({} at frame {}) {}: {}: position off by {:.3g} ({} {:.3g})",
                  r.index, r.effector, r.frame, r.met ? "met" : "not met", r.status, r.error,
                  r.error <= r.position_tolerance ? "within" : "more than", r.position_tolerance);
  if (r.orientation_error_deg) {
    const bool ok = *r.orientation_error_deg <= kOrientationToleranceDeg;
    out += fmt::format(", orientation off by {:.3g} deg ({} {:.3g} deg)", *r.orientation_error_deg,
                       ok ? "within" : "more than", kOrientationToleranceDeg);
  }
  return out;
}

std::vector<std::string> UnmetMessages(const Outcome& o) {
  std::vector<std::string> out;
  for (int i : o.unmet) {
    out.push_back(Describe(o.record.constraint_records[static_cast<std::size_t>(i)]));
  }
  return out;
}

std::vector<std::string> ConstraintMessages(const Outcome& o) {
  std::vector<std::string> out;
  for (const report::ConstraintRecord& r : o.record.constraint_records) out.push_back(Describe(r));
  return out;
}

}  // namespace mwarp::edit
