#include "figure/anatomy.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <initializer_list>
#include <vector>

#include "core/rotation.h"

namespace mwarp::figure {

using figure::Role;
using rotation::AngleBetween;
using rotation::AnyPerpendicular;
using rotation::CarryByLeastRotation;
using rotation::kTiny;
using rotation::NormalizedOr;
using rotation::SignedAngleAbout;

namespace {

// The orthonormal anatomical axes of a chest or pelvis from a unit `up` and a rough "right"
// direction (made perpendicular to up; any perpendicular if that leaves nothing):
// forward = up x right, and up re-derived as right x forward.
inline void AnatomicalAxes(const Vec3& up, Vec3 right_dir, Vec3* right, Vec3* forward,
                           Vec3* up_out) {
  right_dir -= right_dir.dot(up) * up;
  *right = NormalizedOr(right_dir, AnyPerpendicular(up));
  *forward = up.cross(*right).normalized();
  *up_out = right->cross(*forward);
}

// A limit direction given in right-limb coordinates (x lateral, y up, z forward; x negated by
// `mirror` = -1 for the left side) in the frame of the anatomical axes. Unit.
inline Vec3 AnatomicalDirection(const Vec3& c, double mirror, const Vec3& right, const Vec3& up,
                                const Vec3& forward) {
  return (mirror * c.x() * right + c.y() * up + c.z() * forward).normalized();
}

// Offset of the bone beyond `joint` at the reference frame, in the joint's frame: its first child
// joint with a non-zero offset (toe, head top), else its End Site; zero if it has neither.
inline Vec3 EndBoneOffset(const skeleton::Skeleton& s, int joint,
                          std::span<const double> reference) {
  const skeleton::Joint& jt = s.joint(joint);
  Vec3 end = Vec3::Zero();
  for (int c : jt.children) {
    end = s.LocalTranslation(c, reference);
    if (end.norm() > kTiny) break;
  }
  if (end.norm() < kTiny && jt.has_end_site) end = jt.end_site_offset;
  return end;
}

// Unit component of v perpendicular to unit u, `fallback` when v is (almost) along u.
Vec3 PerpendicularOr(const Vec3& v, const Vec3& u, const Vec3& fallback) {
  return NormalizedOr(v - v.dot(u) * u, fallback, 1e-9 * std::max(1.0, v.norm()));
}

// The rest pose's joint positions, by joint index or role (Diff: zero when either is unmapped).
struct RestPose {
  const std::vector<Vec3>& p;
  const figure::RoleMap& roles;
  Vec3 At(int j) const { return p[static_cast<std::size_t>(j)]; }
  int Joint(Role r) const { return roles[r]; }
  Vec3 Diff(int to, int from) const {
    return to >= 0 && from >= 0 ? Vec3(At(to) - At(from)) : Vec3::Zero();
  }
};

// One side's limb joints (-1 where a role is unmapped).
struct LimbJoints {
  int shoulder, elbow, wrist, hip, knee, ankle;
};
LimbJoints LimbJointsOf(const figure::RoleMap& roles, Side side) {
  const bool right = side == Side::kRight;
  return {roles[right ? Role::kRightShoulder : Role::kLeftShoulder],
          roles[right ? Role::kRightElbow : Role::kLeftElbow],
          roles[right ? Role::kRightWrist : Role::kLeftWrist],
          roles[right ? Role::kRightHip : Role::kLeftHip],
          roles[right ? Role::kRightKnee : Role::kLeftKnee],
          roles[right ? Role::kRightAnkle : Role::kLeftAnkle]};
}

// The neutral pose's world positions and orientations, by joint index.
struct NeutralPose {
  const skeleton::Pose& np;
  Vec3 P(int j) const { return np.p_world[static_cast<std::size_t>(j)]; }
  Mat3 R(int j) const { return np.world_R_joint[static_cast<std::size_t>(j)]; }
};

// One side's hand axis (elbow -> wrist, else shoulder -> elbow, else the chest's right) and side
// axis, and foot axis (ankle -> its end, else the pelvis's forward), at rest.
void HandAndFootAxes(const skeleton::Skeleton& s, const RestPose& rest,
                     std::span<const double> reference_frame, const LimbJoints& l,
                     const Vec3& chest_right, const Vec3& chest_forward, const Vec3& chest_up,
                     const Vec3& pelvis_forward, Vec3* hand_axis, Vec3* hand_side,
                     Vec3* foot_axis) {
  *hand_axis = NormalizedOr(rest.Diff(l.wrist, l.elbow),
                            NormalizedOr(rest.Diff(l.elbow, l.shoulder), chest_right, 0.0), 0.0);
  *hand_side = PerpendicularOr(chest_forward, *hand_axis,
                               PerpendicularOr(chest_up, *hand_axis, AnyPerpendicular(*hand_axis)));
  *foot_axis = l.ankle >= 0
                   ? NormalizedOr(EndBoneOffset(s, l.ankle, reference_frame), pelvis_forward)
                   : pelvis_forward;
}

// The neck hinge's interior angle (chest -> neck -> head) in the neutral pose; pi when a joint
// is unmapped or the angle is not positive.
double NeckRestInterior(const NeutralPose& n, int chest, int neck, int head) {
  if (chest < 0 || head < 0 || neck < 0) return kPi;
  const double interior = AngleBetween(n.P(chest) - n.P(neck), n.P(head) - n.P(neck));
  return interior > 0.0 ? interior : kPi;
}

// The chest's anatomical axes at rest: up towards the neck (else the head), right from the left
// shoulder to the right one (else from the chest to the right shoulder, the left shoulder to the
// chest, the left hip to the right one).
void ChestAxes(const RestPose& rest, int chest, Vec3* right_out, Vec3* forward_out, Vec3* up_out) {
  Vec3 up = Vec3::Zero();
  for (Role r : {Role::kNeck, Role::kHead}) {
    if (up.norm() < kTiny) up = rest.Diff(rest.Joint(r), chest);
  }
  up = NormalizedOr(up, Vec3::UnitY());
  Vec3 right = rest.Diff(rest.Joint(Role::kRightShoulder), rest.Joint(Role::kLeftShoulder));
  if (right.norm() < kTiny) right = rest.Diff(rest.Joint(Role::kRightShoulder), chest);
  if (right.norm() < kTiny) right = rest.Diff(chest, rest.Joint(Role::kLeftShoulder));
  if (right.norm() < kTiny) {
    right = rest.Diff(rest.Joint(Role::kRightHip), rest.Joint(Role::kLeftHip));
  }
  AnatomicalAxes(up, right, right_out, forward_out, up_out);
}

// The pelvis joint: the hips role when it is above the legs, else the legs' nearest ancestor that
// is (the root when none is).
int PelvisJoint(const skeleton::Skeleton& s, const figure::RoleMap& roles) {
  const int lh = roles[Role::kLeftHip];
  const int rh = roles[Role::kRightHip];
  auto above_legs = [&](int j) {
    return j >= 0 && (lh < 0 || (j != lh && skeleton::IsAncestor(s, j, lh))) &&
           (rh < 0 || (j != rh && skeleton::IsAncestor(s, j, rh)));
  };
  if (above_legs(roles[Role::kHips])) return roles[Role::kHips];
  for (int j = lh >= 0 ? s.joint(lh).parent : (rh >= 0 ? s.joint(rh).parent : kNoParent);
       j != kNoParent; j = s.joint(j).parent) {
    if (above_legs(j)) return j;
  }
  return 0;
}

// The pelvis's anatomical axes at rest: up towards the chest (else the neck, the head, from a
// knee to its hip, the chest's up), right from the left hip to the right one (else through the
// hips joint, else the chest's right).
void PelvisAxes(const RestPose& rest, int hips, const Vec3& chest_up, const Vec3& chest_right,
                Vec3* right_out, Vec3* forward_out, Vec3* up_out) {
  const int lh = rest.Joint(Role::kLeftHip);
  const int rh = rest.Joint(Role::kRightHip);
  Vec3 up = Vec3::Zero();
  for (Role r : {Role::kChest, Role::kNeck, Role::kHead}) {
    if (up.norm() < kTiny) up = rest.Diff(rest.Joint(r), hips);
  }
  if (up.norm() < kTiny)
    up = rest.Diff(lh >= 0 ? lh : rh, rest.Joint(lh >= 0 ? Role::kLeftKnee : Role::kRightKnee));
  up = NormalizedOr(up, chest_up);
  Vec3 right = rest.Diff(rh, lh);
  if (right.norm() < kTiny) right = rest.Diff(rh, hips);
  if (right.norm() < kTiny) right = rest.Diff(hips, lh);
  if (right.norm() < kTiny) right = chest_right;
  AnatomicalAxes(up, right, right_out, forward_out, up_out);
}

// The neck's hinge joint: the neck role, unless it sits on the chest at rest; then the topmost
// joint between it and the head away from the chest with three rotation channels.
int NeckJoint(const skeleton::Skeleton& s, const RestPose& rest, int chest, int head) {
  int neck = rest.Joint(Role::kNeck);
  if (chest < 0 || head < 0 || neck < 0) return neck;
  const double reach = (rest.At(head) - rest.At(chest)).norm();
  if ((rest.At(neck) - rest.At(chest)).norm() > 1e-6 * reach) return neck;
  std::vector<int> path;
  for (int j = s.joint(head).parent; j != neck && j != kNoParent; j = s.joint(j).parent) {
    path.push_back(j);
  }
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    if ((rest.At(*it) - rest.At(chest)).norm() > 1e-6 * reach && s.joint(*it).euler_order) {
      return *it;
    }
  }
  return neck;
}

// The neutral pose's channel values: the rest pose (every rotation 0), unless the rig rests with
// its arms raised along the spine (Bandai Namco's bone-aligned +X rest pose), which no twist can
// be measured from: then the reference frame (the clip's first). `anatomical_rest` says which.
std::vector<double> NeutralFrame(const skeleton::Skeleton& s, const RestPose& rest,
                                 std::span<const double> reference_frame, const Vec3& chest_up,
                                 bool* anatomical_rest) {
  std::vector<double> neutral(reference_frame.begin(), reference_frame.begin() + s.num_channels());
  *anatomical_rest = true;
  const int chest = rest.Joint(Role::kChest);
  for (Role r : {Role::kLeftShoulder, Role::kRightShoulder}) {
    const int sh = rest.Joint(r);
    const int el = rest.Joint(r == Role::kLeftShoulder ? Role::kLeftElbow : Role::kRightElbow);
    const Vec3 arm = rest.Diff(el, sh);
    if (chest >= 0 && arm.norm() > kTiny && AngleBetween(arm, chest_up) < 45.0 * kDegToRad) {
      *anatomical_rest = false;
    }
  }
  if (*anatomical_rest) {
    for (const skeleton::Joint& jt : s.joints()) {
      for (const auto& rc : jt.rotation_channels) neutral[static_cast<std::size_t>(rc[1])] = 0.0;
    }
  }
  return neutral;
}

// The hinge of the neutral elbow flexing its forearm forwards (`fwd`, world), in the upper arm's
// frame; `trunk` is the joint whose frame the chest's up `chest_up` is in (chest, else hips).
Vec3 NeutralElbowHinge(const NeutralPose& n, int shoulder, int elbow, int trunk, const Vec3& fwd,
                       const Vec3& chest_up) {
  const Vec3 upper = NormalizedOr(n.P(elbow) - n.P(shoulder), fwd.cross(n.R(trunk) * chest_up));
  return PerpendicularOr(n.R(shoulder).transpose() * upper.cross(fwd),
                         n.R(shoulder).transpose() * upper, chest_up);
}

// The hinge of the neutral knee flexing its shank backwards, in the thigh's frame.
Vec3 NeutralKneeHinge(const NeutralPose& n, int hips, int hip, int knee, const Vec3& pelvis_forward,
                      const Vec3& pelvis_up, const Vec3& pelvis_right) {
  const Vec3 pfwd = n.R(hips) * pelvis_forward;
  const Vec3 thigh = NormalizedOr(n.P(knee) - n.P(hip), n.R(hips) * -pelvis_up);
  return PerpendicularOr(n.R(hip).transpose() * thigh.cross(-pfwd), n.R(hip).transpose() * thigh,
                         -pelvis_right);
}

// HoldLimit's turns of one joint on a pose, each written into the correction `c`: its joint and
// its new world orientation.
struct LimitHold {
  const skeleton::Pose& pose;
  Anatomy::Correction* c;
  const LimitAngles& near;  // the original frame's angles: twists are read on their turn

