#include "edit/edit.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "core/error.h"

namespace mwarp::edit {

namespace {

using constraints::Constraint;
using constraints::Effector;
using roles::Role;

bool IsHand(Effector e) { return e == Effector::kLeftHand || e == Effector::kRightHand; }

// The effector's joint role (wrist, ankle, head); callers handle root first.
Role TargetRole(Effector e) { return *constraints::EffectorRole(e); }

double AngleBetweenDeg(const Mat3& a, const Mat3& b) {
  const Mat3 r = a.transpose() * b;
  const double c = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  const Vec3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(skew.norm() / 2.0, c) * kRadToDeg;
}

bool IsFoot(Effector e) { return e == Effector::kLeftFoot || e == Effector::kRightFoot; }

// Per-frame state of one non-root constraint while its frame is solved: the generic chain result
// (whichever solver ran), enough for the displacement points and the report.
struct Solved {
  const Constraint* constraint = nullptr;
  Vec3 target = Vec3::Zero();
  std::string status;                       // StatusName of the solver's status
  std::vector<Role> clamped;                // joints held at a limit
  std::vector<std::string> adjustments;     // "collar", "chest", "root"
  std::optional<double> phi_deg, beta_deg;  // hands only
  bool chest_moved = false;                 // the solve changed the chest's channels
  std::vector<int> joints;                  // chain joints this constraint's solver may change
  double chain_length = 0.0;
};

class Pipeline {
 public:
  Pipeline(const bvh::Clip& clip, const skeleton::Skeleton& skeleton, const roles::RoleMap& roles,
           const constraints::ConstraintSet& set, const EditOptions& options)
      : clip_(clip),
        skeleton_(skeleton),
        roles_(roles),
        set_(set),
        options_(options),
        nc_(static_cast<std::size_t>(clip.num_channels)),
        points_(nc_) {}

  EditResult Run() {
    result_.values = clip_.values;
    result_.report.constraint_records.resize(set_.constraints.size());
    WarpRoot();
    SolveChains();
    WarpChannels(/*root_only=*/false);
    WarpAdjustments();
    Measure();
    return std::move(result_);
  }

 private:
  std::span<double> Frame(std::vector<double>& v, int f) {
    return {v.data() + static_cast<std::size_t>(f) * nc_, nc_};
  }
  std::span<const double> Original(int f) const { return clip_.Frame(f); }

  const ik::ArmSolver& Arm(Effector e) {
    const int side = e == Effector::kLeftHand ? 0 : 1;
    if (!arms_[side]) {
      arms_[side] = std::make_unique<ik::ArmSolver>(skeleton_, roles_,
                                                    side == 0 ? ik::Side::kLeft : ik::Side::kRight,
                                                    options_.limits, clip_.Frame(0));
    }
    return *arms_[side];
  }

  // 1. Root constraints: displacement points on the root's position channels, warped at once.
  void WarpRoot() {
    const skeleton::Joint& root = skeleton_.joint(0);
    for (const Constraint& c : set_.constraints) {
      if (c.effector != Effector::kRoot) continue;
      const Vec3 p0 = skeleton_.LocalTranslation(0, Original(c.frame));
      const Vec3 delta = c.is_offset ? c.target : Vec3(c.target - p0);
      for (int a = 0; a < 3; ++a) {
        const int ch = root.position_channel[static_cast<std::size_t>(a)];
        if (ch >= 0) points_[static_cast<std::size_t>(ch)].push_back({c.frame, delta[a], c.k});
      }
      report::ConstraintRecord& r = Record(c);
      r.target = p0 + delta;
      r.joint = root.name;
    }
    WarpChannels(/*root_only=*/true);
  }

  report::ConstraintRecord& Record(const Constraint& c) {
    report::ConstraintRecord& r =
        result_.report.constraint_records[static_cast<std::size_t>(c.index)];
    r.index = c.index;
    r.frame = c.frame;
    r.effector = std::string(constraints::EffectorName(c.effector));
    return r;
  }

  const ik::LegSolver& Leg(Effector e) {
    const int side = e == Effector::kLeftFoot ? 0 : 1;
    if (!legs_[side]) {
      legs_[side] = std::make_unique<ik::LegSolver>(skeleton_, roles_,
                                                    side == 0 ? ik::Side::kLeft : ik::Side::kRight,
                                                    options_.limits, clip_.Frame(0));
    }
    return *legs_[side];
  }

