#include "edit/edit.h"

#include <fmt/format.h>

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

using constraints::Chain;
using constraints::Constraint;
using constraints::Effector;
using figure::Role;

// What the effector table (constraints.h) says of an effector.
Chain ChainOf(Effector e) { return constraints::Info(e).chain; }
bool IsHand(Effector e) { return ChainOf(e) == Chain::kArm; }
bool IsFoot(Effector e) { return ChainOf(e) == Chain::kLeg; }
figure::Side SideOf(Effector e) {
  return constraints::Info(e).side == 0 ? figure::Side::kLeft : figure::Side::kRight;
}

// The effector's joint role (wrist, ankle, head); callers handle root first.
Role TargetRole(Effector e) { return *constraints::EffectorRole(e); }

double AngleBetweenDeg(const Mat3& a, const Mat3& b) {
  const Mat3 r = a.transpose() * b;
  const double c = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  const Vec3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(skew.norm() / 2.0, c) * kRadToDeg;
}

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Per non-root constraint: its target and its last solve.
struct Solved {
  const Constraint* constraint = nullptr;
  Vec3 target = Vec3::Zero();
  ik::ChainResult result;
  double solved_error = 0.0;          // position error of the solve itself
  double solved_orientation = 0.0;    // orientation error of the solve itself, degrees
  bool hips_adjusted = false;         // layer 2 moved the hips at its frame
  std::vector<std::string> warnings;  // besides the solver's own
};

// One displacement track, fitted as one: a position channel, or a joint's rotation (the rotation
// vector of original^T x new, in the joint's own frame, three curves with the same points), at
// most one point per frame; and the frame runs its last fit wrote. In the joint's frame an elbow's
// or a knee's change is a bend about its hinge (the solvers bend on top of the captured rotation),
// a rotation about one axis, so the curves interpolate bends as bends.
struct Track {
  int joint = -1;           // rotation track: the joint; -1: a position channel
  std::size_t channel = 0;  // position track: the channel
  struct Point {
    Vec3 d = Vec3::Zero();  // rotation vector (radians), or the channel's change in d.x()
    int radius = 0;
  };
  std::map<std::int64_t, Point> points;
  std::vector<std::pair<std::int64_t, std::int64_t>> written;
};

// The frames an edit reads, each held twice: its original values (decoded from the clip's line on
// first use, so a lazily read clip is decoded only where the edit looks) and its current, edited
// values (the original until a layer writes). A frame never asked for is unchanged. Rows live in
// chunks that never move, so a span stays valid while others are added.
class FrameStore {
 public:
  explicit FrameStore(const bvh::Clip& clip)
      : clip_(clip),
        nc_(static_cast<std::size_t>(clip.num_channels)),
        slot_(static_cast<std::size_t>(clip.num_frames), -1) {}

  std::span<const double> Original(std::int64_t f) { return Row(Slot(f), 0); }
  std::span<double> Current(std::int64_t f) { return Row(Slot(f), 1); }
  // The frames held, ascending.
  std::vector<std::int64_t> Frames() const {
    std::vector<std::int64_t> out;
    out.reserve(count_);
    for (std::size_t f = 0; f < slot_.size(); ++f) {
      if (slot_[f] >= 0) out.push_back(static_cast<std::int64_t>(f));
    }
    return out;
  }

 private:
  static constexpr std::size_t kChunkRows = 256;

  std::size_t Slot(std::int64_t f) {
    MWARP_ASSERT(f >= 0 && static_cast<std::size_t>(f) < slot_.size(), "frame out of range");
    std::int64_t& s = slot_[static_cast<std::size_t>(f)];
    if (s < 0) {
      if (count_ % kChunkRows == 0) {
        chunks_.push_back(std::make_unique<double[]>(kChunkRows * 2 * nc_));
      }
      s = static_cast<std::int64_t>(count_++);
      const std::span<double> original = Row(static_cast<std::size_t>(s), 0);
      bvh::DecodeFrame(clip_, static_cast<int>(f), original);
      const std::span<double> current = Row(static_cast<std::size_t>(s), 1);
      std::copy(original.begin(), original.end(), current.begin());
    }
    return static_cast<std::size_t>(s);
  }
  std::span<double> Row(std::size_t slot, std::size_t which) {
    double* chunk = chunks_[slot / kChunkRows].get();
    return {chunk + ((slot % kChunkRows) * 2 + which) * nc_, nc_};
  }

  const bvh::Clip& clip_;
  std::size_t nc_;
  std::vector<std::int64_t> slot_;  // per frame: its row, or -1
  std::vector<std::unique_ptr<double[]>> chunks_;
  std::size_t count_ = 0;
};

// The rotation vector of a rotation (angle x unit axis, angle in [0, pi]).
Vec3 Log(const Mat3& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}
Mat3 Exp(const Vec3& v) {
  const double a = v.norm();
  return a > 0.0 ? Mat3(Eigen::AngleAxisd(a, v / a)) : Mat3::Identity();
}

class Pipeline {
 public:
  Pipeline(const figure::Figure& figure, const constraints::ConstraintSet& set,
           const EditOptions& options)
      : figure_(figure),
        clip_(figure.clip()),
        skeleton_(figure.skeleton()),
        roles_(figure.roles()),
        anatomy_(figure.anatomy()),
        limits_(figure.limits()),
        set_(set),
        options_(options),
        nc_(static_cast<std::size_t>(clip_.num_channels)),
        nf_(clip_.num_frames),
        store_(clip_) {}

