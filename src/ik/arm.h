// Analytic 12-DOF arm IK (chest 3, collar 2, shoulder 3, elbow 1, wrist 3), after section 4 of
// the paper, made to work on any BVH skeleton. No iteration, no numerical optimisation, except
// two bounded one-dimensional searches that keep the upper arm's twist within its limit.
//
// Geometry is done in world space on the pose of the frame being edited (bone vectors are
// measured from that pose, so joints between mapped roles, such as MakeHuman's shoulder01 or
// extra spine joints, stay as captured and simply ride along). The result holds the new local
// rotation of each joint the solve changed (chain.h); joints it does not change keep their
// channel values bit for bit.
//
// Steps (one solve), over an explicit ArmState:
//  1. Reach: R = |goal - shoulder|. If R > Lmax = LU + LL, or R < Rmin (the elbow would have to
//     close below its interior-angle limit), adjust: (a) swing the collar (2 DOF, no roll: the
//     least rotation of the clavicle) just far enough that the shoulder is at Lmax (Rmin) from the
//     goal, within the collar's cone; (b) if that is not enough, turn the chest about its joint:
//     in the plane (chest, shoulder, goal) intersect the circle around the chest through the
//     shoulder with the circle of radius Lmax (Rmin) around the goal, take the intersection
//     nearer the shoulder, and turn the chest by the least rotation carrying the shoulder there,
//     within the spine's limits. No intersection: `unreachable`, the arm points straight at the
//     goal from the nearest shoulder. As in the paper ("restart the whole process"), (a)-(b) are
//     repeated from the moved chest, at most eight times, until the goal is in reach.
//  2. Elbow interior angle from the law of cosines (two_bone.h). With `soft_reach` s > 0 a goal
//     within s x Lmax of full reach is approached smoothly instead (the wrist stops short of it
//     by at most 0.37 s Lmax), so the elbow never snaps straight.
//  3. Elbow on its circle (swivel.h). The goal's `elbow` position gives the swivel when it lies
//     off the shoulder-wrist axis. Else `swivel`:
//       kKeep     (default) the captured elbow's direction from the shoulder-wrist axis, carried
//                 to the new axis by the least rotation: defined for every arm (none of the
//                 references of a hanging arm vanish), continuous in the goal, and what the
//                 capture itself does best: README "Elbow swivel" compares the rules on the
//                 shared clips;
//       kRelative the same, then turned by TablePhi(beta_new) - TablePhi(beta_captured);
//       kTable    the paper's absolute Table 1: phi = TablePhi(beta_new);
//       kLearned  kKeep turned by swivel_model.h's change: with a hand orientation in the goal,
//                 the swivel that keeps the hand's captured direction in the forearm's frame;
//                 without one, a potential of the wrist's place learned from the shared clips.
//     A straight captured arm has no elbow direction: it takes the one the rig's own hinge
//     (anatomy.h) bends the straight arm to, and bends about that hinge (two_bone.h).
//  4. Shoulder: the unique rotation putting elbow and wrist in place; the elbow's 1-DOF bend is
//     applied about its hinge on top of the captured elbow rotation (two_bone.h), so the forearm's
//     captured twist survives. If the upper arm's twist (limits.h, humeral twist) leaves its
//     limit, the elbow swivels back towards the captured one by the least angle that brings it
//     within (bisection, 30 halvings): the wrist stays exact.
//  5. Wrist: the rotation that gives the hand the goal orientation exactly (captured world
//     orientation when the goal has none), within the forearm's twist limit (the hand turns back
//     about the forearm) and the wrist's cone around the forearm.
//  6. If the shoulder leaves its cone, turn the chest (within the spine's limits) by the rotation
//     that brings the cone back around the arm, and redo 2-5. If the chest cannot turn that far,
//     the humerus is held on the cone and the result is `unreachable` (best effort, errors
//     reported).
//
// Joint limits: limits.h, measured in the anatomical frames of anatomy.h; each is widened to
// include the captured value at the frame being solved, so an edit never makes a joint worse
// than the capture and solving the captured goal changes nothing. Every clamp is listed in
// ChainResult::clamped.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string_view>

#include "core/names.h"
#include "core/types.h"
#include "figure/anatomy.h"
#include "figure/figure.h"
#include "figure/limits.h"
#include "figure/roles.h"
#include "ik/chain.h"
#include "ik/swivel.h"