  const ik::HeadSolver& Head() {
    if (!head_) {
      head_ = std::make_unique<ik::HeadSolver>(skeleton_, roles_, options_.limits, clip_.Frame(0));
    }
    return *head_;
  }

  // 2. Every other constraint, frame by frame, on the root-displaced motion.
  void SolveChains() {
    std::map<int, std::vector<const Constraint*>> by_frame;
    for (const Constraint& c : set_.constraints) {
      if (c.effector != Effector::kRoot) by_frame[c.frame].push_back(&c);
    }
    skeleton::Pose pose;
    std::map<int, int> frame_radius;  // constrained frame -> largest k there (root frames too)
    for (const Constraint& c : set_.constraints) {
      int& k = frame_radius[c.frame];
      k = std::max(k, c.k);
    }
    for (const auto& [m, list] : by_frame) {
      // The root-displaced frame: the original with the root's channels as warped in step 1.
      const std::span<double> warped = Frame(result_.values, m);
      std::vector<double> frame(warped.begin(), warped.end());
      skeleton::ComputePose(skeleton_, frame, &pose);
      std::vector<Solved> solved;
      bool has_head = false;
      for (const Constraint* c : list) {
        Solved s;
        s.constraint = c;
        const int joint = roles_[TargetRole(c->effector)];
        const Vec3 p = pose.p_world[static_cast<std::size_t>(joint)];
        s.target = c->is_offset ? Vec3(p + c->target) : c->target;
        has_head = has_head || c->effector == Effector::kHead;
        solved.push_back(std::move(s));
      }
      const bool root_adjusted = AdjustRoot(m, solved, &frame);
      for (std::size_t i = 0; i < solved.size(); ++i) {
        // With a head goal at this frame the head chain owns the chest (its 3-DOF root); hands
        // keep the chest as the head leaves it and adjust with the collar only.
        SolveOne(&solved[i], /*hold_shared=*/has_head, &frame);
        // A later chain that moved a joint shared with earlier ones: solve those again with the
        // shared joints held (issue 4/5: every goal of the frame holds together).
        if (i > 0 && SharedJointMoved(solved, i)) {
          for (std::size_t j = 0; j < i; ++j) {
            if (IsHand(solved[j].constraint->effector)) {
              SolveOne(&solved[j], /*hold_shared=*/true, &frame);
            }
          }
        }
      }
      // Displacement points of every channel of every chain solved at m.
      std::map<int, int> radius;  // channel -> largest k among the chains containing it
      for (const Solved& s : solved) {
        for (int j : s.joints) {
          for (const auto& [axis, ch] : skeleton_.joint(j).rotation_channels) {
            (void)axis;
            int& k = radius[ch];
            k = std::max(k, s.constraint->k);
          }
        }
      }
      const std::span<const double> original = Original(m);
      for (const auto& [ch, k] : radius) {
        const std::size_t c = static_cast<std::size_t>(ch);
        points_[c].push_back({m, frame[c] - original[c], k});
      }
      if (root_adjusted) {
        // The hips' channels relative to the root-displaced values, fitted in a pass of their own
        // (step 1's root warp is already in result_.values).
        int k = 0;
        for (const Solved& s : solved) k = std::max(k, s.constraint->k);
        for (int ch : HipsChannels()) {
          const std::size_t c = static_cast<std::size_t>(ch);
          adjust_points_[ch].push_back({m, frame[c] - warped[c], k});
        }
        adjusted_frames_.insert(m);
      }
      for (Solved& s : solved) {
        if (root_adjusted && IsFoot(s.constraint->effector)) s.adjustments.push_back("root");
        RecordSolve(s);
      }
    }
    // Every other constrained frame keeps the hips as they are there (zero points), so a root
    // adjustment at one frame does not move the goals of its neighbours.
    if (!adjust_points_.empty()) {
      for (const auto& [m, k] : frame_radius) {
        if (adjusted_frames_.count(m)) continue;
        for (auto& [ch, pts] : adjust_points_) pts.push_back({m, 0.0, k});
      }
    }
  }

