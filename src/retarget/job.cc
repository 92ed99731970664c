// `mwarp retarget` as one job (retarget.h Run): figures, plan, transfer, limits, holds solved by
// edit::Run, the written text, its measures and the report.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "constraints/constraints.h"
#include "core/rotation.h"
#include "edit/edit.h"
#include "figure/anatomy.h"
#include "figure/figure.h"
#include "json/json.h"
#include "retarget/plan.h"
#include "retarget/retarget.h"

namespace mwarp::retarget {

namespace {

using detail::Plan;
using figure::Role;

int R(Role r) { return static_cast<int>(r); }

// Roles from a map by name (InputError naming the file and the joint when one is missing).
figure::RoleMap RolesFromMap(const skeleton::Skeleton& s,
                             const std::vector<std::pair<std::string, std::string>>& table,
                             const std::string& file, const std::string& map_name,
                             const std::string& side) {
  figure::RoleMap roles;
  for (const auto& [key, joint] : table) {
    const std::optional<Role> role = figure::RoleFromKey(key);
    if (!role) continue;  // ParseMap rejects unknown keys
    const int j = s.Find(joint);
    if (j < 0) {
      throw InputError(file, 0, 0,
                       fmt::format("the map {} does not fit: {} role {} is joint '{}', which this "
                                   "file does not have",
                                   map_name, side, key, joint));
    }
    roles[*role] = j;
    roles.overridden[static_cast<std::size_t>(*role)] = true;
  }
  return roles;
}

figure::RoleMap Roles(const skeleton::Skeleton& s, const std::optional<figure::RoleOverrides>& o,
                      const std::string& source) {
  figure::RoleMap roles = figure::DetectRoles(s);
  if (o) figure::ApplyOverrides(s, *o, source, "roles", &roles);
  return roles;
}

// A clip parsed from text the job wrote (its own output, which always parses).
std::unique_ptr<const bvh::Clip> ParseOwn(std::string text, const std::string& name) {
  return std::make_unique<const bvh::Clip>(bvh::Parse(std::move(text), name));
}

const Role kAnkle[2] = {Role::kLeftAnkle, Role::kRightAnkle};
const Role kHipRole[2] = {Role::kLeftHip, Role::kRightHip};
const Role kKneeRole[2] = {Role::kLeftKnee, Role::kRightKnee};
const Role kWrist[2] = {Role::kLeftWrist, Role::kRightWrist};

// The foot's lowest point along `up` (ankle, joints below it, End Sites).
double Lowest(const skeleton::Skeleton& s, int ankle, const skeleton::Pose& pose, const Vec3& up) {
  double low = std::numeric_limits<double>::infinity();
  for (const Vec3& q : contacts::FootPoints(s, ankle, pose)) low = std::min(low, q.dot(up));
  return low;
}

// The limits pass (retarget.h Limits): each frame of `values` held within the limits widened by
// the source's angles at that frame. Returns, per frame, the angles held ("elbow left").
std::vector<std::vector<std::string>> HoldLimits(const figure::Figure& target_fig,
                                                 const figure::Figure& source_fig,
                                                 std::vector<double>* values) {
  const skeleton::Skeleton& ts = target_fig.skeleton();
  const figure::Anatomy& ta = target_fig.anatomy();
  const figure::Anatomy& sa = source_fig.anatomy();
  const figure::JointLimits& limits = target_fig.limits();
  const std::size_t nc = U(ts.num_channels());
  const int n = static_cast<int>(values->size() / nc);
  const double tol = kLimitToleranceDeg * kDegToRad;
  const std::vector<skeleton::Pose>& sposes = source_fig.CapturedPoses();
  std::vector<std::vector<std::string>> held(U(n));
  skeleton::Pose pose;
  for (int f = 0; f < n; ++f) {
    const std::span<double> row(values->data() + U(f) * nc, nc);
    const std::vector<double> before(row.begin(), row.end());
    const figure::LimitAngles source = sa.Measure(sposes[U(f)], limits);
    for (int round = 0; round < 4; ++round) {
      skeleton::ComputePose(ts, row, &pose);
      const figure::LimitAngles angles = ta.Measure(pose, limits);
      const std::vector<figure::LimitViolation> v =
          figure::CheckLimits(limits, source, angles, tol);
      if (v.empty()) break;
      for (const figure::LimitViolation& lv : v) {
        const figure::JointLimits widened = figure::WidenedLimits(limits, source, lv.side);
        const figure::Anatomy::Correction c =
            ta.HoldLimit(widened, lv.angle, lv.side, pose, source);
        if (c.joint < 0 || !ts.joint(c.joint).euler_order) continue;
        const int p = ts.joint(c.joint).parent;
        const Mat3 local = p == kNoParent
                               ? c.world_R_joint
                               : Mat3(pose.world_R_joint[U(p)].transpose() * c.world_R_joint);
        ts.SetLocalRotation(c.joint, local, before, row);
        skeleton::ComputePose(ts, row, &pose);
        const std::string name = std::string(lv.angle) + (lv.side < 0    ? ""
                                                          : lv.side == 0 ? " left"
                                                                         : " right");
        if (std::find(held[U(f)].begin(), held[U(f)].end(), name) == held[U(f)].end()) {
          held[U(f)].push_back(name);
        }
      }
    }
  }
  return held;
}

}  // namespace

Outcome Run(const Request& request) {
  if (const std::string m = request.Validate(); !m.empty()) throw UsageError(m);
  if (request.map && (request.source_roles || request.target_roles)) {
    throw UsageError(
        "--map gives the roles of both files; --source-roles and --target-roles "
        "cannot be used with it");
  }
  const bvh::Clip& sclip = *request.source;
  const bvh::Clip& tclip = *request.target;
  const Options& opt = request.options;
  Outcome out;
  for (const std::string& w : sclip.warnings) {
    out.warnings.push_back(request.source_name + ": warning: " + w);
  }
  for (const std::string& w : tclip.warnings) {
    out.warnings.push_back(request.target_name + ": warning: " + w);
  }
  if (sclip.num_frames == 0) throw InputError(request.source_name, 0, 0, "the clip has no frames");
  const figure::JointLimits limits =
      request.limits ? *request.limits : figure::DefaultJointLimits();

  // 1. Figures.
  skeleton::Skeleton sskel(sclip, skeleton::ChoosePolicy(sclip, request.position_channels));
  skeleton::Skeleton tskel(tclip, skeleton::ChoosePolicy(tclip, request.position_channels));
  const figure::RoleMap sroles =
      request.map ? RolesFromMap(sskel, request.map->source_roles, request.source_name,
                                 request.map_name, "source")
                  : Roles(sskel, request.source_roles, request.source_roles_name);
  const figure::RoleMap troles =
      request.map ? RolesFromMap(tskel, request.map->target_roles, request.target_name,
                                 request.map_name, "target")
                  : Roles(tskel, request.target_roles, request.target_roles_name);
  const skeleton::PositionPolicy spolicy = sskel.policy(), tpolicy = tskel.policy();
  const figure::Figure source_file(sclip, std::move(sskel), sroles, limits);
  const figure::Figure target(tclip, std::move(tskel), troles, limits);
  const skeleton::Skeleton& ss = source_file.skeleton();
  const skeleton::Skeleton& ts = target.skeleton();

  // 2. The plan.
  Plan plan = detail::MakePlan(request, source_file, target);
  out.map = plan.map;

  // 3. The source's motion at the written rate.
  std::unique_ptr<const bvh::Clip> resampled;
  std::string frame_time = detail::FrameTimeText(sclip);
  double dt = sclip.frame_time;
  std::string resample_how = "not resampled: the source's frame count and frame time";
  if (opt.fps.mode != FpsMode::kSource) {
    dt = opt.fps.mode == FpsMode::kTarget ? tclip.frame_time : 1.0 / opt.fps.rate;
    frame_time =
        opt.fps.mode == FpsMode::kTarget ? detail::FrameTimeText(tclip) : json_text::NumberText(dt);
    if (dt != sclip.frame_time) {
      const std::vector<double> values = detail::Resample(ss, sclip, dt);
      const int m = static_cast<int>(values.size() / U(sclip.num_channels));
      detail::NumberStyle exact;
      exact.eol = sclip.eol;
      resampled =
          ParseOwn(detail::WriteText(sclip, m, frame_time, values, exact), request.source_name);
      resample_how = fmt::format(
          "resampled from {} to {} frames: at t = i x {} s, local rotations by slerp between the "
          "two source frames around t, positions linearly",
          sclip.num_frames, m, frame_time);
    } else {
      resample_how = "not resampled: the target's frame time is the source's";
    }
  }
  std::unique_ptr<const figure::Figure> resampled_fig;
  if (resampled) {
    resampled_fig = std::make_unique<const figure::Figure>(
        *resampled, skeleton::Skeleton(*resampled, spolicy), sroles, limits);
  }
  const figure::Figure& source = resampled_fig ? *resampled_fig : source_file;
  const bvh::Clip& motion = source.clip();
  const int n = motion.num_frames;
  const std::size_t snc = U(motion.num_channels), tnc = U(tclip.num_channels);
  const std::vector<skeleton::Pose>& sposes = source.CapturedPoses();

  // 4. Contacts and grounds.
  const contacts::Result found = contacts::Find(source, opt.detection);
  const double ground_s = found.ground.height;
  const double ground_t = plan.s_v * ground_s;
  const Vec3& up = plan.target_up;

  // 5. Transfer.
  std::vector<double> values(U(n) * tnc);
  for (int f = 0; f < n; ++f) {
    const std::span<double> row(values.data() + U(f) * tnc, tnc);
    std::copy(plan.target_ref.values.begin(), plan.target_ref.values.end(), row.begin());
    const std::span<const double> reference =
        f == 0 ? std::span<const double>(plan.target_ref.values)
               : std::span<const double>(values.data() + U(f - 1) * tnc, tnc);
    const std::span<const double> svalues(motion.values.data() + U(f) * snc, snc);
    detail::TransferFrame(plan, source, target, sposes[U(f)],
                          plan.same_skeleton ? svalues : std::span<const double>(), reference, row);
  }
  const detail::NumberStyle exact{
      detail::NumberStyle::Notation::kShortest, 0, "", " ", "", tclip.eol, true};
  auto figure_of = [&](const bvh::Clip& clip) {
    return std::make_unique<const figure::Figure>(clip, skeleton::Skeleton(clip, tpolicy), troles,
                                                  limits);
  };

  // 6. Limits, on the anatomy of the transferred motion (not for the same skeleton: there the
  // source's angles are the transfer's own).
  std::vector<std::vector<std::string>> held(U(n));
  if (!plan.same_skeleton) {
    const auto first = ParseOwn(detail::WriteText(tclip, n, frame_time, values, exact), "transfer");
    const auto fig = figure_of(*first);
    held = HoldLimits(*fig, source, &values);
  }
  const auto transferred =
      ParseOwn(detail::WriteText(tclip, n, frame_time, values, exact), request.output_name);
  const auto transferred_fig = figure_of(*transferred);
  const std::vector<skeleton::Pose>& tposes = transferred_fig->CapturedPoses();

  // 7. Holds.
  std::vector<detail::Hold> holds;
  if (opt.contacts == ContactsMode::kKeep) {
    for (std::size_t i = 0; i < found.contacts.size(); ++i) {
      const contacts::Contact& c = found.contacts[i];
      if (c.part != contacts::Part::kLeftFoot && c.part != contacts::Part::kRightFoot) continue;
      const int side = c.part == contacts::Part::kLeftFoot ? 0 : 1;
      const int sa = plan.source_roles[U(R(kAnkle[side]))];
      const int ta = plan.target_roles[U(R(kAnkle[side]))];
      for (int f = c.start; f <= c.end; ++f) {
        const Vec3 at = detail::ToTarget(plan, sposes[U(f)].p_world[U(sa)]);
        // Where the source's foot dipped below its ground (the median of its contacts' grounds),
        // the target's rests on it: no sinking the source's ground did not have. (Not onto the
        // same skeleton, where the holds are the source's own positions.)
        const double dip = Lowest(ss, sa, sposes[U(f)], plan.source_up) - ground_s;
        const double clearance = plan.same_skeleton ? dip : std::max(0.0, dip);
        const double own = tposes[U(f)].p_world[U(ta)].dot(up) - Lowest(ts, ta, tposes[U(f)], up);
        detail::Hold h;
        h.frame = f;
        h.side = side;
        h.contact = static_cast<int>(i);
        h.target = at - at.dot(up) * up + (ground_t + own + plan.s_v * clearance) * up;
        holds.push_back(h);
      }
    }
  }
  constraints::ConstraintSet set;
  set.source = "mwarp retarget";
  const int k = static_cast<int>(std::lround(opt.hold_seconds / motion.frame_time));
  set.default_k = k;
  auto add = [&](constraints::Constraint c) {
    c.index = c.entry = static_cast<int>(set.constraints.size());
    c.k = k;
    c.k_given = true;
    set.constraints.push_back(std::move(c));
  };
  for (int side = 0; side < 2; ++side) {
    for (const detail::Hold& h : holds) {
      if (h.side != side) continue;
      constraints::Constraint c;
      c.frame = h.frame;
      c.effector = side == 0 ? constraints::Effector::kLeftFoot : constraints::Effector::kRightFoot;
      c.target = h.target;
      // The foot keeps the transferred foot's world orientation (the source's, aligned): the
      // ankle's height above the foot's lowest point that the key counts on stays what it was.
      const int ta = plan.target_roles[U(R(kAnkle[side]))];
      c.orientation = Quat(tposes[U(h.frame)].world_R_joint[U(ta)]).normalized();
      add(c);
    }
  }
  if (opt.hands != HandsMode::kOff) {
    double arm_s = 0, arm_t = 0;
    for (int side = 0; side < 2; ++side) {
      const Role sh = side == 0 ? Role::kLeftShoulder : Role::kRightShoulder;
      const Role el = side == 0 ? Role::kLeftElbow : Role::kRightElbow;
      auto arm = [&](const skeleton::Pose& p, const std::array<int, figure::kNumRoles>& r) {
        return (p.p_world[U(r[U(R(el))])] - p.p_world[U(r[U(R(sh))])]).norm() +
               (p.p_world[U(r[U(R(kWrist[side]))])] - p.p_world[U(r[U(R(el))])]).norm();
      };
      arm_s += arm(plan.source_ref.pose, plan.source_roles);
      arm_t += arm(plan.target_ref.pose, plan.target_roles);
    }
    const double arm_ratio = arm_s > 0 ? arm_t / arm_s : 1.0;
    const int schest = plan.source_roles[U(R(Role::kChest))];
    const int tchest = plan.target_roles[U(R(Role::kChest))];
    for (int side = 0; side < 2; ++side) {
      const int sw = plan.source_roles[U(R(kWrist[side]))];
      for (int f = 0; f < n; ++f) {
        constraints::Constraint c;
        c.frame = f;
        c.effector =
            side == 0 ? constraints::Effector::kLeftHand : constraints::Effector::kRightHand;
        c.target = opt.hands == HandsMode::kWorld
                       ? detail::ToTarget(plan, sposes[U(f)].p_world[U(sw)])
                       : Vec3(tposes[U(f)].p_world[U(tchest)] +
                              arm_ratio * plan.axes *
                                  (sposes[U(f)].p_world[U(sw)] - sposes[U(f)].p_world[U(schest)]));
        c.relative = constraints::RelativeOrientation{};
        add(c);
      }
    }
  }

  // 8. The edit.
  edit::Outcome edited;
  const bool editing = !set.constraints.empty();
  if (editing) {
    edit::Request r;
    r.clip_name = request.output_name;
    r.figure = transferred_fig.get();
    r.constraints = std::move(set);
    r.options.numbers = edit::NumberFormat::kShortest;
    r.keep_values = true;
    edited = edit::Run(r);
    values = std::move(edited.values);
    if (plan.same_skeleton) {
      for (std::size_t i = 0; i < values.size(); ++i) {
        const double s = motion.values[i];
        if (std::abs(values[i] - s) <= kSameValue) values[i] = s;
      }
    }
  }

  // 9. The written text, in the target's style; a frame with keys gets more digits where the
  // style's would put a held foot further off its key than the tolerance (or than the edit left
  // it).
  const detail::NumberStyle style = detail::StyleOf(tclip);
  const bvh::Clip* same_lines = plan.same_skeleton && !resampled ? &sclip : nullptr;
  detail::Written w;
  w.request = &request;
  w.plan = &plan;
  w.source = &source;
  w.found = &found;
  w.ground_source = ground_s;
  w.ground_target = ground_t;
  w.held = std::move(held);
  w.frame_time = frame_time;
  w.resampling = resample_how;
  w.edited = editing;
  w.edit_keys = editing ? static_cast<int>(edited.record.constraint_records.size()) : 0;
  w.edit_frames_changed = editing ? edited.record.frames_changed : 0;
  for (int side = 0; side < 2; ++side) {
    const skeleton::Pose& p = plan.target_ref.pose;
    auto at = [&](Role r) { return p.p_world[U(plan.target_roles[U(R(r))])]; };
    w.leg[U(side)] = (at(kKneeRole[side]) - at(kHipRole[side])).norm() +
                     (at(kAnkle[side]) - at(kKneeRole[side])).norm();
  }
  std::vector<int> digits;
  {
    std::vector<const detail::Hold*> at(U(n) * 2, nullptr);
    for (const detail::Hold& h : holds) at[U(h.frame) * 2 + U(h.side)] = &h;
    skeleton::Pose pose;
    std::vector<double> row(tnc);
    auto errors = [&](std::span<const double> v, int f, std::array<double, 2>* e) {
      skeleton::ComputePose(ts, v, &pose);
      for (int side = 0; side < 2; ++side) {
        const detail::Hold* h = at[U(f) * 2 + U(side)];
        (*e)[U(side)] =
            h ? (pose.p_world[U(plan.target_roles[U(R(kAnkle[side]))])] - h->target).norm() : 0.0;
      }
    };
    for (int f = 0; f < n; ++f) {
      if (!at[U(f) * 2] && !at[U(f) * 2 + 1]) continue;
      const std::span<const double> exact_row(values.data() + U(f) * tnc, tnc);
      std::array<double, 2> e0{}, e{};
      errors(exact_row, f, &e0);
      int d = -1;
      for (;;) {
        const detail::NumberStyle s = detail::WithDigits(style, d);
        for (std::size_t c = 0; c < tnc; ++c) row[c] = detail::ReadBack(s, exact_row[c]);
        errors(row, f, &e);
        bool ok = true;
        for (int side = 0; side < 2; ++side) {
          const double tol = edit::kPositionTolerance * w.leg[U(side)];
          ok = ok && e[U(side)] <= std::max(tol, e0[U(side)] + tol);
        }
        if (ok || s.notation == detail::NumberStyle::Notation::kShortest) break;
        const int now = d < 0 ? style.digits : d;
        d = now >= 17 ? detail::kShortestDigits : now + 1;
      }
      if (d != -1) {
        if (digits.empty()) digits.assign(U(n), -1);
        digits[U(f)] = d;
      }
    }
  }
  out.bvh = detail::WriteText(tclip, n, frame_time, values, style, same_lines, digits);
  w.holds = std::move(holds);

  // 10. Measures of the written bytes, read back.
  const auto output = ParseOwn(out.bvh, request.output_name);
  const auto output_fig = figure_of(*output);
  w.output = output_fig.get();
  w.limits_anatomy = transferred_fig.get();
  detail::Measure(w, &out);
  out.exit = out.summary.keys_met == out.summary.keys ? ExitCode::kOk : ExitCode::kUnreachable;
  for (const ContactHold& c : out.contacts) {
    if (c.met < c.keys) {
      out.warnings.push_back(fmt::format(
          "{}: warning: {} contact at frames {}..{}: {} of {} keys met, worst error {:.3g}",
          request.output_name, c.effector, c.start, c.end, c.met, c.keys, c.worst_error));
    }
  }
  if (request.report == ReportFormat::kJson) out.report = detail::ReportJson(w, out);
  if (request.report == ReportFormat::kCsv) out.report = detail::ReportCsv(w, out);
  if (request.write_map) out.map_json = MapToJson(out.map);
  out.summary_line = detail::SummaryLine(w, out);
  return out;
}

}  // namespace mwarp::retarget
