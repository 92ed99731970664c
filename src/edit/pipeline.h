// Internal to src/edit: the editing pipeline's shared state (the frames it reads and writes, the
// displacement tracks and their fits, the chain solvers, the per-constraint solve records), for
// the files of its layers (edit.h lists the layers):
//   edit.cc      Edit(): the constraints checked and made absolute, the layers run in order
//   pipeline.cc  what every layer uses: fits, solvers, records, spans, the result's values
//   root.cc      layer 1 (root moves) and the other constraints' targets on the moved root
//   hips.cc      layer 2 (hips moves for foot goals out of reach)
//   reach.cc     layer 2's body reach (hips moves for hand and head goals, the feet kept)
//   chains.cc    layers 3-4 (chain solves per frame, and again on top of other keys' curves)
//   limits.cc    layer 5 (limits on every frame)
//   numbers.cc   layer 6 (changed values rounded to their line's decimals)
//   measure.cc   the report: FK of the edited values, warnings, frame records
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "core/error.h"
#include "core/types.h"
#include "edit/edit.h"
#include "figure/anatomy.h"
#include "figure/figure.h"
#include "figure/limits.h"
#include "figure/roles.h"
#include "ik/ik.h"
#include "report/report.h"
#include "skeleton/skeleton.h"
#include "warp/warp.h"

namespace mwarp::edit::internal {

// What the effector table (constraints.h) says of an effector.
inline constraints::Chain ChainOf(constraints::Effector e) { return constraints::Info(e).chain; }
inline bool IsHand(constraints::Effector e) { return ChainOf(e) == constraints::Chain::kArm; }
inline bool IsFoot(constraints::Effector e) { return ChainOf(e) == constraints::Chain::kLeg; }
inline figure::Side SideOf(constraints::Effector e) {
  return constraints::Info(e).side == 0 ? figure::Side::kLeft : figure::Side::kRight;
}

// The effector's joint role (wrist, ankle, head); callers handle root first.
inline figure::Role TargetRole(constraints::Effector e) { return *constraints::EffectorRole(e); }

// The angle between two rotations, degrees in [0, 180].
inline double AngleBetweenDeg(const Mat3& a, const Mat3& b) {
  const Mat3 r = a.transpose() * b;
  const double c = std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0);
  const Vec3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(skew.norm() / 2.0, c) * kRadToDeg;
}

// Whether two values are the same double, bit for bit (-0.0 differs from +0.0): "unchanged".
inline bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// The rotation vector of a rotation (angle x unit axis, angle in [0, pi]), and back.
inline Vec3 Log(const Mat3& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}
inline Mat3 Exp(const Vec3& v) {
  const double a = v.norm();
  return a > 0.0 ? Mat3(Eigen::AngleAxisd(a, v / a)) : Mat3::Identity();
}

// Per non-root constraint: its target and its last solve.
struct Solved {
  const constraints::Constraint* constraint = nullptr;
  Vec3 target = Vec3::Zero();
  ik::ChainResult result;
  double solved_error = 0.0;          // position error of the solve itself
  double solved_orientation = 0.0;    // orientation error of the solve itself, degrees
  bool hips_adjusted = false;         // layer 2 moved the hips at its frame
  bool body_reach = false;            // layer 2 moved the hips for it, the legs kept the feet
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

// Layer 2's tracks (hips.cc): one per position channel of the hips, added to the channel's
// values after layer 1 (`base`: at the frames the store held then; elsewhere the original's),
// and the hips' rotation (joint -1 when the hips have no rotation channels).
struct HipsTracks {
  std::vector<int> channels;
  std::map<int, std::map<std::int64_t, double>> base;
  std::map<int, Track> moves;
  Track turn;
};

// Layer 5 (limits.cc): a frame and the limit it breaks; and the frames' limit measurements.
using LimitPick = std::pair<std::int64_t, figure::LimitViolation>;
class LimitCheck;

// One edit of one clip: the layers of edit.h, in order, on a FrameStore; each layer's file
// defines its member functions (the file list above).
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

  // edit.cc: the layers in order, then the result.
  EditResult Run();

 private:
  // Where constraint c's effector is in a frame (FK) against its target and tolerances.
  struct Evaluation {
    Vec3 achieved = Vec3::Zero();
    Vec3 target = Vec3::Zero();
    double error = 0.0;
    std::optional<double> orientation_error_deg;
    double position_tolerance = 0.0;
    bool met = false;
  };