  int HipsJoint() const {
    const int hips = roles_[Role::kHips];
    return hips >= 0 ? hips : 0;
  }

  std::vector<int> HipsChannels() const {
    const skeleton::Joint& j = skeleton_.joint(HipsJoint());
    std::vector<int> out;
    for (int ch : j.position_channel) {
      if (ch >= 0) out.push_back(ch);
    }
    for (const auto& [axis, ch] : j.rotation_channels) {
      (void)axis;
      out.push_back(ch);
    }
    return out;
  }

  // Root (hips) adjustment: when a foot goal of this frame is out of its leg's reach, the least
  // move of the hips that brings every foot goal of the frame into reach (ik::SolveRootAdjustment),
  // written into `frame` before any chain is solved. Returns true if the hips moved.
  bool AdjustRoot(int m, const std::vector<Solved>& solved, std::vector<double>* frame) {
    (void)m;
    std::vector<ik::LegReach> reach;
    ik::LegFrame lf;
    for (const Solved& s : solved) {
      if (!IsFoot(s.constraint->effector)) continue;
      const ik::LegSolver& leg = Leg(s.constraint->effector);
      leg.Prepare(*frame, &lf);
      ik::LegReach r;
      leg.Reach(lf, &r.p_world_hip, &r.d_min, &r.d_max);
      r.p_world_goal = s.target;
      reach.push_back(r);
    }
    if (reach.empty()) return false;
    skeleton::Pose pose;
    skeleton::ComputePose(skeleton_, *frame, &pose);
    const int hips = HipsJoint();
    const ik::RootAdjustment adj =
        ik::SolveRootAdjustment(reach, pose.p_world[static_cast<std::size_t>(hips)]);
    if (!adj.needed) return false;
    const std::vector<double> reference = *frame;
    return ik::ApplyRootAdjustment(skeleton_, hips, adj, reference, *frame);
  }

  bool SharedJointMoved(const std::vector<Solved>& solved, std::size_t i) const {
    const Solved& later = solved[i];
    if (!later.chest_moved) return false;
    const int chest = roles_[Role::kChest];
    for (std::size_t j = 0; j < i; ++j) {
      if (std::find(solved[j].joints.begin(), solved[j].joints.end(), chest) !=
          solved[j].joints.end()) {
        return true;
      }
    }
    return false;
  }

  void SolveOne(Solved* s, bool hold_shared, std::vector<double>* frame) {
    const Constraint& c = *s->constraint;
    s->adjustments.clear();
    s->phi_deg.reset();
    s->beta_deg.reset();
    if (IsHand(c.effector)) {
      const ik::ArmSolver& solver = Arm(c.effector);
      ik::ArmGoal goal;
      goal.p_world_wrist = s->target;
      goal.world_R_wrist = c.orientation;
      goal.p_world_elbow = c.elbow;
      goal.swivel = options_.swivel;
      goal.hold_chest = hold_shared;
      ik::ArmResult r = solver.Solve(*frame, goal);
      *frame = std::move(r.frame);
      s->status = std::string(ik::StatusName(r.status));
      s->clamped = r.clamped;
      if (r.collar_moved) s->adjustments.push_back("collar");
      if (r.chest_moved) s->adjustments.push_back("chest");
      s->phi_deg = r.phi_deg;
      s->beta_deg = r.beta_deg;
      s->chest_moved = r.chest_moved;
      s->joints.assign(solver.chain().begin(), solver.chain().end());
      s->chain_length = r.arm_length;
    } else if (IsFoot(c.effector)) {
      const ik::LegSolver& solver = Leg(c.effector);
      ik::LegGoal goal;
      goal.p_world_ankle = s->target;
      goal.world_R_ankle = c.orientation;
      ik::LegResult r = solver.Solve(*frame, goal);
      *frame = std::move(r.frame);
      s->status = std::string(ik::StatusName(r.status));
      s->clamped = r.clamped;
      s->chest_moved = false;
      s->joints.assign(solver.chain().begin(), solver.chain().end());
      s->chain_length = r.leg_length;
    } else if (c.effector == Effector::kHead) {
      const ik::HeadSolver& solver = Head();
      ik::HeadGoal goal;
      goal.p_world_head = s->target;
      goal.world_R_head = c.orientation;
      ik::HeadResult r = solver.Solve(*frame, goal);
      *frame = std::move(r.frame);
      s->status = std::string(ik::StatusName(r.status));
      s->clamped = r.clamped;
      s->chest_moved = r.chest_moved;
      s->joints.assign(solver.chain().begin(), solver.chain().end());
      s->chain_length = r.chain_length;
    } else {
      MWARP_ASSERT(false, "root constraints are not solved per chain");
    }
  }

