// Issue 20: motion a person would accept on every frame, judged by an independent FK of the
// edited values: a free hand rides on its forearm, and every frame where a joint turns faster than
// its bound is warned in the report (the bound of README "Pops next to keys").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "edit/edit.h"
#include "support/clips.h"
#include "support/constraints.h"
#include "support/tolerances.h"

namespace mwarp::edit {
namespace {

using constraints::ConstraintSet;
using constraints::Effector;
using figure::Role;
using testing::Loaded;
using testing::MakeConstraint;
using testing::Shared;

double RotAngle(const Mat3& r) {
  const Vec3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(skew.norm() / 2.0, (r.trace() - 1.0) / 2.0);
}

std::span<const double> Row(const std::vector<double>& values, const Loaded& l, int f) {
  const auto nc = static_cast<std::size_t>(l.clip.num_channels);
  return std::span<const double>(values).subspan(static_cast<std::size_t>(f) * nc, nc);
}

// A hand raised by half an arm and pushed forward by a third at mid-clip, no orientation, k = 10.
ConstraintSet RaisedHand(const Loaded& l, int frame, int side) {
  skeleton::Pose pose;
  skeleton::ComputePose(l.skeleton, l.clip.Frame(frame), &pose);
  const figure::BodyMeasures b = l.figure.measures();
  const double arm = b.upper_arm[side] + b.lower_arm[side];
  const int chest = l.roles[Role::kChest];
  const Mat3 ch = pose.world_R_joint[static_cast<std::size_t>(chest)];
  const Vec3 up = ch * l.figure.anatomy().chest_up();
  const Vec3 fwd = ch * l.figure.anatomy().chest_forward();
  const int wrist = l.roles[side ? Role::kRightWrist : Role::kLeftWrist];
  ConstraintSet set;
  set.constraints.push_back(MakeConstraint(
      0, frame, side ? Effector::kRightHand : Effector::kLeftHand,
      pose.p_world[static_cast<std::size_t>(wrist)] + 0.5 * arm * up + 0.33 * arm * fwd, false,
      10));
  return set;
}

// Without an orientation the hand keeps its captured rotation relative to the forearm on every
// frame no wrist limit holds (the default, FreeEnd::kParent); with kWorld it keeps its world
// orientation at the key instead.
TEST(Pops, AFreeHandRidesOnItsForearm) {
  int world_kept = 0;
  for (const char* file : {"cmu_02_01_walk.bvh", "cmu_05_20_dance_daz.bvh",
                           "bandai2_wave_right_hand_normal_001.bvh"}) {
    const Loaded l = Shared(file);
    const int key = l.clip.num_frames / 2;
    const ConstraintSet set = RaisedHand(l, key, 1);
    const int wrist = l.roles[Role::kRightWrist];
    const EditResult r = Edit(l.figure, set, {});
    int checked = 0;
    for (const report::FrameRecord& fr : r.report.frame_records) {
      if (!fr.changed) continue;
      const auto& held = fr.limit_corrections;
      if (std::any_of(held.begin(), held.end(), [](const std::string& s) {
            return s == "wrist right" || s == "forearm_twist right";
          })) {
        continue;
      }
      const Mat3 before = l.skeleton.LocalRotation(wrist, l.clip.Frame(fr.frame));
      const Mat3 after = l.skeleton.LocalRotation(wrist, Row(r.values, l, fr.frame));
      // Written with the input's decimals: the channels' rounding (6 decimals of a degree).
      EXPECT_LT(RotAngle(before.transpose() * after) * kRadToDeg, 1e-5)
          << file << " frame " << fr.frame;
      ++checked;
    }
    EXPECT_GT(checked, 10) << file;
    EditOptions world;
    world.free_hand = ik::FreeEnd::kWorld;
    const EditResult w = Edit(l.figure, set, world);
    if (!w.report.constraint_records[0].clamped.empty()) continue;  // a wrist limit held it
    ++world_kept;
    skeleton::Pose a, b;
    skeleton::ComputePose(l.skeleton, l.clip.Frame(key), &a);
    skeleton::ComputePose(l.skeleton, Row(w.values, l, key), &b);
    const auto j = static_cast<std::size_t>(wrist);
    EXPECT_LT(RotAngle(a.world_R_joint[j].transpose() * b.world_R_joint[j]) * kRadToDeg,
              testing::kOrientationDeg + 1e-5)  // plus the written decimals
        << file;
  }
  EXPECT_GT(world_kept, 0);
}

// The speed post-condition, recomputed from the written values: every step f -> f + 1 where a
// joint turns more than 3 x its captured turn (largest of the five steps around) + 2 x what the
// keys ask + 0.2 deg has a warning on frame f naming that joint. Asking the keys' rate generously
// here (2.5 x, against the pipeline's 2 x) keeps the check one-sided: the report may warn of more
// frames than this test finds, never of fewer. The hand behind the opposite shoulder is held at
// the humeral-twist limit on this clip, which makes the frames jump.
TEST(Pops, EveryFrameOverTheSpeedBoundIsWarned) {
  const Loaded l = Shared("cmu_05_20_dance_daz.bvh");
  const int key = 304, k = 15;
  skeleton::Pose pose;
  skeleton::ComputePose(l.skeleton, l.clip.Frame(key), &pose);
  const figure::BodyMeasures b = l.figure.measures();
  const double arm = b.upper_arm[0] + b.lower_arm[0];
  const Mat3 ch = pose.world_R_joint[static_cast<std::size_t>(l.roles[Role::kChest])];
  const Vec3 target = pose.p_world[static_cast<std::size_t>(l.roles[Role::kRightShoulder])] -
                      0.25 * arm * (ch * l.figure.anatomy().chest_forward()) +
                      0.1 * arm * (ch * l.figure.anatomy().chest_up());
  ConstraintSet set;
  set.constraints.push_back(MakeConstraint(0, key, Effector::kLeftHand, target, false, k));
  const EditResult r = Edit(l.figure, set, {});
  const int n = l.clip.num_frames;
  auto turn = [&](bool edited, int j, int f) {
    const Mat3 a = l.skeleton.LocalRotation(j, edited ? Row(r.values, l, f) : l.clip.Frame(f));
    const Mat3 c =
        l.skeleton.LocalRotation(j, edited ? Row(r.values, l, f + 1) : l.clip.Frame(f + 1));
    return RotAngle(a.transpose() * c);
  };
  auto displacement = [&](int j, int f) -> Mat3 {
    return l.skeleton.LocalRotation(j, Row(r.values, l, f)) *
           l.skeleton.LocalRotation(j, l.clip.Frame(f)).transpose();
  };
  const int points[] = {key - k - 1, key, key + k + 1};
  int over = 0;
  for (int f = key - k - 2; f <= key + k + 1; ++f) {
    for (int j = 0; j < static_cast<int>(l.skeleton.joints().size()); ++j) {
      if (l.skeleton.joint(j).rotation_channels.empty()) continue;
      double captured = 0.0;
      for (int g = std::max(0, f - 2); g <= f + 2 && g + 1 < n; ++g) {
        captured = std::max(captured, turn(false, j, g));
      }
      double ask = 0.0;
      for (int s = 0; s < 2; ++s) {
        ask = std::max(
            ask, RotAngle(displacement(j, points[s]).transpose() * displacement(j, points[s + 1])) /
                     (points[s + 1] - points[s]));
      }
      if (turn(true, j, f) <= 3.0 * captured + 2.5 * ask + 0.2 * kDegToRad + 1e-6) continue;
      ++over;
      const std::vector<std::string>& w =
          r.report.frame_records[static_cast<std::size_t>(f)].warnings;
      const std::string& name = l.skeleton.joint(j).name;
      EXPECT_TRUE(
          std::any_of(w.begin(), w.end(),
                      [&](const std::string& s) { return s.rfind(name + " turns ", 0) == 0; }))
          << "frame " << f << " " << name;
    }
  }
  EXPECT_GT(over, 0);  // the case pops: the check above is not vacuous
  // The constraint says so too.
  const std::vector<std::string>& cw = r.report.constraint_records[0].warnings;
  EXPECT_TRUE(std::any_of(cw.begin(), cw.end(), [](const std::string& s) {
    return s.find("frames[].warnings") != std::string::npos;
  }));
}

}  // namespace
}  // namespace mwarp::edit
