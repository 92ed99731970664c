// Issue 5 through the whole pipeline: feet planted while the root is pushed down and up (root
// adjustment), and frames with five effectors (two hands, two feet, head) on real clips. Every
// check is FK of the edited values against the asked targets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "constraints/constraints.h"
#include "edit/edit.h"
#include "support/clips.h"
#include "support/constraints.h"
#include "support/paths.h"
#include "support/tolerances.h"

namespace mwarp::edit {
namespace {

using constraints::Constraint;
using constraints::ConstraintSet;
using constraints::Effector;
using figure::Role;

using testing::MakeConstraint;

// A shared clip, with its file name for messages.
struct Loaded : testing::Loaded {
  std::string name;
  explicit Loaded(const std::string& file)
      : testing::Loaded(testing::MocapPath(file).string()), name(file) {}
};

Role EffectorJoint(Effector e) { return *constraints::EffectorRole(e); }

double Angle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// Pins both feet at their captured world positions on frames [first, first + count) while root
// constraints push the hips down (first half) and up (second half) by `push` x leg length; the
// push up is beyond the legs' reach on the stance leg, so the root must be adjusted back.
TEST(WholeBody, FeetStayPlantedWhileTheRootIsPushedDownAndUp) {
  const std::string file = "cmu_02_01_walk.bvh";
  ASSERT_TRUE(std::filesystem::exists(testing::MocapDir() / file))
      << "shared mocap clip missing: " << file;
  const Loaded l(file);
  const figure::BodyMeasures body = figure::Measure(l.skeleton, l.roles, l.clip.Frame(0));
  const double leg = body.upper_leg[1] + body.lower_leg[1];
  ASSERT_GT(leg, 0.0);
  constexpr int kFirst = 100;
  constexpr int kCount = 40;
  ASSERT_LT(kFirst + kCount, l.clip.num_frames);
  ConstraintSet set;
  skeleton::Pose pose;
  int index = 0;
  for (int f = kFirst; f < kFirst + kCount; ++f) {
    skeleton::ComputePose(l.skeleton, l.clip.Frame(f), &pose);
    const double push = (f < kFirst + kCount / 2 ? -0.12 : 0.08) * leg;
    set.constraints.push_back(
        MakeConstraint(index++, f, Effector::kRoot, body.up * push, true, 10));
    for (Effector e : {Effector::kLeftFoot, Effector::kRightFoot}) {
      const Vec3 ankle = pose.p_world[static_cast<std::size_t>(l.roles[EffectorJoint(e)])];
      set.constraints.push_back(MakeConstraint(index++, f, e, ankle, false, 10));
    }
  }
  const EditResult r = Edit(l.figure, set, {});
  const figure::JointLimits limits = figure::DefaultJointLimits();
  int adjusted = 0;
  skeleton::Pose before;
  for (const Constraint& c : set.constraints) {
    if (c.effector == Effector::kRoot) continue;
    const report::ConstraintRecord& rec =
        r.report.constraint_records[static_cast<std::size_t>(c.index)];
    const std::span<const double> edited(
        r.values.data() +
            static_cast<std::size_t>(c.frame) * static_cast<std::size_t>(l.clip.num_channels),
        static_cast<std::size_t>(l.clip.num_channels));
    skeleton::ComputePose(l.skeleton, edited, &pose);
    skeleton::ComputePose(l.skeleton, l.clip.Frame(c.frame), &before);
    const Role ankle = EffectorJoint(c.effector);
    const Role knee = c.effector == Effector::kLeftFoot ? Role::kLeftKnee : Role::kRightKnee;
    const Role hip = c.effector == Effector::kLeftFoot ? Role::kLeftHip : Role::kRightHip;
    auto at = [&](const skeleton::Pose& p, Role role) {
      return p.p_world[static_cast<std::size_t>(l.roles[role])];
    };
    const std::string where =
        "frame " + std::to_string(c.frame) + " " + rec.effector + " " + rec.status;
    // Issue 5's bound: 1e-6 x leg length at the constrained frames.
    EXPECT_LE((at(pose, ankle) - c.target).norm(), testing::kPositionRel * leg) << where;
    const double interior = Angle(at(pose, hip) - at(pose, knee), at(pose, ankle) - at(pose, knee));
    const double interior0 =
        Angle(at(before, hip) - at(before, knee), at(before, ankle) - at(before, knee));
    // Knee limit (widened by the capture, ik.h), checked by an independent FK near the bound.
    EXPECT_GE(interior, std::min(limits.knee_interior_min, interior0) - testing::kLimitRad)
        << where;
    EXPECT_LE(interior, kPi + 1e-12) << where;
    if (std::find(rec.adjustments.begin(), rec.adjustments.end(), "root") !=
        rec.adjustments.end()) {
      ++adjusted;
    }
  }
  // Every foot record is met (the root records of the pushed-up frames are not: the feet win).
  for (const Constraint& c : set.constraints) {
    const report::ConstraintRecord& rec =
        r.report.constraint_records[static_cast<std::size_t>(c.index)];
    if (c.effector != Effector::kRoot) {
      EXPECT_EQ(rec.status, "reached") << c.frame;
    }
  }
  // Pushing the hips up by 8% of the leg cannot keep both feet down without moving them back.
  EXPECT_GT(adjusted, 0);
  std::printf("  foot plant: %d of %d foot constraints needed the root adjusted\n", adjusted,
              2 * kCount);
}

// Five effectors at one frame (hands lifted, feet lifted, head leaning), in two file orders.
void FiveEffectors(const Loaded& l, bool head_first, int* met, int* total) {
  const figure::BodyMeasures body = figure::Measure(l.skeleton, l.roles, l.clip.Frame(0));
  const double arm = body.upper_arm[1] + body.lower_arm[1];
  const double leg = body.upper_leg[1] + body.lower_leg[1];
  const int m = l.clip.num_frames / 2;
  skeleton::Pose pose;
  skeleton::ComputePose(l.skeleton, l.clip.Frame(m), &pose);
  auto at = [&](Role role) { return pose.p_world[static_cast<std::size_t>(l.roles[role])]; };
  ConstraintSet set;
  std::vector<Constraint> list;
  // Hands 5% of the arm towards their shoulders (in reach without the chest, which the head owns).
  for (auto [e, sh, wr] :
       {std::tuple{Effector::kRightHand, Role::kRightShoulder, Role::kRightWrist},
        std::tuple{Effector::kLeftHand, Role::kLeftShoulder, Role::kLeftWrist}}) {
    list.push_back(MakeConstraint(0, m, e, 0.05 * arm * (at(sh) - at(wr)).normalized(), true, 5));
  }
  // Left foot swung 3 degrees backward about its hip (same hip distance: in reach of a straight
  // leg as of a folded one), right foot kept where it is.
  const Vec3 side_axis = (at(Role::kRightShoulder) - at(Role::kLeftShoulder)).normalized();
  const Vec3 hip_l = at(Role::kLeftHip);
  list.push_back(MakeConstraint(
      0, m, Effector::kLeftFoot,
      hip_l + Eigen::AngleAxisd(-3.0 * kDegToRad, side_axis) * (at(Role::kLeftAnkle) - hip_l),
      false, 5));
  list.push_back(MakeConstraint(0, m, Effector::kRightFoot, Vec3::Zero(), true, 5));
  // Head: lean 5 degrees about the chest's sideways axis (the distance chest-head is kept).
  const Vec3 chest = at(Role::kChest);
  const Vec3 side = (at(Role::kRightShoulder) - at(Role::kLeftShoulder)).normalized();
  const Vec3 head = at(Role::kHead);
  const Vec3 lean = chest + Eigen::AngleAxisd(5.0 * kDegToRad, side) * (head - chest);
  Constraint h = MakeConstraint(0, m, Effector::kHead, lean, false, 5);
  if (head_first) {
    list.insert(list.begin(), h);
  } else {
    list.push_back(h);
  }
  for (std::size_t i = 0; i < list.size(); ++i) list[i].index = static_cast<int>(i);
  set.constraints = list;
  const EditResult r = Edit(l.figure, set, {});
  const std::span<const double> edited(
      r.values.data() + static_cast<std::size_t>(m) * static_cast<std::size_t>(l.clip.num_channels),
      static_cast<std::size_t>(l.clip.num_channels));
  skeleton::Pose out;
  skeleton::ComputePose(l.skeleton, edited, &out);
  for (const Constraint& c : set.constraints) {
    const report::ConstraintRecord& rec =
        r.report.constraint_records[static_cast<std::size_t>(c.index)];
    const Vec3 achieved = out.p_world[static_cast<std::size_t>(l.roles[EffectorJoint(c.effector)])];
    ++*total;
    const double scale = (c.effector == Effector::kLeftHand || c.effector == Effector::kRightHand)
                             ? arm
                             : (c.effector == Effector::kHead ? (head - chest).norm() : leg);
    const std::string where =
        l.name + (head_first ? " head first " : " head last ") + rec.effector + " " + rec.status;
    // The report tells the truth: its error is FK of what is written.
    EXPECT_NEAR(rec.error, (achieved - rec.target).norm(), 1e-9 * scale) << where;
    if (rec.status == "unreachable" || rec.status == "limited") {
      // Not met only with a reason (a clamp or a goal beyond reach), never silently.
      EXPECT_TRUE(!rec.clamped.empty() || rec.status == "unreachable") << where;
      std::printf("  %s (clamped %s, error %g of %g)\n", where.c_str(),
                  rec.clamped.empty() ? "-" : rec.clamped[0].c_str(), rec.error, scale);
      continue;
    }
    // Met: within 1e-6 of the chain length (the chest is shared by hands and head, the root by
    // everything; a later chain must not have undone an earlier one).
    EXPECT_LE((achieved - rec.target).norm(), testing::kPositionRel * scale) << where;
    ++*met;
  }
}

TEST(WholeBody, FiveEffectorFramesAreAllMetOnRealClips) {
  int met = 0;
  int total = 0;
  const std::vector<std::string> files = {"cmu_02_01_walk.bvh",
                                          "cmu_131_01_walk_3dsmax.bvh",
                                          "bandai1_kick_normal_001.bvh",
                                          "mixamorig_test_freebvh.bvh",
                                          "bvhtoolbox_walk01_root_offset.bvh",
                                          "cmu_60_12_salsa_daz_meters.bvh",
                                          "opencollar_sl_kneel.bvh",
                                          "pybvh_test1_zup_mixed_orders.bvh"};
  for (const std::string& f : files) {
    ASSERT_TRUE(std::filesystem::exists(testing::MocapDir() / f)) << f;
    const Loaded l(f);
    FiveEffectors(l, /*head_first=*/false, &met, &total);
    FiveEffectors(l, /*head_first=*/true, &met, &total);
  }
  std::printf("  five-effector frames: %d of %d goals met\n", met, total);
  // These goals are small moves of the captured pose, in reach of every chain on these clips.
  EXPECT_EQ(met, total);
}

}  // namespace
}  // namespace mwarp::edit
