// Analytic 7-DOF head IK (chest 3, neck 1, head 3), after the paper's section 4.8, with the
// conventions of arm.h (world-space geometry, limits widened by the captured values, untouched
// joints bit for bit, the result a list of new local rotations, chain.h).
//
// Steps. C chest, N neck (anatomy.h's neck joint), H head, H* the goal:
//  1. N on the circle of the known lengths |CN|, |NH| around the C -> H* axis (law of cosines; the
//     neck's bend limit sets the shortest |CH*|). Its direction from the axis: the captured
//     neck's, carried from the captured C -> H axis to C -> H* by the least rotation (defined for
//     every pose, continuous in the goal), turned towards the paper's plane through the head's
//     end E, H* and C by a weight that grows with the head's move (0 when the head keeps its
//     place, 1 from a quarter of the chain's length on) and with how well that plane is defined
//     (the sine of the angle between H -> E and C -> H*, 0.1 .. 0.4). A head that turns in place
//     leaves chest and neck alone.
//  2. Chest: the paper turns only its two bending axes: the least rotation carrying the captured
//     C -> N onto the new C -> N, which does not twist about that bone, held within the spine's
//     limits (limits.h). The result lists the chest (ChainResult::chest_moved) whenever it moved.
//  3. Neck: the least rotation carrying N -> H onto N -> H*.
//  4. Head: the goal's world orientation (else the captured one: the gaze survives a move), held
//     within its swing and twist relative to the chest.
#pragma once

#include <array>
#include <optional>
#include <span>

#include "core/types.h"
#include "figure/anatomy.h"
#include "figure/figure.h"
#include "figure/limits.h"
#include "ik/chain.h"

namespace mwarp::ik {

struct HeadGoal {
  // Head joint target. World frame, file units. No default.
  Vec3 p_world_head = Vec3::Zero();
  // Head world orientation world_R_head, unit quaternion. nullopt: `free_head`.
  std::optional<Quat> world_R_head;
  // Without world_R_head: the head keeps its captured world orientation (kWorld, the default: the
  // gaze survives) or its orientation relative to the neck (kParent).
  FreeEnd free_head = FreeEnd::kWorld;
};

// The captured head chain at one frame. Index k: 0 chest, 1 neck, 2 head.
struct HeadFrame {
  Mat3 world_R_chest_parent;
  Mat3 world_R_hips;  // world orientation of the pelvis joint (spine limits)
  Mat3 parent_R_joint[3];
  Mat3 prev_R_parent[3];
  Vec3 prev_p_joint[3];
  Mat3 world_R_joint[3];
  Vec3 p_world_joint[3];
  // The captured neck's angle from the (E, H, C) plane about the C -> H axis (0 when the neck lies
  // in the plane on the head end's side), radians: step 1's plane keeps the captured offset.
  double plane_angle = 0.0;
  figure::LimitAngles angles;  // spine and head, captured
  figure::JointLimits
      limits;  // the solver's limits widened by `angles` (WidenedLimits): the solve's
};

class HeadSolver {
 public:
  // Throws InputError as LegSolver for chest, neck, head.
  explicit HeadSolver(const figure::Figure& figure);

  void Prepare(std::span<const double> frame, HeadFrame* out) const;
  void Solve(const HeadFrame& frame, const HeadGoal& goal, ChainResult* out) const;
  ChainResult Solve(std::span<const double> frame, const HeadGoal& goal) const;

  const figure::Anatomy& anatomy() const { return *anatomy_; }
  const figure::JointLimits& limits() const { return limits_; }
  // Chest, neck (anatomy.h's neck joint), head.
  const std::array<int, 3>& chain() const { return chain_; }

 private:
  const figure::Anatomy* anatomy_;
  figure::JointLimits limits_;
  std::array<int, 3> chain_{};
};

}  // namespace mwarp::ik