  EditResult Run() {
    result_.report.constraint_records.resize(set_.constraints.size());
    solved_.resize(set_.constraints.size());
    WarpRoot();
    ResolveTargets();
    AdjustHips();
    SolveChains();
    SolveOnTop();
    HoldLimits();
    RoundToInput();
    Measure();
    Results();
    return std::move(result_);
  }

 private:
  std::span<double> Current(std::int64_t f) { return store_.Current(f); }
  std::span<const double> Original(std::int64_t f) { return store_.Original(f); }
  double& Value(std::int64_t f, std::size_t c) { return store_.Current(f)[c]; }

  // The frames some layer changed, ascending (those the store holds whose values differ).
  std::vector<std::int64_t> ChangedFrames() {
    std::vector<std::int64_t> out;
    for (const std::int64_t f : store_.Frames()) {
      const std::span<const double> a = Original(f);
      const std::span<double> b = Current(f);
      for (std::size_t c = 0; c < nc_; ++c) {
        if (!SameBits(a[c], b[c])) {
          out.push_back(f);
          break;
        }
      }
    }
    return out;
  }

  // The edited values: the changed frames' rows, and every frame's when asked for.
  void Results() {
    const std::vector<std::int64_t> changed = ChangedFrames();
    result_.changes.frames.reserve(changed.size());
    result_.changes.rows.reserve(changed.size() * nc_);
    result_.changes.original.reserve(changed.size() * nc_);
    if (!decimals_.empty()) result_.changes.decimals.reserve(changed.size());
    for (const std::int64_t f : changed) {
      result_.changes.frames.push_back(static_cast<int>(f));
      if (const auto d = decimals_.find(f); d != decimals_.end()) {
        result_.changes.decimals.push_back(d->second);
      } else if (!decimals_.empty()) {
        result_.changes.decimals.push_back(bvh::kShortest);
      }
      const std::span<double> row = Current(f);
      result_.changes.rows.insert(result_.changes.rows.end(), row.begin(), row.end());
      const std::span<const double> was = Original(f);
      result_.changes.original.insert(result_.changes.original.end(), was.begin(), was.end());
    }
    if (!options_.full_values) return;
    result_.values.resize(static_cast<std::size_t>(nf_) * nc_);
    for (std::int64_t f = 0; f < nf_; ++f) {
      bvh::DecodeFrame(
          clip_, static_cast<int>(f),
          std::span<double>(result_.values).subspan(static_cast<std::size_t>(f) * nc_, nc_));
    }
    for (std::size_t i = 0; i < changed.size(); ++i) {
      std::copy_n(result_.changes.rows.begin() + static_cast<std::ptrdiff_t>(i * nc_), nc_,
                  result_.values.begin() +
                      static_cast<std::ptrdiff_t>(static_cast<std::size_t>(changed[i]) * nc_));
    }
  }

  report::ConstraintRecord& Record(const Constraint& c) {
    report::ConstraintRecord& r =
        result_.report.constraint_records[static_cast<std::size_t>(c.index)];
    r.index = c.index;
    r.frame = c.frame;
    r.k = c.k;
    r.window_first = static_cast<int>(std::max<std::int64_t>(0, std::int64_t{c.frame} - c.k));
    r.window_last = static_cast<int>(std::min<std::int64_t>(nf_ - 1, std::int64_t{c.frame} + c.k));
    r.effector = std::string(constraints::EffectorName(c.effector));
    return r;
  }

  const ik::ArmSolver& Arm(figure::Side s) {
    auto& p = arms_[figure::SideIndex(s)];
    if (!p) p = std::make_unique<ik::ArmSolver>(figure_, s);
    return *p;
  }
  const ik::LegSolver& Leg(figure::Side s) {
    auto& p = legs_[figure::SideIndex(s)];
    if (!p) p = std::make_unique<ik::LegSolver>(figure_, s);
    return *p;
  }
  const ik::HeadSolver& Head() {
    if (!head_) head_ = std::make_unique<ik::HeadSolver>(figure_);
    return *head_;
  }
  std::vector<int> ChainJoints(const Constraint& c) {
    auto joints = [](const auto& chain) { return std::vector<int>(chain.begin(), chain.end()); };
    switch (ChainOf(c.effector)) {
      case Chain::kArm:
        return joints(Arm(SideOf(c.effector)).chain());
      case Chain::kLeg:
        return joints(Leg(SideOf(c.effector)).chain());
      case Chain::kHead:
        return joints(Head().chain());
      case Chain::kRoot:
        break;
    }
    MWARP_ASSERT(false, "root constraints have no chain");
    return {};
  }

