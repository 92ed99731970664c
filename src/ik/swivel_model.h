// The elbow swivel of SwivelMode::kLearned (arm.h step 3): how far the elbow swivels from where
// kKeep puts it (the captured elbow carried to the new shoulder-wrist axis by the least
// rotation), predicted from the arm's move and the goal's hand orientation. Pure math; radians,
// file units, world frame unless stated; no allocation.
//
// Two terms, one per kind of goal:
//  - Hand (the goal gives the hand an orientation): the elbow turns about the shoulder-wrist axis
//    so that the hand's long axis keeps the direction it had, as captured, in the forearm's frame
//    (forearm direction, the arm plane's normal, their cross product): with the wrist placed and
//    the hand turned as asked, the wrist joint keeps its captured bend. Let v be the captured
//    hand axis carried into the forearm frame of the kKeep elbow and h the goal's hand axis; the
//    turn theta about the axis that brings v's component perpendicular to the axis onto h's is
//    closed-form. It is used in full up to kModelHandTaper and fades linearly back to zero at a
//    half turn (where turning either way is the same), and it is weighted by A^2 / (A^2 +
//    kModelHandFloor^2), A = |v_perp| |h_perp| (<= 1): a hand in line with the shoulder-wrist axis
//    says nothing about the swivel. Both keep the change continuous in the goal.
//  - Reach (no hand orientation): a learned potential g(p) of the wrist's place p = (wrist -
//    shoulder) / (upper + lower arm) in the chest's model coordinates (below), change =
//    g(p_goal) - g(p_captured); g is quadratic, its 9 coefficients fitted (ridge, robust weights)
//    on the training subjects of bench/quality/capture_samples.h by bench/quality/swivel_train,
//    which writes them into swivel_model_coefficients.h and prints held-out figures (README
//    "Swivel model").
// Either way the change is 0 when the goal is the captured wrist and hand, so kLearned solves the
// captured goal exactly as kKeep does (the captured pose), and a small goal change gives a small
// swivel change.
//
// Chest model coordinates of one arm (SwivelBasis): e1 = r (forward-lateral), e2 = up, e3 =
// mirror * (r x up), so that the left arm reads as the mirror image of the right one and one set
// of coefficients serves both.
#pragma once

#include <array>

#include "core/types.h"
#include "ik/swivel.h"

namespace mwarp::ik {

class ArmSolver;
struct ArmFrame;
struct ArmGoal;

// Hand term constants (header comment): full turn up to 150 degrees; weight floor 0.1. Picked in
// an exploration over all shared clips, where neither mattered much (median elbow error at 1 s
// within 7.53-7.67 % of the arm for tapers of 120-170 degrees and floors of 0-0.2).
inline constexpr double kModelHandTaper = 150.0 * kDegToRad;
inline constexpr double kModelHandFloor = 0.1;

// The reach potential's terms: p1, p2, p3, p1^2, p1 p2, p1 p3, p2^2, p2 p3, p3^2.
inline constexpr int kSwivelReachTerms = 9;
using SwivelReachTerms = std::array<double, kSwivelReachTerms>;
struct SwivelModelCoefficients {
  SwivelReachTerms reach{};  // radians per term
};
// The fitted coefficients (swivel_model_coefficients.h).
const SwivelModelCoefficients& BuiltInSwivelModel();

// One arm pose as the model reads it.
struct SwivelModelPose {
  Vec3 axis = Vec3::UnitX();       // unit, shoulder -> wrist
  Vec3 pole = Vec3::UnitY();       // unit, perpendicular to axis: the elbow's direction from it
  double reach = 0.0;              // |wrist - shoulder|, file units, >= 0
  Vec3 hand_axis = Vec3::UnitX();  // unit, the hand's long axis (anatomy.h)
  SwivelBasis basis;               // the chest's at this pose
};

// Bone lengths, file units, > 0.
struct SwivelModelArm {
  double upper = 1.0;
  double lower = 1.0;
};

// The reach potential's terms of a wrist at `reach` along unit `axis` from the shoulder.
SwivelReachTerms SwivelReachTermsOf(const Vec3& axis, double reach, const SwivelBasis& basis,
                                    const SwivelModelArm& arm);

// The swivel change (radians, swivel.h's sense: added to phi) from kKeep's elbow for the arm
// moving from `captured` to `now` (now.pole = kKeep's elbow direction on now.axis). `hand_goal`:
// the goal gives the hand an orientation (now.hand_axis is the goal's); else the reach term.
double ModelSwivelChange(const SwivelModelPose& captured, const SwivelModelPose& now,
                         bool hand_goal, const SwivelModelArm& arm,
                         const SwivelModelCoefficients& c = BuiltInSwivelModel());

// arm.h step 3 with SwivelMode::kLearned: ModelSwivelChange for `goal` solved on prepared frame
// `f`, the captured arm being `f`'s and the new one the shoulder at p_world_shoulder on a chest
// with world orientation world_R_chest, the hand at world orientation world_R_hand (the goal's,
// or the captured one), unit shoulder -> wrist `axis` and kKeep's elbow direction keep_pole. The
// reach is |goal wrist - shoulder| (soft reach, arm.h step 2, is not applied: it moves the wrist
// by at most 0.37 s of the arm, and the forearm frame clamps to what the bones reach).
double LearnedSwivelChange(const ArmSolver& solver, const ArmFrame& f, const ArmGoal& goal,
                           const Vec3& p_world_shoulder, const Mat3& world_R_chest,
                           const Mat3& world_R_hand, const Vec3& axis, const Vec3& keep_pole);

}  // namespace mwarp::ik