  Vec3 P(int j) const { return pose.p_world[static_cast<std::size_t>(j)]; }
  Mat3 R(int j) const { return pose.world_R_joint[static_cast<std::size_t>(j)]; }
  // Turns `joint` so that direction `from` (world, from the joint) becomes `to`.
  void Swing(int joint, const Vec3& from, const Vec3& to) const {
    c->joint = joint;
    c->world_R_joint = rotation::MinimalRotation(from, to) * R(joint);
  }
  // Turns `joint` about unit world axis `axis` by `t`.
  void Turn(int joint, const Vec3& axis, double t) const {
    c->joint = joint;
    c->world_R_joint = Eigen::AngleAxisd(t, axis).toRotationMatrix() * R(joint);
  }
  // Opens a hinge (elbow, knee, neck) whose interior angle must be at least `min_interior`.
  void Open(int root, int mid, int end, double min_interior) const {
    const Vec3 a = P(mid) - P(root);
    const Vec3 b = P(end) - P(mid);
    const double interior = AngleBetween(-a, b);
    Vec3 n = a.cross(b);
    if (n.norm() < kTiny || interior >= min_interior) return;
    Turn(mid, n.normalized(), -(min_interior - interior));
  }
};

// HoldLimit for the spine's swing and twist, the head's, and the neck's bend.
void HoldTrunkLimit(const Anatomy& anatomy, const JointLimits& lim, std::string_view angle,
                    const LimitHold& hold) {
  const int chest = anatomy.roles()[Role::kChest];
  const int head = anatomy.roles()[Role::kHead];
  const int neck = anatomy.neck_joint();
  if (angle == "spine_swing" || angle == "spine_twist") {
    if (chest < 0) return;
    Mat3 r = hold.R(chest);
    anatomy.ClampSpine(lim, hold.R(anatomy.hips_joint()), &r);
    hold.c->joint = chest;
    hold.c->world_R_joint = r;
  } else if (angle == "head_swing" || angle == "head_twist") {
    if (chest < 0 || head < 0) return;
    Mat3 r = hold.R(head);
    anatomy.ClampHead(lim, hold.R(chest), &r);
    hold.c->joint = head;
    hold.c->world_R_joint = r;
  } else if (angle == "neck") {
    if (chest < 0 || head < 0 || neck < 0) return;
    hold.Open(chest, neck, head, anatomy.neck_rest_interior() - lim.neck_bend_max);
  }
}

// HoldLimit for one arm's collar and shoulder cones, humeral and forearm twists, elbow bend and
// wrist cone.
void HoldArmLimit(const Anatomy& anatomy, const JointLimits& lim, std::string_view angle, Side side,
                  const LimitHold& hold) {
  const figure::RoleMap& roles = anatomy.roles();
  const bool right = side == Side::kRight;
  const double mirror = Mirror(side);
  const int chest = roles[Role::kChest];
  const int collar = roles[right ? Role::kRightCollar : Role::kLeftCollar];
  const int shoulder = roles[right ? Role::kRightShoulder : Role::kLeftShoulder];
  const int elbow = roles[right ? Role::kRightElbow : Role::kLeftElbow];
  const int wrist = roles[right ? Role::kRightWrist : Role::kLeftWrist];
  auto P = [&](int j) { return hold.P(j); };
  auto R = [&](int j) { return hold.R(j); };
  if (angle == "collar") {
    if (chest < 0 || collar < 0 || shoulder < 0) return;
    const Vec3 clav = (P(shoulder) - P(collar)).normalized();
    hold.Swing(collar, clav,
               rotation::ClampToCone(clav, R(chest) * anatomy.ChestDirection(lim.collar.axis, side),
                                     lim.collar.swing_max));
  } else if (angle == "shoulder") {
    if (chest < 0 || shoulder < 0 || elbow < 0) return;
    const Vec3 hum = (P(elbow) - P(shoulder)).normalized();
    hold.Swing(
        shoulder, hum,
        rotation::ClampToCone(hum, R(chest) * anatomy.ChestDirection(lim.shoulder.axis, side),
                              lim.shoulder.swing_max));
  } else if (angle == "humeral_twist") {
    if (chest < 0 || shoulder < 0 || elbow < 0) return;
    const double t = TwistReading(
        anatomy.HumeralTwist(side, R(chest), R(shoulder), P(shoulder), P(elbow)),
        hold.near.arm[SideIndex(side)].humeral_twist, lim.humeral_twist_min, lim.humeral_twist_max);
    hold.Turn(shoulder, (P(elbow) - P(shoulder)).normalized(),
              mirror * (std::clamp(t, lim.humeral_twist_min, lim.humeral_twist_max) - t));
  } else if (angle == "elbow") {
    if (shoulder < 0 || elbow < 0 || wrist < 0) return;
    hold.Open(shoulder, elbow, wrist, lim.elbow_interior_min);
  } else if (angle == "forearm_twist") {
    if (shoulder < 0 || elbow < 0 || wrist < 0) return;
    const double t = TwistReading(
        anatomy.ForearmTwist(side, R(shoulder), R(wrist), P(shoulder), P(elbow), P(wrist)),
        hold.near.arm[SideIndex(side)].forearm_twist, lim.forearm_twist_min, lim.forearm_twist_max);
    hold.Turn(wrist, (P(wrist) - P(elbow)).normalized(),
              mirror * (std::clamp(t, lim.forearm_twist_min, lim.forearm_twist_max) - t));
  } else if (angle == "wrist") {
    if (elbow < 0 || wrist < 0) return;
    const Vec3 h = R(wrist) * anatomy.hand_axis(side);
    hold.Swing(wrist, h,
               rotation::ClampToCone(h, (P(wrist) - P(elbow)).normalized(), lim.wrist_swing_max));
  }
}

// HoldLimit for one leg's hip cone and twist, knee bend and ankle flexion.
void HoldLegLimit(const Anatomy& anatomy, const JointLimits& lim, std::string_view angle, Side side,
                  const LimitHold& hold) {
  const figure::RoleMap& roles = anatomy.roles();
  const bool right = side == Side::kRight;
  const double mirror = Mirror(side);
  const int hips = anatomy.hips_joint();
  const int hip = roles[right ? Role::kRightHip : Role::kLeftHip];
  const int knee = roles[right ? Role::kRightKnee : Role::kLeftKnee];
  const int ankle = roles[right ? Role::kRightAnkle : Role::kLeftAnkle];
  auto P = [&](int j) { return hold.P(j); };
  auto R = [&](int j) { return hold.R(j); };
  if (angle == "hip") {
    if (hip < 0 || knee < 0) return;
    const Vec3 fem = (P(knee) - P(hip)).normalized();
    hold.Swing(hip, fem,
               rotation::ClampToCone(fem, R(hips) * anatomy.PelvisDirection(lim.hip.axis, side),
                                     lim.hip.swing_max));
  } else if (angle == "hip_twist") {
    if (hip < 0 || knee < 0) return;
    const double t = TwistReading(anatomy.HipTwist(side, R(hips), R(hip), P(hip), P(knee)),
                                  hold.near.leg[SideIndex(side)].hip_twist, lim.hip_twist_min,
                                  lim.hip_twist_max);
    hold.Turn(hip, (P(knee) - P(hip)).normalized(),
              mirror * (std::clamp(t, lim.hip_twist_min, lim.hip_twist_max) - t));
  } else if (angle == "knee") {
    if (hip < 0 || knee < 0 || ankle < 0) return;
    hold.Open(hip, knee, ankle, lim.knee_interior_min);
  } else if (angle == "ankle") {
    if (hip < 0 || knee < 0 || ankle < 0) return;
    const double d = anatomy.AnkleDorsiflexion(side, R(hip), R(knee), R(ankle));
    const double dc = std::clamp(d, -lim.ankle_plantarflexion_max, lim.ankle_dorsiflexion_max);
    hold.Turn(ankle, R(knee) * anatomy.AnkleAxis(side, R(hip), R(knee)), d - dc);
  }
}

constexpr double kHingeMinBend = 20.0 * kDegToRad;
constexpr int kHingeSamples = 1000;

struct HingeSum {
  Vec3 sum = Vec3::Zero();   // sin(bend) * unit a x b, root frame
  Vec3 bone = Vec3::Zero();  // sin(bend) * unit a, root frame
  double weight = 0.0;
};

}  // namespace