  // Fits a track's points and writes base + displacement into values_ (base: the original, or
  // `base` for a position channel on top of another layer); frames the previous fit wrote and
  // this one does not go back to the base. A rotation track writes each frame's rotation
  // original x exp(d) in the joint's channel order, on the branch and wraps of the frame before
  // (moved as the capture moves), so its channels follow the capture's own continuity.
  void Fit(Track* t, const std::map<std::int64_t, double>* base = nullptr) {
    std::vector<std::size_t> channels;
    if (t->joint >= 0) {
      for (const auto& [axis, ch] : skeleton_.joint(t->joint).rotation_channels) {
        (void)axis;
        channels.push_back(static_cast<std::size_t>(ch));
      }
    } else {
      channels.push_back(t->channel);
    }
    auto base_at = [&](std::int64_t f, std::size_t c) {
      if (base) {
        if (const auto it = base->find(f); it != base->end()) return it->second;
      }
      return Original(f)[c];
    };
    for (const auto& [a, b] : t->written) {
      for (std::int64_t f = a; f <= b; ++f) {
        for (std::size_t c : channels) Value(f, c) = base_at(f, c);
      }
    }
    t->written.clear();
    if (t->points.empty()) return;
    const int components = t->joint >= 0 ? 3 : 1;
    std::vector<warp::ChannelDisplacement> d;
    for (int k = 0; k < components; ++k) {
      std::vector<warp::WindowedPoint> pts;
      pts.reserve(t->points.size());
      for (const auto& [f, p] : t->points) pts.push_back({f, p.d[k], p.radius});
      d.push_back(warp::FitChannelDisplacement(pts, nf_, options_.fit));
      report::Report& rep = result_.report;
      rep.max_fit_levels = std::max(rep.max_fit_levels, d.back().max_levels);
      rep.max_fit_residual = std::max(rep.max_fit_residual, d.back().max_residual);
      rep.fit_tolerance_met = rep.fit_tolerance_met && d.back().tolerance_met;
    }
    for (const warp::WindowGroup& g : d[0].groups) {
      t->written.emplace_back(g.first, g.last);
      for (std::int64_t f = g.first; f <= g.last; ++f) {
        const std::size_t i = static_cast<std::size_t>(f);
        if (t->joint < 0) {
          const double delta = d[0].per_frame[i];
          // Adding +0.0 would turn a -0.0 into +0.0: only real changes touch a value.
          Value(f, t->channel) =
              delta != 0.0 ? base_at(f, t->channel) + delta : base_at(f, t->channel);
          continue;
        }
        const Vec3 v(d[0].per_frame[i], d[1].per_frame[i], d[2].per_frame[i]);
        if (v.isZero(0.0)) continue;  // the original values, bit for bit
        const std::span<const double> orig = Original(f);
        std::vector<double>& ref = reference_;
        ref.assign(orig.begin(), orig.end());
        if (f > g.first) {
          const std::span<const double> prev_orig = Original(f - 1);
          for (std::size_t c : channels) ref[c] = Value(f - 1, c) + (orig[c] - prev_orig[c]);
        }
        skeleton_.SetLocalRotation(t->joint, skeleton_.LocalRotation(t->joint, orig) * Exp(v), ref,
                                   Current(f));
      }
    }
  }

  // The displacement point that gives joint j the rotation it has in `frame` (rotation tracks).
  Track::Point RotationPoint(int j, std::span<const double> frame, std::int64_t f, int radius) {
    const Mat3 now = skeleton_.LocalRotation(j, frame);
    const Mat3 orig = skeleton_.LocalRotation(j, Original(f));
    return {Log(orig.transpose() * now), radius};
  }

  Track& Chain(int joint) {
    Track& t = chains_[joint];
    t.joint = joint;
    return t;
  }

  // Layer 1. Root constraints: displacement points on the root's position channels.
  void WarpRoot() {
    const skeleton::Joint& root = skeleton_.joint(0);
    std::map<int, Track> layers;
    for (const Constraint& c : set_.constraints) {
      if (ChainOf(c.effector) != Chain::kRoot) continue;
      const Vec3 p0 = skeleton_.LocalTranslation(0, Original(c.frame));
      const Vec3 delta = c.is_offset ? c.target : Vec3(c.target - p0);
      for (int a = 0; a < 3; ++a) {
        const int ch = root.position_channel[static_cast<std::size_t>(a)];
        if (ch < 0) continue;
        layers[ch].channel = static_cast<std::size_t>(ch);
        layers[ch].points[c.frame] = {Vec3(delta[a], 0, 0), c.k};
      }
      report::ConstraintRecord& r = Record(c);
      r.target = p0 + delta;
      r.joint = root.name;
    }
    for (auto& [ch, layer] : layers) Fit(&layer);
  }

  // Targets of every other constraint, on the root-moved motion (offsets relative to it).
  void ResolveTargets() {
    skeleton::Pose pose;
    int posed = -1;
    for (const Constraint& c : set_.constraints) {
      if (ChainOf(c.effector) == Chain::kRoot) continue;
      Solved& s = solved_[static_cast<std::size_t>(c.index)];
      s.constraint = &c;
      if (posed != c.frame) {
        skeleton::ComputePose(skeleton_, Current(c.frame), &pose);
        posed = c.frame;
      }
      const Vec3 p = pose.p_world[static_cast<std::size_t>(roles_[TargetRole(c.effector)])];
      s.target = c.is_offset ? Vec3(p + c.target) : c.target;
      if (c.relative_to) {
        const int ref = c.relative_to->role ? roles_[*c.relative_to->role] : 0;
        s.target = pose.p_world[static_cast<std::size_t>(ref)] + c.target;
      }
      by_frame_[c.frame].push_back(&s);
    }
  }

  int HipsJoint() const { return anatomy_.hips_joint(); }

  // The widest radius a point at frame m may have so that its window stays inside the union of
  // the windows of `constraints` (the frames those constraints may change anyway). A joint that
  // only some keys of a chain move (the collar and chest reaching, the hips bringing a foot into
  // reach) then fades in and out over the chain's whole span, as one smooth displacement, instead
  // of within the few frames of the keys that needed it.
  int SpanRadius(int m, int k, const std::vector<const Constraint*>& constraints) const {
    std::vector<std::pair<std::int64_t, std::int64_t>> w;
    for (const Constraint* c : constraints) {
      w.emplace_back(std::max<std::int64_t>(0, c->frame - c->k),
                     std::min<std::int64_t>(nf_ - 1, std::int64_t{c->frame} + c->k));
    }
    std::sort(w.begin(), w.end());
    std::int64_t first = -1, last = -2;
    for (const auto& [a, b] : w) {
      if (a > last + 1) {
        if (first <= m && m <= last) break;
        first = a;
        last = b;
      } else {
        last = std::max(last, b);
      }
    }
    if (!(first <= m && m <= last)) return k;
    return std::max<int>(k, static_cast<int>(std::min(m - first, last - m)));
  }