namespace mwarp::ik {

enum class SwivelMode {
  kKeep,      // the captured elbow carried by the least rotation (default)
  kRelative,  // kKeep turned by TablePhi(beta_new) - TablePhi(beta_captured)
  kTable,     // TablePhi(beta_new), the paper's absolute table
  kLearned,   // kKeep turned by the learned change (swivel_model.h)
};
// The names of the command line, manifests and reports, in help order.
inline constexpr NameTable<SwivelMode, 4> kSwivelModes = {{{SwivelMode::kKeep, "keep"},
                                                           {SwivelMode::kRelative, "relative"},
                                                           {SwivelMode::kTable, "table"},
                                                           {SwivelMode::kLearned, "learned"}}};
inline constexpr std::string_view SwivelModeName(SwivelMode m) { return NameOf(kSwivelModes, m); }

struct ArmGoal {
  // Wrist target. World frame, file units. No default.
  Vec3 p_world_wrist = Vec3::Zero();
  // Hand (wrist joint) world orientation world_R_wrist, unit quaternion. nullopt: `free_hand`
  // (a preference, not a goal: see ChainResult::status).
  std::optional<Quat> world_R_wrist;
  // Without world_R_wrist: the hand keeps its orientation relative to the forearm (kParent: the
  // wrist's captured local rotation, the default, measured in README "Free hands, feet and head")
  // or its captured world orientation (kWorld).
  FreeEnd free_hand = FreeEnd::kParent;
  // Elbow position to swivel towards (world, file units). nullopt: from `swivel`. On the
  // shoulder-wrist axis it cannot give a swivel: `swivel` is used and the result warns.
  std::optional<Vec3> p_world_elbow;
  SwivelMode swivel = SwivelMode::kKeep;
  // Keep the chest as it is in the frame (no reach adjustment, no step-6 turn): set when another
  // chain solved at the same frame has placed the chest and must stay met. Collar still adjusts.
  bool hold_chest = false;
  // Soft reach (step 2): share of the arm's length, in [0, 0.5]; 0 = off (keys exact).
  double soft_reach = 0.0;
};

// The captured chain at one frame (what Solve needs from FK). Index k: 0 chest, 1 collar,
// 2 shoulder, 3 elbow, 4 wrist.
struct ArmFrame {
  Mat3 world_R_chest_parent;  // world orientation of the chest's parent (identity: root)
  Mat3 world_R_hips;          // world orientation of the pelvis joint (spine limits)
  Mat3 parent_R_joint[5];     // captured local rotation of each chain joint
  Mat3 prev_R_parent[5];      // k >= 1: chain joint k-1 frame <- parent of joint k frame
  Vec3 prev_p_joint[5];       // k >= 1: joint k origin in chain joint k-1 frame
  Mat3 world_R_joint[5];      // captured world pose of the chain
  Vec3 p_world_joint[5];
  // The captured shoulder -> wrist axis (unit) and elbow direction from it (unit, perpendicular;
  // two_bone.h's CapturedPole), in the collar joint's frame.
  Vec3 collar_axis = Vec3::UnitX();
  Vec3 collar_pole = Vec3::UnitY();
  // Captured hand roll beta and swivel phi (swivel.h), radians; the limited angles of the spine
  // and this arm (limits.h).
  double beta = 0.0;
  double phi = 0.0;
  figure::LimitAngles angles;
  figure::JointLimits
      limits;  // the solver's limits widened by `angles` (WidenedLimits): the solve's
};

class ArmSolver {
 public:
  // Throws InputError("", 0, 0, msg) if a chain role is unmapped, the chain is not a descendant
  // chain chest > collar > shoulder > elbow > wrist, a chain joint lacks three distinct rotation
  // channels, or `limits` fails Validate(). `anatomy` must outlive the solver.
  ArmSolver(const figure::Figure& figure, figure::Side side);

  // FK of the chain at `frame` (values in the Clip layout).
  void Prepare(std::span<const double> frame, ArmFrame* out) const;
  // Solves one goal on a prepared frame. `out` is overwritten; nothing is allocated.
  void Solve(const ArmFrame& frame, const ArmGoal& goal, ChainResult* out) const;
  // Prepare + Solve.
  ChainResult Solve(std::span<const double> frame, const ArmGoal& goal) const;

  figure::Side side() const { return side_; }
  const figure::Anatomy& anatomy() const { return *anatomy_; }
  const figure::JointLimits& limits() const { return limits_; }
  // Chain joint indices: chest, collar, shoulder, elbow, wrist.
  const std::array<int, 5>& chain() const { return chain_; }
  // The swivel basis (swivel.h) for a chest with world orientation world_R_chest.
  SwivelBasis Basis(const Mat3& world_R_chest) const;
  // Hand roll beta (radians) of a hand with world orientation world_R_wrist, for a chest with
  // world orientation world_R_chest.
  double HandRollOf(const Mat3& world_R_wrist, const Mat3& world_R_chest) const;

 private:
  struct State;
  void Reach(const ArmFrame& f, const ArmGoal& goal, State* st) const;
  void PlaceElbow(const ArmFrame& f, const ArmGoal& goal, State* st) const;
  void OrientHand(const ArmFrame& f, const ArmGoal& goal, State* st) const;
  void HoldShoulderCone(const ArmFrame& f, const ArmGoal& goal, State* st) const;
  bool TurnChest(const ArmFrame& f, const ArmGoal& goal, const Mat3& world_q, State* st) const;
  void Finish(const ArmFrame& f, const ArmGoal& goal, State* st, ChainResult* out) const;

  const figure::Anatomy* anatomy_;
  figure::Side side_;
  double mirror_;  // +1 right, -1 left
  figure::JointLimits limits_;
  std::array<int, 5> chain_{};
  std::array<figure::Role, 5> chain_roles_{};
  Vec3 collar_axis_c_, shoulder_axis_c_;  // limit cone axes in the chest frame, this side
  Vec3 swivel_reference_c_;               // swivel.h's r in the chest frame, this side
};

}  // namespace mwarp::ik