std::string_view SideName(Side s) { return s == Side::kLeft ? "left" : "right"; }

Anatomy::Anatomy(const skeleton::Skeleton& skeleton, const figure::RoleMap& roles,
                 std::span<const double> reference_frame, std::span<const double> motion)
    : skeleton_(&skeleton), roles_(roles) {
  const skeleton::Skeleton& s = skeleton;
  const std::vector<Vec3> rest_positions = skeleton::RestPositions(s, reference_frame);
  const RestPose rest{rest_positions, roles};
  // Chest frame; the chest's swivel reference and the upper arm's twist zero at it.
  const int chest = rest.Joint(Role::kChest);
  if (chest >= 0) ChestAxes(rest, chest, &chest_right_, &chest_forward_, &chest_up_);
  for (Side side : {Side::kLeft, Side::kRight}) {
    const auto i = static_cast<std::size_t>(SideIndex(side));
    const Vec3 r = ChestDirection(Vec3(1, 0, 1), side);
    swivel_reference_[i] = r;
    humeral_zero_[i] =
        PerpendicularOr(CarryByLeastRotation(-chest_up_, r, chest_right_), r, chest_right_);
  }
  hips_ = PelvisJoint(s, roles);
  PelvisAxes(rest, hips_, chest_up_, chest_right_, &pelvis_right_, &pelvis_forward_, &pelvis_up_);

  // Hands and feet, per side.
  for (Side side : {Side::kLeft, Side::kRight}) {
    const auto i = static_cast<std::size_t>(SideIndex(side));
    HandAndFootAxes(s, rest, reference_frame, LimbJointsOf(roles, side), chest_right_,
                    chest_forward_, chest_up_, pelvis_forward_, &hand_axis_[i], &hand_side_[i],
                    &foot_axis_[i]);
  }

  // Head chain: the neck hinge joint and the head's end.
  const int head = rest.Joint(Role::kHead);
  neck_ = NeckJoint(s, rest, chest, head);
  if (head >= 0) {
    head_end_axis_ = NormalizedOr(EndBoneOffset(s, head, reference_frame), chest_up_);
  }

  // The neutral pose's relative rotations and hinges (header comment), then the motion's hinges
  // where it bends, then the neutral hand and foot (they need the final hinges).
  skeleton::Pose np;
  skeleton::ComputePose(s, NeutralFrame(s, rest, reference_frame, chest_up_, &anatomical_rest_),
                        &np);
  const NeutralPose neutral{np};
  if (chest >= 0 && hips_ != chest) {
    spine_neutral_ = neutral.R(hips_).transpose() * neutral.R(chest);
  }
  if (chest >= 0 && head >= 0) head_neutral_ = neutral.R(chest).transpose() * neutral.R(head);
  neck_rest_interior_ = NeckRestInterior(neutral, chest, neck_, head);
  for (Side side : {Side::kLeft, Side::kRight}) {
    const auto i = static_cast<std::size_t>(SideIndex(side));
    const LimbJoints l = LimbJointsOf(roles, side);
    // Hinges of the neutral limb flexing its lower bone forwards (elbow) or backwards (knee);
    // replaced by MeasureHinges with the motion's where it bends.
    const Vec3 fwd = chest >= 0 ? Vec3(neutral.R(chest) * chest_forward_)
                                : Vec3(neutral.R(hips_) * pelvis_forward_);
    if (l.shoulder >= 0 && l.elbow >= 0) {
      elbow_hinge_[i] = NeutralElbowHinge(neutral, l.shoulder, l.elbow, chest >= 0 ? chest : hips_,
                                          fwd, chest_up_);
    }
    if (l.hip >= 0 && l.knee >= 0) {
      knee_hinge_[i] = NeutralKneeHinge(neutral, hips_, l.hip, l.knee, pelvis_forward_, pelvis_up_,
                                        pelvis_right_);
    }
  }
  MeasureHinges(motion);
  for (Side side : {Side::kLeft, Side::kRight}) {
    const std::size_t i = static_cast<std::size_t>(SideIndex(side));
    const LimbJoints l = LimbJointsOf(roles, side);
    if (l.shoulder >= 0 && l.elbow >= 0 && l.wrist >= 0) {
      forearm_neutral_[i] =
          ForearmRelative(side, neutral.R(l.shoulder), neutral.R(l.wrist), neutral.P(l.shoulder),
                          neutral.P(l.elbow), neutral.P(l.wrist));
    }
    if (l.knee >= 0 && l.ankle >= 0) {
      ankle_neutral_[i] = neutral.R(l.knee).transpose() * neutral.R(l.ankle);
    }
  }
  MarkGroups();
}

