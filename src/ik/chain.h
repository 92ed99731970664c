// The contract every chain solver (arm.h, leg.h, head.h) keeps: a goal and a prepared frame in,
// one ChainResult out. A solve allocates nothing and copies no frame: it returns the new local
// rotations of the joints it changed (a correction to apply, as ozz's IKTwoBoneJob does), which
// the caller writes into its frame with ApplyRotations (nearest Euler branch to a reference).
//
// Conventions: world frame, file units, radians; rotations act on column vectors;
// parent_R_joint maps joint coordinates into its parent's.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string_view>

#include "core/types.h"
#include "figure/roles.h"
#include "skeleton/skeleton.h"

namespace mwarp::ik {

enum class SolveStatus {
  kReached,            // goal met, nothing but the chain itself moved
  kReachedWithCollar,  // arm: goal met after the collar adjustment
  kReachedWithChest,   // goal met after turning the chest (arm reach adjustment, or a head goal
                       // whose neck needed the chest to bend)
  kLimited,  // in reach, but a joint held at a limit leaves a position or (goal) orientation error
  kUnreachable,  // out of reach (even with collar and chest): best effort
  kDegenerate,   // the chain cannot be solved: a zero-length bone
};
// "reached", "reached_with_collar", "reached_with_chest", "limited", "unreachable", "degenerate".
std::string_view StatusName(SolveStatus s);

// "Goal met": position error <= kPositionTolerance x the chain's length (arm: upper + lower arm;
// leg: thigh + shank; head: chest -> neck + neck -> head) and, when the goal has an orientation,
// orientation error <= kOrientationToleranceDeg.
inline constexpr double kPositionTolerance = 1e-6;
inline constexpr double kOrientationToleranceDeg = 1e-4;

// One changed joint: its new local rotation.
struct JointRotation {
  int joint = -1;
  Mat3 parent_R_joint = Mat3::Identity();
};

// Small fixed-capacity lists (no allocation in a solve).
template <typename T, std::size_t N>
class FixedList {
 public:
  void clear() { size_ = 0; }
  void push_back(const T& v) { items_[size_++] = v; }  // capacity N is never exceeded by a solver
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T* begin() const { return items_.data(); }
  const T* end() const { return items_.data() + size_; }
  T* begin() { return items_.data(); }
  T* end() { return items_.data() + size_; }
  const T& operator[](std::size_t i) const { return items_[i]; }
  bool contains(const T& v) const {
    for (const T& x : *this) {
      if (x == v) return true;
    }
    return false;
  }

 private:
  std::array<T, N> items_{};
  std::size_t size_ = 0;
};

// What an end joint (hand, foot, head) keeps of its orientation when its goal asks none.
enum class FreeEnd {
  kParent,  // its orientation relative to its parent (the captured local rotation): the hand
            // rides on the forearm, the foot on the shank, the head on the neck, as people carry
            // them
  kWorld,   // its captured world orientation (the end turns against its chain's move)
};

// Warnings a solve can raise (the report lists them per constraint).
enum class SolveWarning {
  kElbowGoalOnAxis,  // the goal's elbow lies on the shoulder-wrist axis: swivel rule used
  kSoftReach,        // soft reach stopped the end joint short of the goal (soft_shortfall)
};
std::string_view WarningText(SolveWarning w);

struct ChainResult {
  SolveStatus status = SolveStatus::kDegenerate;
  Vec3 p_world_end = Vec3::Zero();        // achieved end joint (wrist, ankle, head), world
  double position_error = 0.0;            // |achieved - goal|, file units
  double orientation_error_deg = 0.0;     // achieved vs wanted end orientation, degrees
  double chain_length = 0.0;              // the length "goal met" is relative to, file units
  FixedList<JointRotation, 5> rotations;  // changed joints, chain order
  FixedList<figure::Role, 8> clamped;     // joints held at a limit, role order, no repeats
  FixedList<SolveWarning, 2> warnings;
  bool collar_moved = false;  // arm reach adjustment
  bool chest_moved = false;   // the chest joint is among `rotations`
  // Arm: the elbow swivel used and the achieved hand roll (swivel.h), degrees; whether phi came
  // from the goal's elbow position.
  double phi_deg = 0.0;
  double beta_deg = 0.0;
  bool elbow_from_goal = false;
  // Leg: achieved knee interior angle, degrees.
  double knee_interior_deg = 0.0;
  // Soft reach (arm and leg goals): how far short of the goal it stopped the end joint, file
  // units; 0 when off or not near full reach. "Goal met" is measured against the softened target.
  double soft_shortfall = 0.0;
};

// Writes the result's rotations into `frame`'s rotation channels (degrees), each on the Euler
// branch and 360-degree wrap nearest to `reference` (Skeleton::SetLocalRotation).
void ApplyRotations(const skeleton::Skeleton& s, const ChainResult& r,
                    std::span<const double> reference, std::span<double> frame);

}  // namespace mwarp::ik