  // The constraints on effectors for which `on(effector)` holds, file order.
  template <class On>
  std::vector<const Constraint*> ConstraintsOn(On on) const {
    std::vector<const Constraint*> out;
    for (const Constraint& c : set_.constraints) {
      if (on(c.effector)) out.push_back(&c);
    }
    return out;
  }

  std::vector<int> HipsPositionChannels() const {
    std::vector<int> out;
    for (int ch : skeleton_.joint(HipsJoint()).position_channel) {
      if (ch >= 0) out.push_back(ch);
    }
    return out;
  }

  // The least hips move that brings every foot goal of frame m into reach, applied to `frame`.
  bool AdjustFrame(int m, std::span<double> frame) {
    std::vector<ik::LegReach> reach;
    ik::LegFrame lf;
    for (const Solved* s : by_frame_[m]) {
      if (!IsFoot(s->constraint->effector)) continue;
      const ik::LegSolver& leg = Leg(SideOf(s->constraint->effector));
      leg.Prepare(frame, &lf);
      ik::LegReach r;
      leg.Reach(lf, &r.p_world_hip, &r.d_min, &r.d_max);
      r.p_world_goal = s->target;
      reach.push_back(r);
    }
    if (reach.empty()) return false;
    skeleton::Pose pose;
    skeleton::ComputePose(skeleton_, frame, &pose);
    const int hips = HipsJoint();
    const ik::RootAdjustment adj =
        ik::SolveRootAdjustment(reach, pose.p_world[static_cast<std::size_t>(hips)]);
    if (!adj.needed) return false;
    const std::vector<double> reference(frame.begin(), frame.end());
    return ik::ApplyRootAdjustment(skeleton_, hips, adj, reference, frame);
  }

  // Layer 2. Hips adjustments where foot goals are out of reach: one smooth displacement.
  void AdjustHips() {
    const int hips = HipsJoint();
    const std::vector<int> channels = HipsPositionChannels();
    // The position channels after layer 1, at the frames it may have changed (the others are
    // the original's).
    std::map<int, std::map<std::int64_t, double>> base;
    std::map<int, Track> moves;
    const std::vector<std::int64_t> held = store_.Frames();
    for (int ch : channels) {
      std::map<std::int64_t, double>& col = base[ch];
      for (const std::int64_t f : held) col[f] = Value(f, static_cast<std::size_t>(ch));
      moves[ch].channel = static_cast<std::size_t>(ch);
    }
    auto base_at = [&](int ch, std::int64_t f) {
      const auto it = base[ch].find(f);
      return it != base[ch].end() ? it->second : Original(f)[static_cast<std::size_t>(ch)];
    };
    Track turn;  // the hips' rotation (layer 1 turns nothing: its base is the original)
    turn.joint = skeleton_.joint(hips).euler_order ? hips : -1;
    const std::vector<const Constraint*> foot_keys = ConstraintsOn(IsFoot);
    bool any = false;
    for (int round = 0; round < 4; ++round) {
      bool added = false;
      for (const auto& [m, list] : by_frame_) {
        int k = 0;
        bool feet = false;
        for (const Solved* s : list) {
          k = std::max(k, s->constraint->k);
          feet = feet || IsFoot(s->constraint->effector);
        }
        if (!feet) continue;
        std::vector<double> frame(Current(m).begin(), Current(m).end());
        if (!AdjustFrame(m, frame)) continue;
        k = SpanRadius(m, k, foot_keys);
        for (int ch : channels) {
          const std::size_t c = static_cast<std::size_t>(ch);
          moves[ch].points[m] = {Vec3(frame[c] - base_at(ch, m), 0, 0), k};
        }
        if (turn.joint >= 0) turn.points[m] = RotationPoint(hips, frame, m, k);
        for (Solved* s : by_frame_[m]) s->hips_adjusted = true;
        added = any = true;
      }
      if (!added) break;
      for (int ch : channels) Fit(&moves[ch], &base[ch]);
      if (turn.joint >= 0) Fit(&turn);
    }
    hips_windows_.clear();
    if (any && !moves.empty()) hips_windows_ = moves.begin()->second.written;
    if (any && hips_windows_.empty()) hips_windows_ = turn.written;
  }

  // Runs the solver the effector table names for the constraint.
  void SolveOne(Solved* s, bool hold_chest, std::span<const double> ref, std::span<double> frame) {
    const Constraint& c = *s->constraint;
    switch (ChainOf(c.effector)) {
      case Chain::kArm: {
        ik::ArmGoal goal;
        goal.p_world_wrist = s->target;
        goal.world_R_wrist = c.orientation;
        goal.p_world_elbow = c.elbow;
        goal.swivel = options_.swivel;
        goal.hold_chest = hold_chest;
        goal.soft_reach = options_.soft_reach;
        s->result = Arm(SideOf(c.effector)).Solve(frame, goal);
        break;
      }
      case Chain::kLeg: {
        ik::LegGoal goal;
        goal.p_world_ankle = s->target;
        goal.world_R_ankle = c.orientation;
        goal.soft_reach = options_.soft_reach;
        s->result = Leg(SideOf(c.effector)).Solve(frame, goal);
        break;
      }
      case Chain::kHead: {
        ik::HeadGoal goal;
        goal.p_world_head = s->target;
        goal.world_R_head = c.orientation;
        s->result = Head().Solve(frame, goal);
        break;
      }
      case Chain::kRoot:
        MWARP_ASSERT(false, "root constraints are not solved per chain");
    }
    ik::ApplyRotations(skeleton_, s->result, ref, frame);
    s->solved_error = s->result.position_error;
    s->solved_orientation = s->result.orientation_error_deg;
  }