void Anatomy::MarkGroups() {
  const skeleton::Skeleton& s = *skeleton_;
  const std::size_t n = s.joints().size();
  groups_moved_by_.assign(n, 0u);
  // A group's joints are the ones Measure reads; joint j moves some of them but not all when it is
  // an ancestor (or itself one) of some but not of every one.
  auto mark = [&](unsigned bit, std::initializer_list<int> group) {
    std::vector<int> joints;
    for (int j : group) {
      if (j < 0) return;
      if (std::find(joints.begin(), joints.end(), j) == joints.end()) joints.push_back(j);
    }
    group_joints_[static_cast<std::size_t>(std::countr_zero(bit))] = joints;
    std::vector<std::size_t> count(n, 0);
    for (int g : joints) {
      for (int j = g; j != kNoParent; j = s.joint(j).parent) ++count[static_cast<std::size_t>(j)];
    }
    for (std::size_t j = 0; j < n; ++j) {
      if (count[j] > 0 && count[j] < joints.size()) groups_moved_by_[j] |= bit;
    }
  };
  auto joint = [&](Role r) { return roles_[r]; };
  const int chest = joint(Role::kChest);
  mark(kSpine, {hips_, chest});
  mark(kHead, {chest, neck_, joint(Role::kHead)});
  for (Side side : {Side::kLeft, Side::kRight}) {
    const bool right = side == Side::kRight;
    mark(right ? kRightArm : kLeftArm,
         {chest, joint(right ? Role::kRightCollar : Role::kLeftCollar),
          joint(right ? Role::kRightShoulder : Role::kLeftShoulder),
          joint(right ? Role::kRightElbow : Role::kLeftElbow),
          joint(right ? Role::kRightWrist : Role::kLeftWrist)});
    mark(right ? kRightLeg : kLeftLeg, {hips_, joint(right ? Role::kRightHip : Role::kLeftHip),
                                        joint(right ? Role::kRightKnee : Role::kLeftKnee),
                                        joint(right ? Role::kRightAnkle : Role::kLeftAnkle)});
  }
}