  // --- pipeline.cc: what every layer uses.
  std::span<double> Current(std::int64_t f) { return store_.Current(f); }
  std::span<const double> Original(std::int64_t f) { return store_.Original(f); }
  double& Value(std::int64_t f, std::size_t c) { return store_.Current(f)[c]; }
  std::vector<std::int64_t> ChangedFrames();
  void Results();
  report::ConstraintRecord& Record(const constraints::Constraint& c);
  // The chain solvers, each built on first use.
  const ik::ArmSolver& Arm(figure::Side s);
  const ik::LegSolver& Leg(figure::Side s);
  const ik::HeadSolver& Head();
  std::vector<int> ChainJoints(const constraints::Constraint& c);
  int HipsJoint() const { return anatomy_.hips_joint(); }
  void Fit(Track* t, const std::map<std::int64_t, double>* base = nullptr);
  std::vector<std::size_t> TrackChannels(const Track& t) const;
  double BaseAt(const std::map<std::int64_t, double>* base, std::int64_t f, std::size_t c);
  std::vector<warp::ChannelDisplacement> FitComponents(const Track& t);
  void WriteRotation(int joint, const std::vector<std::size_t>& channels, const Vec3& v,
                     std::int64_t f, bool follows);
  Track::Point RotationPoint(int j, std::span<const double> frame, std::int64_t f, int radius);
  // Joint j's rotation track (layers 3-5).
  Track& RotationTrack(int joint);
  int SpanRadius(int m, int k,
                 const std::vector<const constraints::Constraint*>& constraints) const;
  // The constraints on effectors for which `on(effector)` holds, file order.
  template <class On>
  std::vector<const constraints::Constraint*> ConstraintsOn(On on) const {
    std::vector<const constraints::Constraint*> out;
    for (const constraints::Constraint& c : set_.constraints) {
      if (on(c.effector)) out.push_back(&c);
    }
    return out;
  }

  // --- root.cc: layer 1, and the targets of the other constraints on its motion.
  void WarpRoot();
  void ResolveTargets();

  // --- hips.cc: layer 2.
  void AdjustHips();
  HipsTracks StartHipsTracks();
  bool AddHipsPoints(int m, const std::vector<Solved*>& list,
                     const std::vector<const constraints::Constraint*>& foot_keys, bool first_round,
                     HipsTracks* hips);
  std::vector<int> HipsPositionChannels() const;
  bool AdjustFrame(int m, std::span<double> frame);

  // --- reach.cc: layer 2's body reach (before AdjustHips, which applies its moves).
  void ReachWithBody();
  bool FindBodyMove(int m, const std::vector<Solved*>& goals, ik::RootAdjustment* move);
  // An ankle the legs keep, and the hip-to-ankle distances its leg can hold it at.
  struct KeptAnkle {
    Vec3 p = Vec3::Zero();
    double lo = 0.0, hi = 0.0;
  };
  double ReachShortfall(const std::vector<Solved*>& goals, std::span<const int> roots,
                        std::span<const KeptAnkle> ankles, std::span<const double> base,
                        const ik::RootAdjustment& move, std::vector<double>* scratch);
  void KeepFeet();
  bool FootPlanted(std::size_t side, std::int64_t f);

  // --- chains.cc: layers 3 (SolveChains) and 4 (SolveOnTop).
  void SolveChains();
  void SolveOnTop();
  bool HoldsAsSolved(const Solved& s, const skeleton::Pose& pose);
  std::set<int> SolveFrame(int m, bool on_top);
  std::vector<int> SolveFrameChains(int m, bool on_top, std::span<double> frame);
  ik::ChainResult TrySolve(const Solved& s, bool hold_chest, std::span<const double> frame,
                           const Vec3& target);
  void SolveOne(Solved* s, bool hold_chest, std::span<const double> ref, std::span<double> frame);
  std::map<int, int> ChangedJointRadii(int m);
  void PinChainJoints(int m, const std::vector<int>& joints, std::span<const double> frame,
                      std::map<int, int>* radius);

  // --- limits.cc: layer 5.
  void HoldLimits();
  std::vector<LimitPick> WorstOfRuns(const std::vector<std::int64_t>& frames, LimitCheck* check);
  void HoldAtPoints(const std::vector<LimitPick>& picks, LimitCheck* check);
  void NoteLimitHeld(std::int64_t f, const figure::LimitViolation& v);

  // --- numbers.cc: layer 6.
  void RoundToInput();

  // --- measure.cc: the report (and Evaluate, which numbers.cc shares).
  Evaluation Evaluate(const constraints::Constraint& c, std::span<const double> frame,
                      skeleton::Pose* pose, const figure::BodyMeasures& body);
  void Measure();
  void MeasureConstraint(const constraints::Constraint& c, skeleton::Pose* pose,
                         const figure::BodyMeasures& body);
  void RecordSolve(const Solved& s, report::ConstraintRecord* r);
  void RecordFrames(const std::vector<std::int64_t>& held);
  void WarnSpeeds(const std::vector<std::int64_t>& held);
  void WarnMovedFeet();
  void WarnLimitCorrections();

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
  // Layer 2's body reach: frame -> the hips' move for its hand and head goals (applied in the
  // first round of AdjustHips), and the foot holds that keep the feet where they were (in
  // by_frame_, not in the report: the constraints they serve carry "legs" in adjustments).
  struct BodyMove {
    ik::RootAdjustment move;
    int k = 0;  // the largest k of the frame's constraints: the move's radius
  };
  std::map<int, BodyMove> body_moves_;
  std::map<int, std::array<Vec3, 2>> kept_ankles_;  // frame -> left, right ankle after layer 1
  std::vector<std::uint8_t> planted_[2];            // per frame: the capture's foot contacts
  std::deque<constraints::Constraint> kept_feet_;
  std::deque<Solved> kept_solved_;
  std::map<std::int64_t, std::set<std::string>> corrected_;  // frame -> limits held
  std::map<std::int64_t, int> decimals_;  // frame -> how its changed numbers are written
  EditResult result_;
};

}  // namespace mwarp::edit::internal