  // Solves every chain at frame m on the current values and records the points of the joints the
  // solves changed. `on_top`: layer 4 (see the header); returns the channels whose points changed.
  std::set<int> SolveFrame(int m, bool on_top) {
    std::vector<Solved*>& list = by_frame_[m];
    std::vector<double> frame(Current(m).begin(), Current(m).end());
    std::vector<int> joints;
    bool has_head = false;
    for (Solved* s : list) {
      for (int j : ChainJoints(*s->constraint)) joints.push_back(j);
      has_head = has_head || ChainOf(s->constraint->effector) == Chain::kHead;
    }
    // Solves write into the frame on the branch of its current values; the points below take only
    // the rotations.
    const std::vector<double> ref = frame;
    const int chest = roles_[Role::kChest];
    // Layer 4 holds the chest for hands unless a chain of this frame moved it in layer 3.
    const bool chest_owned = owned_[m].contains(chest);
    const bool hold = has_head || (on_top && !chest_owned);
    for (std::size_t i = 0; i < list.size(); ++i) {
      // With a head goal at this frame the head chain owns the chest (its 3-DOF root); hands
      // keep the chest as the head leaves it and adjust with the collar only.
      SolveOne(list[i], hold, ref, frame);
      // A later chain that moved the chest shared with earlier hands: solve those again with the
      // chest held (every goal of the frame holds together).
      if (i > 0 && list[i]->result.chest_moved) {
        for (std::size_t j = 0; j < i; ++j) {
          if (IsHand(list[j]->constraint->effector)) SolveOne(list[j], true, ref, frame);
        }
      }
    }
    // The joints changed at m, each with the largest k of the constraints that changed it.
    std::map<int, int> radius;
    for (const Solved* s : list) {
      const Constraint& c = *s->constraint;
      const std::vector<const Constraint*> same =
          ConstraintsOn([&](Effector e) { return e == c.effector; });
      for (const ik::JointRotation& r : s->result.rotations) {
        // The arm's reach adjustment (collar, chest) spans the hand's keys (SpanRadius).
        const bool adjustment = IsHand(c.effector) &&
                                (r.joint == chest || r.joint == Arm(SideOf(c.effector)).chain()[1]);
        int& k = radius[r.joint];
        k = std::max(k, adjustment ? SpanRadius(m, c.k, same) : c.k);
      }
    }
    if (on_top) {
      // Pin the frame's other chain joints where other keys' curves put them: the solves stand
      // on them. A pin has radius 0: it holds its frame inside the curve's existing window and
      // widens it nowhere (a wider pin would carry the change onto the next key, and so on).
      for (int j : joints) {
        if (radius.contains(j)) continue;
        bool moved = false;
        for (const auto& [axis, ch] : skeleton_.joint(j).rotation_channels) {
          (void)axis;
          moved = moved || !SameBits(frame[static_cast<std::size_t>(ch)],
                                     Original(m)[static_cast<std::size_t>(ch)]);
        }
        if (moved) radius.emplace(j, 0);
      }
    } else {
      owned_[m].clear();
      for (const auto& [j, k] : radius) owned_[m].insert(j);
    }
    std::set<int> changed;
    for (const auto& [j, k] : radius) {
      Chain(j).points[m] = RotationPoint(j, frame, m, k);
      changed.insert(j);
    }
    return changed;
  }

  // Layer 3.
  void SolveChains() {
    std::set<int> joints;
    for (const auto& [m, list] : by_frame_) {
      const std::set<int> j = SolveFrame(m, /*on_top=*/false);
      joints.insert(j.begin(), j.end());
    }
    for (int j : joints) Fit(&Chain(j));
  }

  // Whether FK of the current values meets constraint s as well as its own solve did.
  bool HoldsAsSolved(const Solved& s, const skeleton::Pose& pose) {
    const Constraint& c = *s.constraint;
    const auto j = static_cast<std::size_t>(roles_[TargetRole(c.effector)]);
    const double scale = std::max(s.result.chain_length, 1e-300);
    const double slack = kPositionTolerance * scale;
    const double error = (pose.p_world[j] - s.target).norm();
    if (error > s.solved_error + slack) return false;
    if (c.orientation) {
      const double o = AngleBetweenDeg(c.orientation->toRotationMatrix(), pose.world_R_joint[j]);
      if (o > s.solved_orientation + kOrientationToleranceDeg) return false;
    }
    return true;
  }

  // Layer 4.
  void SolveOnTop() {
    skeleton::Pose pose;
    for (int round = 0; round < 3; ++round) {
      std::set<int> joints;
      for (const auto& [m, list] : by_frame_) {
        skeleton::ComputePose(skeleton_, Current(m), &pose);
        bool holds = true;
        for (const Solved* s : list) holds = holds && HoldsAsSolved(*s, pose);
        if (holds) continue;
        const std::set<int> j = SolveFrame(m, /*on_top=*/true);
        joints.insert(j.begin(), j.end());
      }
      if (joints.empty()) break;
      for (int j : joints) Fit(&Chain(j));
    }
  }