std::vector<int> HingeSampleFrames(int frames) {
  std::vector<int> out;
  if (frames <= 0) return out;
  const int step = (frames + kHingeSamples - 1) / kHingeSamples;
  for (int f = 0; f < frames; f += step) out.push_back(f);
  return out;
}

void Anatomy::MeasureHinges(std::span<const double> motion) {
  const skeleton::Skeleton& s = *skeleton_;
  auto joint = [&](Role r) { return roles_[r]; };

  // Hinges measured from the motion.
  const std::size_t nc = static_cast<std::size_t>(s.num_channels());
  const std::size_t frames = nc > 0 ? motion.size() / nc : 0;
  if (frames == 0) return;
  std::array<HingeSum, 2> elbow_sum, knee_sum;
  const std::size_t step = (frames + kHingeSamples - 1) / kHingeSamples;
  // Joint `to` (a descendant of `from`) in `from`'s frame at one frame: the local transforms along
  // the path only, not the whole pose.
  auto relative = [&](int from, int to, std::span<const double> frame, Mat3* from_R_to) {
    Vec3 p = Vec3::Zero();
    Mat3 r = Mat3::Identity();
    for (int j = to; j != from; j = s.joint(j).parent) {
      const Vec3 t = s.LocalTranslation(j, frame);
      const Mat3 q = s.LocalRotation(j, frame);
      p = t + q * p;
      r = q * r;
    }
    *from_R_to = r;
    return p;
  };
  auto add = [&](int root, int mid, int end, std::span<const double> frame, HingeSum* sum) {
    if (root < 0 || mid < 0 || end < 0 || !skeleton::IsAncestor(s, root, mid) ||
        !skeleton::IsAncestor(s, mid, end)) {
      return;
    }
    Mat3 root_R_mid;
    Mat3 unused;
    const Vec3 a = relative(root, mid, frame, &root_R_mid);  // root frame
    const Vec3 b = root_R_mid * relative(mid, end, frame, &unused);
    const double bend = AngleBetween(a, b);
    if (!(bend >= kHingeMinBend)) return;
    sum->sum += std::sin(bend) * a.cross(b).normalized();
    sum->bone += std::sin(bend) * a.normalized();
    sum->weight += std::sin(bend);
  };
  for (std::size_t f = 0; f < frames; f += step) {
    const std::span<const double> frame = motion.subspan(f * nc, nc);
    for (Side side : {Side::kLeft, Side::kRight}) {
      const bool right = side == Side::kRight;
      const int i = SideIndex(side);
      add(joint(right ? Role::kRightShoulder : Role::kLeftShoulder),
          joint(right ? Role::kRightElbow : Role::kLeftElbow),
          joint(right ? Role::kRightWrist : Role::kLeftWrist), frame,
          &elbow_sum[static_cast<std::size_t>(i)]);
      add(joint(right ? Role::kRightHip : Role::kLeftHip),
          joint(right ? Role::kRightKnee : Role::kLeftKnee),
          joint(right ? Role::kRightAnkle : Role::kLeftAnkle), frame,
          &knee_sum[static_cast<std::size_t>(i)]);
    }
  }
  for (Side side : {Side::kLeft, Side::kRight}) {
    const bool right = side == Side::kRight;
    const std::size_t i = static_cast<std::size_t>(SideIndex(side));
    // A consistent axis: the weighted mean keeps at least half of the weight.
    auto take = [](const HingeSum& h, Vec3* hinge, bool* measured) {
      if (h.weight > 0.0 && h.sum.norm() >= 0.5 * h.weight && h.bone.norm() > 0.5 * h.weight) {
        const Vec3 bone = h.bone.normalized();
        const Vec3 n = h.sum - h.sum.dot(bone) * bone;
        if (n.norm() > 1e-6 * h.weight) {
          *hinge = n.normalized();
          *measured = true;
        }
      }
    };
    (void)right;
    take(elbow_sum[i], &elbow_hinge_[i], &elbow_measured_[i]);
    take(knee_sum[i], &knee_hinge_[i], &knee_measured_[i]);
  }
}