  void RecordSolve(const Solved& s) {
    report::ConstraintRecord& r = Record(*s.constraint);
    r.target = s.target;
    r.joint = skeleton_.joint(roles_[TargetRole(s.constraint->effector)]).name;
    r.status = s.status;
    r.adjustments = s.adjustments;
    r.clamped.clear();
    for (Role role : s.clamped) r.clamped.push_back(skeleton_.joint(roles_[role]).name);
    r.phi_deg = s.phi_deg;
    r.beta_deg = s.beta_deg;
    chain_length_[static_cast<std::size_t>(s.constraint->index)] = s.chain_length;
  }

  // 2b. The root-adjustment points: fitted per hips channel and added to the edited values.
  void WarpAdjustments() {
    for (const auto& [ch, pts] : adjust_points_) AddDisplacement(static_cast<std::size_t>(ch), pts);
  }

  // Fits one channel's points and adds the displacement to the edited values.
  void AddDisplacement(std::size_t c, std::span<const warp::WindowedPoint> points) {
    const warp::ChannelDisplacement d =
        warp::FitChannelDisplacement(points, clip_.num_frames, options_.fit);
    for (const warp::WindowGroup& g : d.groups) {
      for (std::int64_t f = g.first; f <= g.last; ++f) {
        const double delta = d.per_frame[static_cast<std::size_t>(f)];
        // Adding +0.0 would turn a -0.0 into +0.0: only real changes touch a value.
        if (delta != 0.0) result_.values[static_cast<std::size_t>(f) * nc_ + c] += delta;
      }
    }
    report::Report& rep = result_.report;
    rep.max_fit_levels = std::max(rep.max_fit_levels, d.max_levels);
    rep.max_fit_residual = std::max(rep.max_fit_residual, d.max_residual);
    rep.fit_tolerance_met = rep.fit_tolerance_met && d.tolerance_met;
  }

  // 3. Fits every channel's points and adds the displacement (root channels only in step 1).
  void WarpChannels(bool root_only) {
    const skeleton::Joint& root = skeleton_.joint(0);
    std::vector<bool> is_root_channel(nc_, false);
    for (int ch : root.position_channel) {
      if (ch >= 0) is_root_channel[static_cast<std::size_t>(ch)] = true;
    }
    for (std::size_t c = 0; c < nc_; ++c) {
      if (!points_[c].empty() && is_root_channel[c] == root_only) AddDisplacement(c, points_[c]);
    }
  }