  // Layer 5.
  void HoldLimits() {
    const std::vector<std::int64_t> frames = ChangedFrames();
    if (frames.empty()) return;
    // The channel -> joint map, for the limit groups a frame's changed channels can move.
    std::vector<int> joint_of(nc_, -1);
    for (int j = 0; j < skeleton_.size(); ++j) {
      const skeleton::Joint& jt = skeleton_.joint(j);
      for (int c : jt.position_channel) {
        if (c >= 0) joint_of[static_cast<std::size_t>(c)] = j;
      }
      for (const auto& rc : jt.rotation_channels) joint_of[static_cast<std::size_t>(rc[1])] = j;
    }
    auto moved_groups = [&](std::int64_t f) {
      unsigned groups = 0;
      const std::span<const double> a = Original(f);
      const std::span<double> b = Current(f);
      for (std::size_t c = 0; c < nc_; ++c) {
        if (joint_of[c] >= 0 && !SameBits(a[c], b[c])) {
          groups |= anatomy_.GroupsMovedBy(joint_of[c]);
        }
      }
      return groups;
    };
    const figure::JointLimits& limits = limits_;
    const double tol = kLimitToleranceDeg * kDegToRad;
    skeleton::Pose pose;
    // The original frame's angles, measured for the groups asked for so far.
    struct Measured {
      unsigned groups = 0;
      figure::LimitAngles angles;
    };
    std::map<std::int64_t, Measured> original;
    std::map<unsigned, std::vector<int>> joints_measured;  // per group mask
    auto fk = [&](std::span<const double> frame, unsigned groups) {
      auto it = joints_measured.find(groups);
      if (it == joints_measured.end()) {
        it = joints_measured.emplace(groups, anatomy_.JointsMeasured(groups)).first;
      }
      skeleton::ComputePose(skeleton_, frame, it->second, &pose);
    };
    auto original_angles = [&](std::int64_t f, unsigned groups) -> const figure::LimitAngles& {
      Measured& m = original[f];
      if (const unsigned missing = groups & ~m.groups; missing != 0) {
        fk(Original(f), missing);
        const figure::LimitAngles a = anatomy_.Measure(pose, limits, missing);
        if (a.spine.present) m.angles.spine = a.spine;
        if (a.head.present) m.angles.head = a.head;
        for (int s = 0; s < 2; ++s) {
          if (a.arm[s].present) m.angles.arm[s] = a.arm[s];
          if (a.leg[s].present) m.angles.leg[s] = a.leg[s];
        }
        m.groups |= missing;
      }
      return m.angles;
    };
    auto violations = [&](std::int64_t f) {
      const unsigned groups = moved_groups(f);
      if (groups == 0) return std::vector<figure::LimitViolation>{};
      const figure::LimitAngles& o = original_angles(f, groups);
      fk(Current(f), groups);
      return figure::CheckLimits(limits, o, anatomy_.Measure(pose, limits, groups), tol);
    };
    // Writes a correction of frame f's pose into `frame` (nearest branch to its current values).
    auto hold = [&](std::int64_t f, const figure::LimitViolation& v, std::span<double> frame) {
      const figure::JointLimits widened =
          figure::WidenedLimits(limits, original_angles(f, figure::Anatomy::kAllGroups), v.side);
      skeleton::ComputePose(skeleton_, frame, &pose);
      const figure::Anatomy::Correction c = anatomy_.HoldLimit(widened, v.angle, v.side, pose);
      if (c.joint < 0 || !skeleton_.joint(c.joint).euler_order) return -1;
      const int parent = skeleton_.joint(c.joint).parent;
      const Mat3 parent_R = parent == kNoParent
                                ? Mat3::Identity()
                                : pose.world_R_joint[static_cast<std::size_t>(parent)];
      const std::vector<double> ref(frame.begin(), frame.end());
      skeleton_.SetLocalRotation(c.joint, parent_R.transpose() * c.world_R_joint, ref, frame);
      return c.joint;
    };
    auto note = [&](std::int64_t f, const figure::LimitViolation& v) {
      std::string what = std::string(v.angle);
      corrected_[f].insert(what + (v.side < 0 ? "" : (v.side == 0 ? " left" : " right")));
    };
    for (int round = 0; round < 4; ++round) {
      // The worst frame of each run of frames breaking one limit.
      struct Worst {
        std::int64_t frame = -1;
        std::int64_t last = -2;
        figure::LimitViolation v;
      };
      std::map<std::pair<std::string_view, int>, Worst> runs;
      std::vector<std::pair<std::int64_t, figure::LimitViolation>> picks;
      for (std::int64_t f : frames) {
        for (const figure::LimitViolation& v : violations(f)) {
          note(f, v);
          Worst& w = runs[{v.angle, v.side}];
          if (w.last != f - 1 && w.frame >= 0) picks.emplace_back(w.frame, w.v);
          if (w.last != f - 1 || v.excess > w.v.excess) {
            w.frame = f;
            w.v = v;
          }
          w.last = f;
        }
      }
      for (const auto& [key, w] : runs) picks.emplace_back(w.frame, w.v);
      if (picks.empty()) return;
      std::set<int> joints;
      for (const auto& [f, v] : picks) {
        std::vector<double> frame(Current(f).begin(), Current(f).end());
        const int joint = hold(f, v, frame);
        if (joint < 0) continue;
        Chain(joint).points[f] = RotationPoint(joint, frame, f, 0);
        joints.insert(joint);
      }
      for (int j : joints) Fit(&Chain(j));
    }
    // What four rounds of curves left: held frame by frame.
    for (std::int64_t f : frames) {
      for (int pass = 0; pass < 3; ++pass) {
        const std::vector<figure::LimitViolation> v = violations(f);
        if (v.empty()) break;
        for (const figure::LimitViolation& x : v) {
          note(f, x);
          hold(f, x, Current(f));
        }
      }
    }
  }