Vec3 Anatomy::ChestDirection(const Vec3& c, Side side) const {
  return AnatomicalDirection(c, Mirror(side), chest_right_, chest_up_, chest_forward_);
}

Vec3 Anatomy::PelvisDirection(const Vec3& c, Side side) const {
  return AnatomicalDirection(c, Mirror(side), pelvis_right_, pelvis_up_, pelvis_forward_);
}

SpineAngles Anatomy::MeasureSpine(const Mat3& world_R_hips, const Mat3& world_R_chest) const {
  SpineAngles a;
  a.present = true;
  // The chest's rotation from its neutral pose, in the pelvis's frame; the neutral chest's up.
  const Mat3 q = world_R_hips.transpose() * world_R_chest * spine_neutral_.transpose();
  const Vec3 up0 = spine_neutral_ * chest_up_;
  const Vec3 u = q * up0;
  const double swing = AngleBetween(up0, u);
  Vec3 axis = up0.cross(u);
  axis = axis.norm() > kTiny ? Vec3(axis.normalized()) : Vec3::Zero();
  const Vec3 v = swing * axis;
  a.flexion = v.dot(-pelvis_right_);
  a.lateral = v.dot(pelvis_forward_);
  a.twist = rotation::TwistAfterSwing(up0, q);
  return a;
}

void Anatomy::HeadSwingTwist(const Mat3& world_R_chest, const Mat3& world_R_head, double* swing,
                             double* twist) const {
  rotation::SwingTwist(chest_up_,
                       world_R_chest.transpose() * world_R_head * head_neutral_.transpose(), swing,
                       twist);
}

bool Anatomy::ClampHead(const JointLimits& limits, const Mat3& world_R_chest,
                        Mat3* world_R_head) const {
  Mat3 rel = world_R_chest.transpose() * *world_R_head * head_neutral_.transpose();
  if (!rotation::ClampSwingTwist(chest_up_, limits.head_swing_max, limits.head_twist_min,
                                 limits.head_twist_max, kLimitSlack, &rel)) {
    return false;
  }
  *world_R_head = world_R_chest * rel * head_neutral_;
  return true;
}

