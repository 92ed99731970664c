// `mwarp edit` as one job (edit.h: Request, Validate, Run, Outcome).
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "edit/edit.h"
#include "hash/sha256.h"

namespace mwarp::edit {

namespace {

// world_R_figure at `frame` (constraints.h "axes": "figure"): columns left, up, forward, with up
// the clip's up axis and left from the hips and shoulders; nullopt when neither pair is mapped or
// the pairs point along up.
std::optional<Mat3> FigureAxesAt(const figure::Figure& figure, int frame) {
  using figure::Role;
  const figure::RoleMap& roles = figure.roles();
  const Role pairs[2][2] = {{Role::kLeftHip, Role::kRightHip},
                            {Role::kLeftShoulder, Role::kRightShoulder}};
  bool any = false;
  for (const auto& pair : pairs) any = any || (roles[pair[0]] >= 0 && roles[pair[1]] >= 0);
  if (!any) return std::nullopt;
  const bvh::Clip& clip = figure.clip();
  std::vector<double> values(static_cast<std::size_t>(clip.num_channels));
  bvh::DecodeFrame(clip, frame, values);
  skeleton::Pose pose;
  skeleton::ComputePose(figure.skeleton(), values, &pose);
  const Vec3& up = figure.measures().up;
  Vec3 across = Vec3::Zero();
  double lengths = 0.0;
  for (const auto& pair : pairs) {
    if (roles[pair[0]] < 0 || roles[pair[1]] < 0) continue;
    const Vec3 d = pose.p_world[static_cast<std::size_t>(roles[pair[0]])] -
                   pose.p_world[static_cast<std::size_t>(roles[pair[1]])];
    across += d;
    lengths += d.norm();
  }
  const Vec3 left = across - across.dot(up) * up;
  if (!(left.norm() > 1e-6 * lengths)) return std::nullopt;
  Mat3 r;
  r.col(0) = left.normalized();
  r.col(1) = up;
  r.col(2) = r.col(0).cross(up);
  return r;
}

}  // namespace

constraints::ClipScale ScaleOf(const figure::Figure& figure) {
  const bvh::Clip& clip = figure.clip();
  constraints::ClipScale scale{clip.num_frames, clip.frame_time,
                               clip.num_frames > 0 ? figure.measures().height : 0.0};
  scale.up = figure.measures().up;
  if (clip.num_frames > 0) {
    scale.figure_axes = [&figure](int frame) { return FigureAxesAt(figure, frame); };
  }
  return scale;
}

namespace {

// Length units a file or clip is likely written in, in metres.
struct Unit {
  std::string_view name;  // plural, for the message
  double metres;
};
constexpr Unit kUnits[] = {{"millimetres", 0.001}, {"centimetres", 0.01}, {"decimetres", 0.1},
                           {"metres", 1.0},        {"inches", 0.0254},    {"feet", 0.3048}};

// The clip's unit when its figure height fits a human (1.0 to 2.3 m) in exactly one unit.
const Unit* ClipUnit(double height) {
  const Unit* found = nullptr;
  for (const Unit& u : kUnits) {
    const double metres = height * u.metres;
    if (metres >= 1.0 && metres <= 2.3) {
      if (found) return nullptr;
      found = &u;
    }
  }
  return found;
}

// " — is the file in centimetres?": among the units in which `length` (clip units) would not be
// far (within kFarFactor x `reach`), the one that makes it nearest to `reach` (by ratio), when
// the clip's unit is known; else "".
std::string UnitGuess(double length, double reach, double height) {
  const Unit* clip = ClipUnit(height);
  if (!clip) return "";
  const Unit* best = nullptr;
  double best_score = 0.0;
  for (const Unit& u : kUnits) {
    if (&u == clip) continue;
    const double converted = length * u.metres / clip->metres;
    if (converted > kFarFactor * reach) continue;
    const double score = std::abs(std::log(converted / reach));
    if (!best || score < best_score) {
      best = &u;
      best_score = score;
    }
  }
  if (!best) return "";
  return fmt::format(" \u2014 is the file in {} (the clip looks like {})?", best->name, clip->name);
}

}  // namespace

std::vector<std::string> FarTargets(const figure::Figure& figure,
                                    const constraints::ConstraintSet& resolved) {
  using constraints::Chain;
  std::vector<std::string> out;
  const bvh::Clip& clip = figure.clip();
  const figure::BodyMeasures& body = figure.measures();
  const figure::RoleMap& roles = figure.roles();
  if (clip.num_frames == 0 || !(body.height > 0)) return out;
  std::vector<double> values(static_cast<std::size_t>(clip.num_channels));
  skeleton::Pose pose;
  int posed = -1;
  auto at = [&](int frame, figure::Role role) {
    if (posed != frame) {
      bvh::DecodeFrame(clip, frame, values);
      skeleton::ComputePose(figure.skeleton(), values, &pose);
      posed = frame;
    }
    return pose.p_world[static_cast<std::size_t>(roles[role])];
  };
  for (const constraints::Constraint& c : resolved.constraints) {
    if (c.hold) continue;
    const constraints::EffectorInfo& info = constraints::Info(c.effector);
    const bool relative = c.is_offset || c.relative_to;
    double reach = body.height;
    std::optional<figure::Role> start;
    if (info.chain == Chain::kArm) {
      reach = body.upper_arm[info.side] + body.lower_arm[info.side];
      start = info.roles[2];
    } else if (info.chain == Chain::kLeg) {
      reach = body.upper_leg[info.side] + body.lower_leg[info.side];
      start = info.roles[0];
    } else if (info.chain == Chain::kHead) {
      reach = (at(c.frame, figure::Role::kNeck) - at(c.frame, figure::Role::kChest)).norm() +
              (at(c.frame, figure::Role::kHead) - at(c.frame, figure::Role::kNeck)).norm();
      start = figure::Role::kNeck;
    }
    if (!(reach > 0)) continue;
    double length = c.target.norm();
    if (!relative && start) length = (c.target - at(c.frame, *start)).norm();
    if (!relative && !start) continue;  // an absolute root position: anywhere is a place
    if (!(length > kFarFactor * reach)) continue;
    out.push_back(fmt::format(
        "{} ({} at frame {}): {} {:.3g} is {:.3g}\u00d7 the figure height {:.3g} and {:.3g}\u00d7 "
        "the {} reach {:.3g}{}",
        constraints::PathOf(c), info.name, c.frame,
        c.is_offset ? "offset"
                    : (c.relative_to ? "position from " + c.relative_to->name
                                     : std::string("distance from the chain's start")),
        length, length / body.height, body.height, length / reach,
        info.chain == Chain::kArm    ? "arm's"
        : info.chain == Chain::kLeg  ? "leg's"
        : info.chain == Chain::kHead ? "neck's"
                                     : "figure's",
        reach, UnitGuess(length, reach, body.height)));
  }
  return out;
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
  constraints::ResolveOnClip(ScaleOf(fig), &set, request.options.out_of_range);
  constraints::ApplyDefaultK(request.options.k, &set);
  constraints::CheckAgainstClip(set, clip.num_frames, fig.roles(), skel);
  for (const std::string& w : FarTargets(fig, set)) {
    if (request.options.far_targets_error) {
      throw InputError(set.source, 0, 0,
                       w + " (on " + request.clip_name + "; --far-targets error)");
    }
    out.warnings.push_back(set.source + ": warning: " + w + " (on " + request.clip_name + ")");
  }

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
  for (const constraints::ConstraintSet::OutOfRangeKey& k : set.out_of_range) {
    out.warnings.push_back(fmt::format(
        "{}: warning: {} ({} at frame {}{}) is past the clip's end (frame {}): {} (on {})",
        set.source, k.path, constraints::EffectorName(k.effector), k.frame,
        k.time ? fmt::format(", {:g} s", *k.time) : "", clip.num_frames - 1,
        k.skipped ? "skipped" : fmt::format("clamped to frame {}", k.clamped_to),
        request.clip_name));
    rep.out_of_range.push_back({k.path, std::string(constraints::EffectorName(k.effector)), k.frame,
                                k.time, k.skipped, k.clamped_to});
  }
  for (report::ConstraintRecord& r : rep.constraint_records) {
    const constraints::Constraint& c = set.constraints[static_cast<std::size_t>(r.index)];
    if (c.clamped_from) {
      r.warnings.push_back(fmt::format("clamped to frame {} from frame {}{} past the clip's end",
                                       c.frame, *c.clamped_from,
                                       c.time ? fmt::format(" ({:g} s)", *c.time) : ""));
    }
  }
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