  // 4. The report: FK of the edited values at every constrained frame, and per-frame changes.
  void Measure() {
    report::Report& rep = result_.report;
    skeleton::Pose pose;
    const roles::BodyMeasures body = roles::Measure(skeleton_, roles_, clip_.Frame(0));
    for (const Constraint& c : set_.constraints) {
      report::ConstraintRecord& r = Record(c);
      skeleton::ComputePose(skeleton_, Frame(result_.values, c.frame), &pose);
      const int joint = c.effector == Effector::kRoot ? 0 : roles_[TargetRole(c.effector)];
      r.achieved = pose.p_world[static_cast<std::size_t>(joint)];
      if (c.effector == Effector::kRoot) {
        r.achieved = skeleton_.LocalTranslation(0, Frame(result_.values, c.frame));
      }
      r.error = (r.achieved - r.target).norm();
      bool met = true;
      if (c.orientation) {
        r.orientation_error_deg = AngleBetweenDeg(
            c.orientation->toRotationMatrix(), pose.world_R_joint[static_cast<std::size_t>(joint)]);
        met = *r.orientation_error_deg <= kOrientationToleranceDeg;
      }
      double scale = chain_length_.count(c.index) ? chain_length_[c.index] : body.height;
      if (scale <= 0.0) scale = 1.0;
      met = met && r.error <= kPositionTolerance * scale;
      r.met = met;
      if (c.effector == Effector::kRoot) r.status = met ? "reached" : "unreachable";
      if (met) {
        ++rep.met;
      } else {
        ++rep.unreachable;
        result_.all_met = false;
      }
      rep.worst_error = std::max(rep.worst_error, r.error);
    }
    std::vector<bool> rotation(nc_, false);
    for (const skeleton::Joint& j : skeleton_.joints()) {
      for (const auto& [axis, ch] : j.rotation_channels) {
        (void)axis;
        rotation[static_cast<std::size_t>(ch)] = true;
      }
    }
    rep.frame_records.resize(static_cast<std::size_t>(clip_.num_frames));
    for (int f = 0; f < clip_.num_frames; ++f) {
      report::FrameRecord& fr = rep.frame_records[static_cast<std::size_t>(f)];
      fr.frame = f;
      const std::span<const double> before = Original(f);
      const std::span<double> after = Frame(result_.values, f);
      for (std::size_t c = 0; c < nc_; ++c) {
        if (std::bit_cast<std::uint64_t>(before[c]) == std::bit_cast<std::uint64_t>(after[c])) {
          continue;
        }
        ++fr.channels_changed;
        if (rotation[c]) {
          fr.max_angle_change_deg =
              std::max(fr.max_angle_change_deg, std::abs(after[c] - before[c]));
        }
      }
      fr.changed = fr.channels_changed > 0;
      if (fr.changed) {
        ++rep.frames_changed;
        fr.root_displacement =
            skeleton_.LocalTranslation(0, after) - skeleton_.LocalTranslation(0, before);
      }
    }
  }

  const bvh::Clip& clip_;
  const skeleton::Skeleton& skeleton_;
  const roles::RoleMap& roles_;
  const constraints::ConstraintSet& set_;
  const EditOptions& options_;
  std::size_t nc_;
  std::vector<std::vector<warp::WindowedPoint>> points_;  // per channel
  std::unique_ptr<ik::ArmSolver> arms_[2];
  std::unique_ptr<ik::LegSolver> legs_[2];
  std::unique_ptr<ik::HeadSolver> head_;
  std::map<int, std::vector<warp::WindowedPoint>> adjust_points_;  // hips channel -> points
  std::set<int> adjusted_frames_;                                  // frames whose root moved
  std::map<int, double> chain_length_;  // constraint index -> chain length at its frame
  EditResult result_;
};

}  // namespace

namespace {

// The solvers square lengths: a pose whose joints lie beyond 1e12 file units would overflow to
// Inf or NaN (a clip with 1e308 in an OFFSET or a position channel), so such a clip is refused
// before solving (a root move only adds, which rounds but cannot overflow). Constraint coordinates
// are bounded by 1e12 as well (constraints::Parse), so every solved pose stays within a few 1e12
// and its squares within the range of a double.
void CheckMagnitudes(const bvh::Clip& clip, const skeleton::Skeleton& skeleton,
                     const constraints::ConstraintSet& set) {
  constexpr double kMaxMagnitude = 1e12;
  skeleton::Pose pose;
  std::set<int> frames;
  for (const constraints::Constraint& c : set.constraints) {
    if (c.effector != constraints::Effector::kRoot) frames.insert(c.frame);  // solved frames
  }
  for (int m : frames) {
    skeleton::ComputePose(skeleton, clip.Frame(m), &pose);
    for (std::size_t j = 0; j < pose.p_world.size(); ++j) {
      if (!(pose.p_world[j].cwiseAbs().maxCoeff() <= kMaxMagnitude)) {
        throw InputError(clip.source, 0, 0,
                         "frame " + std::to_string(m) + ": joint '" +
                             skeleton.joint(static_cast<int>(j)).name +
                             "' lies farther than 1e12 units from the origin; mwarp cannot "
                             "solve a pose this large");
      }
    }
  }
}

}  // namespace

EditResult Edit(const bvh::Clip& clip, const skeleton::Skeleton& skeleton,
                const roles::RoleMap& roles, const constraints::ConstraintSet& set,
                const EditOptions& options) {
  CheckMagnitudes(clip, skeleton, set);
  return Pipeline(clip, skeleton, roles, set, options).Run();
}

}  // namespace mwarp::edit