bool Anatomy::ClampSpine(const JointLimits& limits, const Mat3& world_R_hips,
                         Mat3* world_R_chest) const {
  const Mat3 q = world_R_hips.transpose() * *world_R_chest * spine_neutral_.transpose();
  const Vec3 up0 = spine_neutral_ * chest_up_;
  const Vec3 u = q * up0;
  const double swing = AngleBetween(up0, u);
  Vec3 axis = up0.cross(u);
  axis = axis.norm() > kTiny ? Vec3(axis.normalized()) : AnyPerpendicular(up0);
  const Vec3 v = swing * axis;
  const double ratio = SpineSwingRatio(limits, v.dot(-pelvis_right_), v.dot(pelvis_forward_));
  const double twist = rotation::TwistAfterSwing(up0, q);
  const double t = std::clamp(twist, -limits.spine_twist_max, limits.spine_twist_max);
  const bool swing_out = ratio > 1.0 + 1e-9;
  if (!swing_out && std::abs(t - twist) <= kLimitSlack) return false;
  // q = swing * twist (swing-twist about up); scale the swing back along its direction.
  const double s = swing_out ? (std::isfinite(ratio) ? swing / ratio : 0.0) : swing;
  const Mat3 q2 =
      Eigen::AngleAxisd(s, axis).toRotationMatrix() * Eigen::AngleAxisd(t, up0).toRotationMatrix();
  *world_R_chest = world_R_hips * q2 * spine_neutral_;
  return true;
}

double Anatomy::HumeralTwist(Side side, const Mat3& world_R_chest, const Mat3& world_R_shoulder,
                             const Vec3& p_shoulder, const Vec3& p_elbow) const {
  const Vec3 d = NormalizedOr(p_elbow - p_shoulder, world_R_chest * -chest_up_);
  const Vec3 r = world_R_chest * SwivelReference(side);
  const Vec3 n0_r = world_R_chest * humeral_zero_[static_cast<std::size_t>(SideIndex(side))];
  const Vec3 n0 = PerpendicularOr(CarryByLeastRotation(r, d, n0_r), d, AnyPerpendicular(d));
  const Vec3 n = PerpendicularOr(world_R_shoulder * elbow_hinge(side), d, n0);
  return Mirror(side) * SignedAngleAbout(n0, n, d);
}

Mat3 Anatomy::ForearmRelative(Side side, const Mat3& world_R_shoulder, const Mat3& world_R_wrist,
                              const Vec3& p_shoulder, const Vec3& p_elbow,
                              const Vec3& p_wrist) const {
  // The turn about the hinge n that undoes the bend from the upper arm to the forearm, from the
  // bend's cosine and sine (SignedAngleAbout's, without the angle).
  const Vec3 n = world_R_shoulder * elbow_hinge(side);
  const Vec3 upper = p_elbow - p_shoulder;
  const Vec3 lower = p_wrist - p_elbow;
  const Vec3 a = upper - upper.dot(n) * n;
  const Vec3 b = lower - lower.dot(n) * n;
  double c = a.dot(b);
  double s = n.dot(a.cross(b));
  const double m = std::sqrt(c * c + s * s);
  if (m > 0.0) {
    c /= m;
    s /= m;
  } else {
    c = 1.0;
    s = 0.0;
  }
  return world_R_shoulder.transpose() * rotation::RotationFromCosSin(n, c, -s) * world_R_wrist;
}

double Anatomy::ForearmTwist(Side side, const Mat3& world_R_shoulder, const Mat3& world_R_wrist,
                             const Vec3& p_shoulder, const Vec3& p_elbow,
                             const Vec3& p_wrist) const {
  // The hand relative to the upper arm with the elbow's bend undone, from the neutral pose's.
  const Mat3 rel =
      ForearmRelative(side, world_R_shoulder, world_R_wrist, p_shoulder, p_elbow, p_wrist) *
      forearm_neutral_[static_cast<std::size_t>(SideIndex(side))].transpose();
  const Vec3 axis =
      NormalizedOr(world_R_shoulder.transpose() * (p_elbow - p_shoulder), hand_axis(side));
  return Mirror(side) * rotation::TwistAbout(rel, axis);
}

double Anatomy::HipTwist(Side side, const Mat3& world_R_hips, const Mat3& world_R_hip,
                         const Vec3& p_hip, const Vec3& p_knee) const {
  const Vec3 up = world_R_hips * pelvis_up_;
  const Vec3 left = world_R_hips * -pelvis_right_;
  const Vec3 f = NormalizedOr(p_knee - p_hip, -up);
  const Vec3 n0 = PerpendicularOr(CarryByLeastRotation(-up, f, left), f, AnyPerpendicular(f));
  const Vec3 n = PerpendicularOr(world_R_hip * knee_hinge(side), f, n0);
  return Mirror(side) * SignedAngleAbout(n0, n, f);
}

Vec3 Anatomy::AnkleAxis(Side side, const Mat3& world_R_hip, const Mat3& world_R_knee) const {
  return NormalizedOr(world_R_knee.transpose() * (world_R_hip * knee_hinge(side)), -pelvis_right_);
}

double Anatomy::AnkleDorsiflexion(Side side, const Mat3& world_R_hip, const Mat3& world_R_knee,
                                  const Mat3& world_R_ankle) const {
  const Mat3 rel = world_R_knee.transpose() * world_R_ankle *
                   ankle_neutral_[static_cast<std::size_t>(SideIndex(side))].transpose();
  return -rotation::TwistAbout(rel, AnkleAxis(side, world_R_hip, world_R_knee));
}

