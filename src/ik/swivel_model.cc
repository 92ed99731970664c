#include "ik/swivel_model.h"

#include <algorithm>
#include <cmath>

#include "ik/arm.h"
#include "ik/swivel_model_coefficients.h"

namespace mwarp::ik {

namespace {

// The forearm's frame (columns: forearm direction, arm plane normal, their cross product) of an
// arm with unit axis a, unit elbow direction p (perpendicular to a) and the wrist at distance d
// from the shoulder (clamped to what the bones reach).
Mat3 ForearmFrame(const Vec3& a, const Vec3& p, double d, const SwivelModelArm& arm) {
  const double lu = arm.upper, ll = arm.lower;
  d = std::clamp(d, std::abs(lu - ll), lu + ll);
  // Law of cosines: the elbow at c along a and rw along p.
  const double c = d > 0.0 ? std::clamp((lu * lu + d * d - ll * ll) / (2.0 * d), -lu, lu) : 0.0;
  const double rw = std::sqrt(std::max(0.0, lu * lu - c * c));
  Mat3 f;
  f.col(0) = ((d - c) * a - rw * p) / ll;
  f.col(1) = p.cross(a);
  f.col(2) = f.col(0).cross(f.col(1));
  return f;
}

double HandChange(const SwivelModelPose& captured, const SwivelModelPose& now,
                  const SwivelModelArm& arm) {
  const Mat3 f0 = ForearmFrame(captured.axis, captured.pole, captured.reach, arm);
  const Mat3 f1 = ForearmFrame(now.axis, now.pole, now.reach, arm);
  // The captured hand axis in the forearm frame, carried to kKeep's forearm.
  const Vec3 v = f1 * (f0.transpose() * captured.hand_axis);
  const Vec3& a = now.axis;
  const Vec3 vp = v - v.dot(a) * a;
  const Vec3 hp = now.hand_axis - now.hand_axis.dot(a) * a;
  const double x = vp.dot(hp);
  const double y = a.dot(vp.cross(hp));
  const double amplitude2 = x * x + y * y;  // (|vp| |hp|)^2
  if (amplitude2 == 0.0) return 0.0;
  // Turning the elbow about a by t turns v with it; swivel.h's +phi turns about a by -mirror phi.
  const double t = std::atan2(y, x);
  const double at = std::abs(t);
  const double faded =
      at <= kModelHandTaper
          ? t
          : std::copysign(kModelHandTaper * (kPi - at) / (kPi - kModelHandTaper), t);
  return -now.basis.mirror * faded * amplitude2 / (amplitude2 + kModelHandFloor * kModelHandFloor);
}

}  // namespace

const SwivelModelCoefficients& BuiltInSwivelModel() {
  static constexpr SwivelModelCoefficients kBuiltIn{internal::kSwivelReachCoefficients};
  return kBuiltIn;
}

SwivelReachTerms SwivelReachTermsOf(const Vec3& axis, double reach, const SwivelBasis& basis,
                                    const SwivelModelArm& arm) {
  const Vec3 w = axis * (reach / (arm.upper + arm.lower));
  const Vec3 e3 = basis.mirror * basis.reference.cross(basis.up);
  const double p1 = w.dot(basis.reference), p2 = w.dot(basis.up), p3 = w.dot(e3);
  return {p1, p2, p3, p1 * p1, p1 * p2, p1 * p3, p2 * p2, p2 * p3, p3 * p3};
}

double ModelSwivelChange(const SwivelModelPose& captured, const SwivelModelPose& now,
                         bool hand_goal, const SwivelModelArm& arm,
                         const SwivelModelCoefficients& c) {
  if (hand_goal) return HandChange(captured, now, arm);
  const SwivelReachTerms t0 =
      SwivelReachTermsOf(captured.axis, captured.reach, captured.basis, arm);
  const SwivelReachTerms t1 = SwivelReachTermsOf(now.axis, now.reach, now.basis, arm);
  double change = 0.0;
  for (std::size_t i = 0; i < t0.size(); ++i) change += c.reach[i] * (t1[i] - t0[i]);
  return change;
}

double LearnedSwivelChange(const ArmSolver& solver, const ArmFrame& f, const ArmGoal& goal,
                           const Vec3& p_world_shoulder, const Mat3& world_R_chest,
                           const Mat3& world_R_hand, const Vec3& axis, const Vec3& keep_pole) {
  // Chain indices (arm.h ArmFrame): 0 chest, 1 collar, 2 shoulder, 3 elbow, 4 wrist.
  const SwivelModelArm arm{f.prev_p_joint[3].norm(), f.prev_p_joint[4].norm()};
  const Vec3& hand = solver.anatomy().hand_axis(solver.side());
  const Mat3& captured_collar = f.world_R_joint[1];
  const SwivelModelPose captured{captured_collar * f.collar_axis, captured_collar * f.collar_pole,
                                 (f.p_world_joint[4] - f.p_world_joint[2]).norm(),
                                 f.world_R_joint[4] * hand, solver.Basis(f.world_R_joint[0])};
  const SwivelModelPose now{axis, keep_pole, (goal.p_world_wrist - p_world_shoulder).norm(),
                            world_R_hand * hand, solver.Basis(world_R_chest)};
  return ModelSwivelChange(captured, now, goal.world_R_wrist.has_value(), arm);
}

}  // namespace mwarp::ik
