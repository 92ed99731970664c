// The report's measurement: FK of the edited values at every constraint, the warnings of moved
// feet, held limits and joint speeds over their bound, and the per-frame records.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "edit/pipeline.h"

namespace mwarp::edit::internal {

using constraints::Chain;
using constraints::Constraint;
using constraints::Effector;
using figure::Role;

Pipeline::Evaluation Pipeline::Evaluate(const Constraint& c, std::span<const double> frame,
                                        skeleton::Pose* pose, const figure::BodyMeasures& body) {
  Evaluation e;
  skeleton::ComputePose(skeleton_, frame, pose);
  double scale = body.height;
  double allowance = 0.0;  // soft reach: how far short of the target the joint may stop
  if (ChainOf(c.effector) == Chain::kRoot) {
    e.achieved = skeleton_.LocalTranslation(0, frame);
    e.target = Record(c).target;  // WarpRoot's
  } else {
    const Solved& s = solved_[static_cast<std::size_t>(c.index)];
    e.achieved = pose->p_world[static_cast<std::size_t>(roles_[TargetRole(c.effector)])];
    e.target = s.target;
    if (std::find(s.result.warnings.begin(), s.result.warnings.end(),
                  ik::SolveWarning::kSoftReach) != s.result.warnings.end()) {
      allowance = s.result.soft_shortfall;
    }
    scale = s.result.chain_length;
  }
  e.error = (e.achieved - e.target).norm();
  bool met = true;
  if (c.orientation) {
    const auto j = static_cast<std::size_t>(roles_[TargetRole(c.effector)]);
    e.orientation_error_deg =
        AngleBetweenDeg(c.orientation->toRotationMatrix(), pose->world_R_joint[j]);
    met = *e.orientation_error_deg <= kOrientationToleranceDeg;
  }
  if (scale <= 0.0) scale = 1.0;
  e.position_tolerance = allowance + kPositionTolerance * scale;
  e.met = met && e.error <= e.position_tolerance;
  return e;
}

// The report: FK of the edited values at every constrained frame, warnings, per-frame changes.
void Pipeline::Measure() {
  skeleton::Pose pose;
  const figure::BodyMeasures& body = figure_.measures();
  for (const Constraint& c : set_.constraints) MeasureConstraint(c, &pose, body);
  WarnMovedFeet();
  WarnLimitCorrections();
  const std::vector<std::int64_t> held = store_.Frames();  // before WarnSpeeds reads neighbours
  RecordFrames(held);
  WarnSpeeds(held);
}

// Constraint c's record (where its effector is against its target, its solve's status, changes
// and warnings) and its share of the summary's counts.
void Pipeline::MeasureConstraint(const Constraint& c, skeleton::Pose* pose,
                                 const figure::BodyMeasures& body) {
  report::Report& rep = result_.report;
  report::ConstraintRecord& r = Record(c);
  const Evaluation e = Evaluate(c, Current(c.frame), pose, body);
  r.achieved = e.achieved;
  r.target = e.target;
  r.error = e.error;
  r.orientation_error_deg = e.orientation_error_deg;
  r.position_tolerance = e.position_tolerance;
  r.met = e.met;
  if (ChainOf(c.effector) == Chain::kRoot) {
    r.status = e.met ? "reached" : "unreachable";
  } else {
    RecordSolve(solved_[static_cast<std::size_t>(c.index)], &r);
  }
  if (e.met) {
    ++rep.met;
  } else {
    ++(r.status == "unreachable" || r.status == "degenerate" ? rep.unreachable : rep.limited);
    result_.all_met = false;
  }
  rep.worst_error = std::max(rep.worst_error, r.error);
}

// What the last solve of a chain constraint says: its joint, status, adjustments, clamped joints,
// swivel (hands) and warnings.
void Pipeline::RecordSolve(const Solved& s, report::ConstraintRecord* r) {
  const Constraint& c = *s.constraint;
  const ik::ChainResult& res = s.result;
  r->joint = skeleton_.joint(roles_[TargetRole(c.effector)]).name;
  r->status = std::string(ik::StatusName(res.status));
  r->adjustments.clear();
  if (res.collar_moved) r->adjustments.push_back("collar");
  if (res.chest_moved) r->adjustments.push_back("chest");
  if (s.hips_adjusted && IsFoot(c.effector)) r->adjustments.push_back("root");
  if (s.body_reach) {
    r->adjustments.push_back("root");
    r->adjustments.push_back("legs");
  }
  r->clamped.clear();
  for (Role role : res.clamped) r->clamped.push_back(skeleton_.joint(roles_[role]).name);
  if (IsHand(c.effector)) {
    r->phi_deg = res.phi_deg;
    r->beta_deg = res.beta_deg;
  }
  for (ik::SolveWarning w : res.warnings) {
    r->warnings.push_back(
        w == ik::SolveWarning::kSoftReach
            ? fmt::format("soft reach: the joint stops {:.6g} short of the target",
                          res.soft_shortfall)
            : std::string(ik::WarningText(w)));
  }
  r->warnings.insert(r->warnings.end(), s.warnings.begin(), s.warnings.end());
}

// The report's frame records: per frame the store holds, its changed channels, largest angle
// change, root displacement and the limits held there. Frames the store does not hold are
// unchanged, without a limit correction: their records are the default ones.
void Pipeline::RecordFrames(const std::vector<std::int64_t>& held) {
  report::Report& rep = result_.report;
  std::vector<bool> rotation(nc_, false);
  for (const skeleton::Joint& j : skeleton_.joints()) {
    for (const auto& [axis, ch] : j.rotation_channels) {
      (void)axis;
      rotation[static_cast<std::size_t>(ch)] = true;
    }
  }
  if (options_.frame_records) {
    rep.frame_records.resize(static_cast<std::size_t>(nf_));
    for (std::int64_t f = 0; f < nf_; ++f) {
      rep.frame_records[static_cast<std::size_t>(f)].frame = static_cast<int>(f);
    }
  }
  for (const std::int64_t f : held) {
    report::FrameRecord fr;
    fr.frame = static_cast<int>(f);
    const std::span<const double> before = Original(f);
    const std::span<double> after = Current(f);
    for (std::size_t c = 0; c < nc_; ++c) {
      if (SameBits(before[c], after[c])) continue;
      ++fr.channels_changed;
      if (rotation[c]) {
        fr.max_angle_change_deg = std::max(fr.max_angle_change_deg, std::abs(after[c] - before[c]));
      }
    }
    fr.changed = fr.channels_changed > 0;
    if (fr.changed) {
      ++rep.frames_changed;
      fr.root_displacement =
          skeleton_.LocalTranslation(0, after) - skeleton_.LocalTranslation(0, before);
    }
    if (auto it = corrected_.find(f); it != corrected_.end()) {
      fr.limit_corrections.assign(it->second.begin(), it->second.end());
      ++rep.frames_limit_corrected;
    }
    if (options_.frame_records) rep.frame_records[static_cast<std::size_t>(f)] = std::move(fr);
  }
}

// A foot goal that moved the hips moves every foot the frame does not hold: say so when an
// unconstrained foot moves by more than 1e-3 of its leg (with a body move: a planted one).
void Pipeline::WarnMovedFeet() {
  if (hips_windows_.empty()) return;
  skeleton::Pose before, after;
  const figure::BodyMeasures& body = figure_.measures();
  for (const constraints::EffectorInfo& info : constraints::Effectors()) {
    if (info.chain != Chain::kLeg) continue;
    const Effector foot = info.effector;
    const int ankle = roles_[TargetRole(foot)];
    if (ankle < 0) continue;
    std::set<int> held;
    for (const Constraint& c : set_.constraints) {
      if (c.effector == foot) held.insert(c.frame);
    }
    const auto side = static_cast<std::size_t>(info.side);
    const double leg = body.upper_leg[side] + body.lower_leg[side];
    for (const auto& [a, b] : hips_windows_) {
      double worst = 0.0;
      std::int64_t first = -1, last = -1;
      for (std::int64_t f = a; f <= b; ++f) {
        if (held.contains(static_cast<int>(f))) continue;
        // With a body move (reach.cc) a foot in the air goes with the hips.
        if (!body_moves_.empty() && !FootPlanted(side, f)) continue;
        skeleton::ComputePose(skeleton_, Original(f), &before);
        skeleton::ComputePose(skeleton_, Current(f), &after);
        const double d = (after.p_world[static_cast<std::size_t>(ankle)] -
                          before.p_world[static_cast<std::size_t>(ankle)])
                             .norm();
        if (d > 1e-3 * leg) {
          if (first < 0) first = f;
          last = f;
        }
        worst = std::max(worst, d);
      }
      if (first < 0) continue;
      // On the foot constraints whose hips adjustment lies in this window.
      for (Solved& s : solved_) {
        if (!s.constraint || s.constraint->frame < a || s.constraint->frame > b) continue;
        if (s.body_reach) {
          Record(*s.constraint)
              .warnings.push_back(fmt::format(
                  "the body moves to reach it, and the {} it keeps moves by up to {:.6g} "
                  "(frames {}..{}): its leg cannot hold it there",
                  constraints::EffectorName(foot), worst, first, last));
        } else if (s.hips_adjusted && IsFoot(s.constraint->effector)) {
          Record(*s.constraint)
              .warnings.push_back(fmt::format(
                  "the hips move to reach it, and the unconstrained {} moves by up to {:.6g} "
                  "(frames {}..{}); constrain it to keep it planted",
                  constraints::EffectorName(foot), worst, first, last));
        }
      }
    }
  }
}

void Pipeline::WarnLimitCorrections() {
  if (corrected_.empty()) return;
  for (const Constraint& c : set_.constraints) {
    std::int64_t first = -1, last = -1;
    int count = 0;
    for (const auto& [f, what] : corrected_) {
      if (f < c.frame - c.k || f > c.frame + c.k) continue;
      if (first < 0) first = f;
      last = f;
      ++count;
    }
    if (count == 0) continue;
    Record(c).warnings.push_back(fmt::format(
        "joint limits held at {} frame{} of its window ({}..{}; frames[].limit_corrections)", count,
        count == 1 ? "" : "s", first, last));
  }
}

// The speed post-condition (edit.h "Speed"): per frame step f -> f + 1 the store changed and per
// joint with rotation channels, the edited local rotation's turn against 3 x the largest captured
// turn of the five steps around, plus 2 x what the keys ask (the largest average rate of the
// joint's displacement between neighbouring points: keys and window edges; a smooth ease between
// two points peaks at up to twice its average) plus 0.2 deg. Over it,
// the frame's record says so with the reason, and so does every constraint whose window holds it.
void Pipeline::WarnSpeeds(const std::vector<std::int64_t>& held) {
  std::vector<int> joints;
  for (int j = 0; j < static_cast<int>(skeleton_.joints().size()); ++j) {
    if (!skeleton_.joint(j).rotation_channels.empty()) joints.push_back(j);
  }
  const std::vector<std::int64_t> changed = ChangedFrames();
  if (changed.empty() || joints.empty()) return;
  auto is_held = [&](std::int64_t f) { return std::binary_search(held.begin(), held.end(), f); };
  // Local rotations of joint joints[i] at frame f, original (0) or edited (1), each computed on
  // first use (a goal's warnings read the few joints it moved) and cached (a frame the store does
  // not hold is the original in both, decoded once).
  const auto nj = static_cast<std::int64_t>(joints.size());
  std::unordered_map<std::int64_t, Mat3> mats;  // (f x nj + i) x 2 + which
  std::unordered_map<std::int64_t, std::vector<double>> decoded;
  auto local = [&](std::int64_t f, int which, std::size_t i) -> Mat3 {
    const bool in_store = is_held(f);
    if (!in_store) which = 0;
    auto [it, fresh] = mats.try_emplace((f * nj + static_cast<std::int64_t>(i)) * 2 + which);
    if (fresh) {
      std::span<const double> frame;
      if (in_store) {
        frame = which ? std::span<const double>(Current(f)) : Original(f);
      } else {
        auto [d, first] = decoded.try_emplace(f);
        if (first) {
          d->second.resize(nc_);
          bvh::DecodeFrame(clip_, static_cast<int>(f), d->second);
        }
        frame = d->second;
      }
      it->second = skeleton_.LocalRotation(joints[i], frame);
    }
    return it->second;
  };
  // Whether joint joints[i] has its captured rotation channels, bit for bit, at frame f.
  auto unchanged = [&](std::int64_t f, std::size_t i) {
    if (!is_held(f)) return true;
    const std::span<const double> a = Original(f);
    const std::span<double> b = Current(f);
    for (const auto& [axis, ch] : skeleton_.joint(joints[i]).rotation_channels) {
      (void)axis;
      if (!SameBits(a[static_cast<std::size_t>(ch)], b[static_cast<std::size_t>(ch)])) return false;
    }
    return true;
  };
  auto turn = [](const Mat3& a, const Mat3& b) { return AngleBetweenDeg(a, b) * kDegToRad; };
  // The captured turn of joint joints[i] over the step g -> g + 1, on first use.
  std::unordered_map<std::int64_t, double> turns;  // g x nj + i
  auto captured_turn = [&](std::int64_t g, std::size_t i) {
    const std::int64_t key = g * nj + static_cast<std::int64_t>(i);
    if (const auto it = turns.find(key); it != turns.end()) return it->second;
    const double t = turn(local(g, 0, i), local(g + 1, 0, i));
    turns.emplace(key, t);
    return t;
  };
  // The points between which the keys ask a displacement to change.
  std::vector<std::int64_t> points;
  for (const Constraint& c : set_.constraints) {
    for (const std::int64_t p : {std::int64_t{c.frame} - c.k - 1, std::int64_t{c.frame},
                                 std::int64_t{c.frame} + c.k + 1}) {
      points.push_back(std::clamp<std::int64_t>(p, 0, nf_ - 1));
    }
  }
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  auto disp = [&](std::size_t i, std::int64_t a, std::int64_t b) {
    const Mat3 da = local(a, 1, i) * local(a, 0, i).transpose();
    const Mat3 db = local(b, 1, i) * local(b, 0, i).transpose();
    return turn(da, db) / static_cast<double>(std::max<std::int64_t>(1, b - a));
  };
  std::map<std::int64_t, std::vector<std::string>> warned;
  std::set<std::int64_t> steps;  // a step f -> f + 1 touching a changed frame
  for (const std::int64_t f : changed) {
    if (f > 0) steps.insert(f - 1);
    if (f + 1 < nf_) steps.insert(f);
  }
  for (const std::int64_t f : steps) {
    const auto at = std::upper_bound(points.begin(), points.end(), f);
    const std::size_t seg = static_cast<std::size_t>(at - points.begin());  // points[seg-1] <= f
    for (std::size_t i = 0; i < joints.size(); ++i) {
      // A joint the edit left as captured at f and f + 1 turns exactly its captured turn of this
      // step, which its bound holds (3 x at least that turn): nothing to compute.
      if (unchanged(f, i) && unchanged(f + 1, i)) continue;
      const double edited = turn(local(f, 1, i), local(f + 1, 1, i));
      if (edited <= 0.2 * kDegToRad) continue;
      double captured = 0.0;
      for (std::int64_t g = std::max<std::int64_t>(0, f - 2); g <= f + 2 && g + 1 < nf_; ++g) {
        captured = std::max(captured, captured_turn(g, i));
      }
      double ask = 0.0;
      for (std::size_t s = seg >= 2 ? seg - 2 : 0; s <= seg && s + 1 < points.size(); ++s) {
        ask = std::max(ask, disp(i, points[s], points[s + 1]));
      }
      const double bound = 3.0 * captured + 2.0 * ask + 0.2 * kDegToRad;
      if (edited <= bound) continue;
      std::string why;
      for (const std::int64_t g : {f, f + 1}) {
        if (auto it = corrected_.find(g); it != corrected_.end()) {
          for (const std::string& l : it->second) {
            if (why.find(l) == std::string::npos) why += (why.empty() ? "" : ", ") + l;
          }
        }
      }
      why = why.empty() ? "no limit holds here: the displacement is steeper than its keys ask"
                        : "a joint limit holds here (" + why + ")";
      warned[f].push_back(fmt::format(
          "{} turns {:.4g} deg to the next frame, over its bound {:.4g} (3 x the captured {:.4g} "
          "+ 2 x the keys' {:.4g} + 0.2); {}",
          skeleton_.joint(joints[i]).name, edited * kRadToDeg, bound * kRadToDeg,
          captured * kRadToDeg, ask * kRadToDeg, why));
    }
  }
  if (warned.empty()) return;
  report::Report& rep = result_.report;
  if (options_.frame_records) {
    for (auto& [f, w] : warned) rep.frame_records[static_cast<std::size_t>(f)].warnings = w;
  }
  for (const Constraint& c : set_.constraints) {
    const auto lo = warned.lower_bound(std::int64_t{c.frame} - c.k - 1);
    const auto hi = warned.upper_bound(std::int64_t{c.frame} + c.k);
    if (lo == hi) continue;
    Record(c).warnings.push_back(fmt::format(
        "joints turn faster than 3 x the capture plus what the keys ask at {} frame{} of its "
        "window ({}..{}; frames[].warnings)",
        std::distance(lo, hi), std::distance(lo, hi) == 1 ? "" : "s", lo->first,
        std::prev(hi)->first));
  }
}

}  // namespace mwarp::edit::internal