double Anatomy::NeckBend(const Vec3& p_chest, const Vec3& p_neck, const Vec3& p_head) const {
  return neck_rest_interior_ - AngleBetween(p_chest - p_neck, p_head - p_neck);
}

std::vector<int> Anatomy::JointsMeasured(unsigned groups) const {
  const skeleton::Skeleton& s = *skeleton_;
  std::vector<char> needed(s.joints().size(), 0);
  for (std::size_t g = 0; g < group_joints_.size(); ++g) {
    if (!(groups & (1u << g))) continue;
    for (int j : group_joints_[g]) {
      for (; j != kNoParent && !needed[static_cast<std::size_t>(j)]; j = s.joint(j).parent) {
        needed[static_cast<std::size_t>(j)] = 1;
      }
    }
  }
  std::vector<int> out;
  for (std::size_t j = 0; j < needed.size(); ++j) {
    if (needed[j]) out.push_back(static_cast<int>(j));
  }
  return out;
}

LimitAngles Anatomy::Measure(const skeleton::Pose& pose, const JointLimits& limits,
                             unsigned groups) const {
  LimitAngles out;
  auto P = [&](int j) { return pose.p_world[static_cast<std::size_t>(j)]; };
  auto R = [&](int j) { return pose.world_R_joint[static_cast<std::size_t>(j)]; };
  const int chest = roles_[Role::kChest];
  const int head = roles_[Role::kHead];
  if ((groups & kSpine) && chest >= 0 && skeleton::IsAncestor(*skeleton_, hips_, chest) &&
      hips_ != chest) {
    out.spine = MeasureSpine(R(hips_), R(chest));
  }
  if ((groups & kHead) && chest >= 0 && head >= 0 && neck_ >= 0) {
    HeadAngles& h = out.head;
    h.present = true;
    h.neck_bend = NeckBend(P(chest), P(neck_), P(head));
    HeadSwingTwist(R(chest), R(head), &h.head_swing, &h.head_twist);
  }
  for (Side side : {Side::kLeft, Side::kRight}) {
    const bool right = side == Side::kRight;
    const std::size_t i = static_cast<std::size_t>(SideIndex(side));
    const int collar = roles_[right ? Role::kRightCollar : Role::kLeftCollar];
    const int shoulder = roles_[right ? Role::kRightShoulder : Role::kLeftShoulder];
    const int elbow = roles_[right ? Role::kRightElbow : Role::kLeftElbow];
    const int wrist = roles_[right ? Role::kRightWrist : Role::kLeftWrist];
    if ((groups & (right ? kRightArm : kLeftArm)) && chest >= 0 && collar >= 0 && shoulder >= 0 &&
        elbow >= 0 && wrist >= 0) {
      ArmAngles& a = out.arm[i];
      a.present = true;
      const Mat3 chest_inv = R(chest).transpose();
      a.collar_swing = AngleBetween(chest_inv * (P(shoulder) - P(collar)),
                                    ChestDirection(limits.collar.axis, side));
      a.shoulder_swing = AngleBetween(chest_inv * (P(elbow) - P(shoulder)),
                                      ChestDirection(limits.shoulder.axis, side));
      a.humeral_twist = HumeralTwist(side, R(chest), R(shoulder), P(shoulder), P(elbow));
      a.elbow_interior = AngleBetween(P(shoulder) - P(elbow), P(wrist) - P(elbow));
      a.forearm_twist = ForearmTwist(side, R(shoulder), R(wrist), P(shoulder), P(elbow), P(wrist));
      a.wrist_swing = AngleBetween(R(wrist) * hand_axis(side), P(wrist) - P(elbow));
    }
    const int hip = roles_[right ? Role::kRightHip : Role::kLeftHip];
    const int knee = roles_[right ? Role::kRightKnee : Role::kLeftKnee];
    const int ankle = roles_[right ? Role::kRightAnkle : Role::kLeftAnkle];
    if ((groups & (right ? kRightLeg : kLeftLeg)) && hip >= 0 && knee >= 0 && ankle >= 0) {
      LegAngles& l = out.leg[i];
      l.present = true;
      l.hip_swing = AngleBetween(R(hips_).transpose() * (P(knee) - P(hip)),
                                 PelvisDirection(limits.hip.axis, side));
      l.hip_twist = HipTwist(side, R(hips_), R(hip), P(hip), P(knee));
      l.knee_interior = AngleBetween(P(hip) - P(knee), P(ankle) - P(knee));
      l.ankle_dorsiflexion = AnkleDorsiflexion(side, R(hip), R(knee), R(ankle));
    }
  }
  return out;
}

Anatomy::Correction Anatomy::HoldLimit(const JointLimits& lim, std::string_view angle,
                                       int side_index, const skeleton::Pose& pose,
                                       const LimitAngles& near) const {
  Correction c;
  const LimitHold hold{pose, &c, near};
  const Side side = side_index == 0 ? Side::kLeft : Side::kRight;
  if (angle == "spine_swing" || angle == "spine_twist" || angle == "head_swing" ||
      angle == "head_twist" || angle == "neck") {
    HoldTrunkLimit(*this, lim, angle, hold);
  } else if (angle == "hip" || angle == "hip_twist" || angle == "knee" || angle == "ankle") {
    HoldLegLimit(*this, lim, angle, side, hold);
  } else {
    HoldArmLimit(*this, lim, angle, side, hold);
  }
  return c;
}

}  // namespace mwarp::figure