  // Where constraint c's effector is in `frame` (FK) against its target and tolerances.
  struct Evaluation {
    Vec3 achieved = Vec3::Zero();
    Vec3 target = Vec3::Zero();
    double error = 0.0;
    std::optional<double> orientation_error_deg;
    double position_tolerance = 0.0;
    bool met = false;
  };
  Evaluation Evaluate(const Constraint& c, std::span<const double> frame, skeleton::Pose* pose,
                      const figure::BodyMeasures& body) {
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

  // The written numbers (EditOptions::numbers). kInput: every changed value of a frame is rounded
  // to the decimals of its line (bvh::LineDecimals), so the report measures what the file will
  // hold; a constrained frame where that rounding would make a met constraint unmet takes one
  // more decimal at a time (up to 17, then shortest, the exact value). The decimals are kept for
  // the writer (decimals_).
  void RoundToInput() {
    if (options_.numbers != NumberFormat::kInput) return;
    std::map<std::int64_t, std::vector<const Constraint*>> keys;
    for (const Constraint& c : set_.constraints) keys[c.frame].push_back(&c);
    skeleton::Pose pose;
    const figure::BodyMeasures& body = figure_.measures();
    std::vector<double> exact(nc_);
    for (const std::int64_t f : ChangedFrames()) {
      int d = bvh::LineDecimals(clip_, static_cast<int>(f));
      const std::span<double> now = Current(f);
      const std::span<const double> was = Original(f);
      std::copy(now.begin(), now.end(), exact.begin());
      const auto it = keys.find(f);
      std::vector<bool> met;  // the frame's constraints, met by the exact values
      if (it != keys.end()) {
        for (const Constraint* c : it->second) met.push_back(Evaluate(*c, exact, &pose, body).met);
      }
      for (; d != bvh::kShortest; d = d < 17 ? d + 1 : bvh::kShortest) {
        for (std::size_t c = 0; c < nc_; ++c) {
          now[c] = SameBits(exact[c], was[c]) ? was[c] : bvh::RoundToDecimals(exact[c], d);
        }
        bool kept = true;
        for (std::size_t i = 0; kept && i < met.size(); ++i) {
          kept = !met[i] || Evaluate(*it->second[i], now, &pose, body).met;
        }
        if (kept) break;
      }
      if (d == bvh::kShortest) std::copy(exact.begin(), exact.end(), now.begin());
      decimals_[f] = d;
    }
  }

  // The report: FK of the edited values at every constrained frame, warnings, per-frame changes.
  void Measure() {
    report::Report& rep = result_.report;
    skeleton::Pose pose;
    const figure::BodyMeasures& body = figure_.measures();
    for (const Constraint& c : set_.constraints) {
      report::ConstraintRecord& r = Record(c);
      const Evaluation e = Evaluate(c, Current(c.frame), &pose, body);
      r.achieved = e.achieved;
      r.target = e.target;
      r.error = e.error;
      r.orientation_error_deg = e.orientation_error_deg;
      r.position_tolerance = e.position_tolerance;
      r.met = e.met;
      if (ChainOf(c.effector) == Chain::kRoot) {
        r.status = e.met ? "reached" : "unreachable";
      } else {
        const Solved& s = solved_[static_cast<std::size_t>(c.index)];
        const ik::ChainResult& res = s.result;
        r.joint = skeleton_.joint(roles_[TargetRole(c.effector)]).name;
        r.status = std::string(ik::StatusName(res.status));
        r.adjustments.clear();
        if (res.collar_moved) r.adjustments.push_back("collar");
        if (res.chest_moved) r.adjustments.push_back("chest");
        if (s.hips_adjusted && IsFoot(c.effector)) r.adjustments.push_back("root");
        r.clamped.clear();
        for (Role role : res.clamped) r.clamped.push_back(skeleton_.joint(roles_[role]).name);
        if (IsHand(c.effector)) {
          r.phi_deg = res.phi_deg;
          r.beta_deg = res.beta_deg;
        }
        for (ik::SolveWarning w : res.warnings) {
          r.warnings.push_back(
              w == ik::SolveWarning::kSoftReach
                  ? fmt::format("soft reach: the joint stops {:.6g} short of the target",
                                res.soft_shortfall)
                  : std::string(ik::WarningText(w)));
        }
        r.warnings.insert(r.warnings.end(), s.warnings.begin(), s.warnings.end());
      }
      if (e.met) {
        ++rep.met;
      } else {
        ++(r.status == "unreachable" || r.status == "degenerate" ? rep.unreachable : rep.limited);
        result_.all_met = false;
      }
      rep.worst_error = std::max(rep.worst_error, r.error);
    }
    WarnMovedFeet();
    WarnLimitCorrections();
    std::vector<bool> rotation(nc_, false);
    for (const skeleton::Joint& j : skeleton_.joints()) {
      for (const auto& [axis, ch] : j.rotation_channels) {
        (void)axis;
        rotation[static_cast<std::size_t>(ch)] = true;
      }
    }
    // Frames the store does not hold are unchanged, without a limit correction: their records
    // are the default ones.
    if (options_.frame_records) {
      rep.frame_records.resize(static_cast<std::size_t>(nf_));
      for (std::int64_t f = 0; f < nf_; ++f) {
        rep.frame_records[static_cast<std::size_t>(f)].frame = static_cast<int>(f);
      }
    }
    for (const std::int64_t f : store_.Frames()) {
      report::FrameRecord fr;
      fr.frame = static_cast<int>(f);
      const std::span<const double> before = Original(f);
      const std::span<double> after = Current(f);
      for (std::size_t c = 0; c < nc_; ++c) {
        if (SameBits(before[c], after[c])) continue;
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
      if (auto it = corrected_.find(f); it != corrected_.end()) {
        fr.limit_corrections.assign(it->second.begin(), it->second.end());
        ++rep.frames_limit_corrected;
      }
      if (options_.frame_records) rep.frame_records[static_cast<std::size_t>(f)] = std::move(fr);
    }
  }

  // A foot goal that moved the hips moves every foot the frame does not hold: say so when an
  // unconstrained foot moves by more than 1e-3 of its leg.
  void WarnMovedFeet() {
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
          if (!s.constraint || !s.hips_adjusted || s.constraint->frame < a ||
              s.constraint->frame > b || !IsFoot(s.constraint->effector)) {
            continue;
          }
          Record(*s.constraint)
              .warnings.push_back(fmt::format(
                  "the hips move to reach it, and the unconstrained {} moves by up to {:.6g} "
                  "(frames {}..{}); constrain it to keep it planted",
                  constraints::EffectorName(foot), worst, first, last));
        }
      }
    }
  }

  void WarnLimitCorrections() {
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
          "joint limits held at {} frame{} of its window ({}..{}; frames[].limit_corrections)",
          count, count == 1 ? "" : "s", first, last));
    }
  }

  const figure::Figure& figure_;
  const bvh::Clip& clip_;
  const skeleton::Skeleton& skeleton_;
  const figure::RoleMap& roles_;
  const figure::Anatomy& anatomy_;
  const figure::JointLimits& limits_;
  const constraints::ConstraintSet& set_;
  const EditOptions& options_;
  std::size_t nc_;
  std::int64_t nf_;
  FrameStore store_;
  std::unique_ptr<ik::ArmSolver> arms_[2];
  std::unique_ptr<ik::LegSolver> legs_[2];
  std::unique_ptr<ik::HeadSolver> head_;
  std::vector<Solved> solved_;                    // by constraint index (root ones stay empty)
  std::map<int, std::vector<Solved*>> by_frame_;  // non-root constraints per frame, file order
  std::map<int, Track> chains_;                   // layers 3-5: rotation tracks per joint
  std::map<int, std::set<int>> owned_;            // frame -> joints its own solves changed
  std::vector<double> reference_;                 // Fit's scratch frame
  std::vector<std::pair<std::int64_t, std::int64_t>> hips_windows_;
  std::map<std::int64_t, std::set<std::string>> corrected_;  // frame -> limits held
  std::map<std::int64_t, int> decimals_;  // frame -> how its changed numbers are written
  EditResult result_;
};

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
    if (ChainOf(c.effector) != Chain::kRoot) frames.insert(c.frame);  // solved frames
  }
  std::vector<double> values(static_cast<std::size_t>(clip.num_channels));
  for (int m : frames) {
    bvh::DecodeFrame(clip, m, values);
    skeleton::ComputePose(skeleton, values, &pose);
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

// The set with every relative orientation (constraints.h RelativeOrientation) made absolute on
// the captured pose of its frame: R x captured (world), or the rotation taken in the joint's
// parent's coordinates (parent). Root moves translate the body only, so the captured orientation
// is the one the goal is relative to. Holds become the captured position (absolute).
constraints::ConstraintSet ResolveRelative(const bvh::Clip& clip,
                                           const skeleton::Skeleton& skeleton,
                                           const figure::RoleMap& roles,
                                           const constraints::ConstraintSet& set) {
  constraints::ConstraintSet out = set;
  skeleton::Pose pose;
  std::vector<double> values(static_cast<std::size_t>(clip.num_channels));
  int posed = -1;
  for (Constraint& c : out.constraints) {
    if (!c.relative && !c.hold) continue;
    if (posed != c.frame) {
      bvh::DecodeFrame(clip, c.frame, values);
      skeleton::ComputePose(skeleton, values, &pose);
      posed = c.frame;
    }
    const int j = roles[TargetRole(c.effector)];
    const Mat3& captured = pose.world_R_joint[static_cast<std::size_t>(j)];
    if (c.hold) {  // where it is in world space: the captured position
      c.hold = false;
      c.is_offset = false;
      c.target = pose.p_world[static_cast<std::size_t>(j)];
      if (!c.relative) continue;
    }
    Mat3 turn = Exp(c.relative->rotation);
    const int parent = skeleton.joint(j).parent;
    if (c.relative->parent_frame && parent >= 0) {
      const Mat3& world_R_parent = pose.world_R_joint[static_cast<std::size_t>(parent)];
      turn = world_R_parent * turn * world_R_parent.transpose();
    }
    c.orientation = Quat(turn * captured).normalized();
    c.relative.reset();
  }
  return out;
}

}  // namespace

EditResult Edit(const figure::Figure& figure, const constraints::ConstraintSet& set,
                const EditOptions& options) {
  const bvh::Clip& clip = figure.clip();
  const skeleton::Skeleton& skeleton = figure.skeleton();
  CheckMagnitudes(clip, skeleton, set);
  // A copy of the set only when some orientation is relative or some goal a hold (a file may
  // hold 500 k constraints).
  const bool relative =
      std::any_of(set.constraints.begin(), set.constraints.end(),
                  [](const Constraint& c) { return c.relative.has_value() || c.hold; });
  const constraints::ConstraintSet resolved =
      relative ? ResolveRelative(clip, skeleton, figure.roles(), set)
               : constraints::ConstraintSet{};
  try {
    return Pipeline(figure, relative ? resolved : set, options).Run();
  } catch (const InputError& e) {
    // A chain the rig cannot be solved on (ik's constructors): the clip is the file at fault.
    if (!e.file().empty()) throw;
    throw InputError(clip.source, e.line(), e.column(), e.message());
  }
}

}  // namespace mwarp::edit
