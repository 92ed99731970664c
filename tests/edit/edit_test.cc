// edit::Edit on the project's walk and on real clips: targets met by FK of the edited values,
// frames outside every window bit-identical, smooth window edges, several effectors at once.
#include "edit/edit.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>
#include <set>

#include "constraints/constraints.h"
#include "support/clips.h"
#include "support/constraints.h"
#include "support/paths.h"
#include "support/tolerances.h"

namespace mwarp::edit {
namespace {

using constraints::Constraint;
using constraints::ConstraintSet;
using constraints::Effector;
using testing::Loaded;
using testing::MakeConstraint;
using testing::Walk;

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Frames [m-k, m+k] of every constraint, clipped.
std::set<int> Windows(const ConstraintSet& set, int frames) {
  std::set<int> w;
  for (const Constraint& c : set.constraints) {
    for (int f = std::max(0, c.frame - c.k); f <= std::min(frames - 1, c.frame + c.k); ++f) {
      w.insert(f);
    }
  }
  return w;
}

void ExpectUntouchedOutsideWindows(const Loaded& l, const ConstraintSet& set,
                                   const std::vector<double>& values) {
  const std::set<int> windows = Windows(set, l.clip.num_frames);
  const std::size_t nc = static_cast<std::size_t>(l.clip.num_channels);
  for (int f = 0; f < l.clip.num_frames; ++f) {
    if (windows.count(f)) continue;
    for (std::size_t c = 0; c < nc; ++c) {
      const std::size_t i = static_cast<std::size_t>(f) * nc + c;
      ASSERT_TRUE(SameBits(values[i], l.clip.values[i])) << "frame " << f << " channel " << c;
    }
  }
}

// Relative orientations (issue 12): "keep" holds the captured world orientation while the hand
// moves; rotate_deg turns it from the captured one about a world axis, or about an axis of the
// joint's parent. Checked by FK of the edited frame against the captured one.
TEST(Edit, RelativeOrientationsTurnFromTheCapturedOne) {
  const Loaded l = Walk();
  const int wrist = l.roles[figure::Role::kRightWrist];
  const int forearm = l.skeleton.joint(wrist).parent;
  skeleton::Pose before;
  skeleton::ComputePose(l.skeleton, l.clip.Frame(60), &before);
  const Mat3 captured = before.world_R_joint[static_cast<std::size_t>(wrist)];
  const Mat3 parent = before.world_R_joint[static_cast<std::size_t>(forearm)];
  const Mat3 turn = Eigen::AngleAxisd(20 * kDegToRad, Vec3::UnitY()).toRotationMatrix();
  struct Case {
    constraints::RelativeOrientation relative;
    Mat3 want;
  };
  constraints::RelativeOrientation keep, world, in_parent;
  world.rotation = Vec3(0, 20 * kDegToRad, 0);
  in_parent.rotation = world.rotation;
  in_parent.parent_frame = true;
  for (const Case& c : {Case{keep, captured}, Case{world, turn * captured},
                        Case{in_parent, parent * turn * parent.transpose() * captured}}) {
    ConstraintSet set;
    set.constraints.push_back(MakeConstraint(0, 60, Effector::kRightHand, {-3, 5, 4}, true, 10));
    set.constraints[0].relative = c.relative;
    const EditResult r = Edit(l.figure, set, {});
    ASSERT_TRUE(r.all_met) << r.report.constraint_records[0].status;
    skeleton::Pose after;
    skeleton::ComputePose(l.skeleton,
                          std::span<const double>(r.values).subspan(
                              60 * static_cast<std::size_t>(l.clip.num_channels),
                              static_cast<std::size_t>(l.clip.num_channels)),
                          &after);
    const Mat3 got = after.world_R_joint[static_cast<std::size_t>(wrist)];
    // kOrientationToleranceDeg: the met criterion.
    EXPECT_LT(Eigen::AngleAxisd(got.transpose() * c.want).angle() * kRadToDeg,
              kOrientationToleranceDeg);
  }
}

TEST(Edit, HandOffsetIsMetAndOnlyItsWindowChanges) {
  const Loaded l = Walk();
  ConstraintSet set;
  set.constraints.push_back(MakeConstraint(0, 60, Effector::kRightHand, {-5, 25, 15}, true, 20));
  const EditResult r = Edit(l.figure, set, {});
  ASSERT_EQ(r.report.constraint_records.size(), 1u);
  const report::ConstraintRecord& rec = r.report.constraint_records[0];
  EXPECT_EQ(rec.status, "reached");
  // FK of the edited frame, independently of the record.
  skeleton::Pose before, after;
  skeleton::ComputePose(l.skeleton, l.clip.Frame(60), &before);
  skeleton::ComputePose(l.skeleton,
                        std::span<const double>(r.values.data() + 60 * l.clip.num_channels,
                                                static_cast<std::size_t>(l.clip.num_channels)),
                        &after);
  const int wrist = l.roles[figure::Role::kRightWrist];
  const Vec3 want = before.p_world[static_cast<std::size_t>(wrist)] + Vec3(-5, 25, 15);
  // 1e-6 x arm length (53 cm): the bound for reachable goals.
  EXPECT_LT((after.p_world[static_cast<std::size_t>(wrist)] - want).norm(), 53e-6);
  EXPECT_NEAR(rec.error, (after.p_world[static_cast<std::size_t>(wrist)] - want).norm(), 1e-12);
  EXPECT_TRUE(r.all_met);
  ExpectUntouchedOutsideWindows(l, set, r.values);
  // Frames 40 and 80 are the window's edges: they may change, frame 39 and 81 may not.
  EXPECT_EQ(r.report.frame_records[39].changed, false);
  EXPECT_EQ(r.report.frame_records[81].changed, false);
  EXPECT_TRUE(r.report.frame_records[60].changed);
}

TEST(Edit, RadiusZeroChangesTheFrameAlone) {
  const Loaded l = Walk();
  ConstraintSet set;
  set.constraints.push_back(MakeConstraint(0, 30, Effector::kLeftHand, {3, 10, 5}, true, 0));
  const EditResult r = Edit(l.figure, set, {});
  EXPECT_TRUE(r.all_met);
  EXPECT_EQ(r.report.frames_changed, 1);
  EXPECT_TRUE(r.report.frame_records[30].changed);
}

TEST(Edit, OverlappingWindowsMeetBothConstraints) {
  const Loaded l = Walk();
  ConstraintSet set;
  set.constraints.push_back(MakeConstraint(0, 50, Effector::kRightHand, {0, 20, 10}, true, 15));
  set.constraints.push_back(MakeConstraint(1, 56, Effector::kRightHand, {-10, 30, 20}, true, 15));
  const EditResult r = Edit(l.figure, set, {});
  for (const report::ConstraintRecord& rec : r.report.constraint_records) {
    EXPECT_LT(rec.error, 53e-6) << rec.index;
  }
  EXPECT_TRUE(r.all_met);
  ExpectUntouchedOutsideWindows(l, set, r.values);
}

TEST(Edit, RootOffsetMovesTheBodyRigidly) {
  const Loaded l = Walk();
  ConstraintSet set;
  Constraint c;
  c.index = 0;
  c.frame = 75;
  c.effector = Effector::kRoot;
  c.is_offset = true;
  c.target = Vec3(0, 18, 0);
  c.k = 10;
  set.constraints.push_back(c);
  const EditResult r = Edit(l.figure, set, {});
  EXPECT_TRUE(r.all_met);
  EXPECT_LT(r.report.constraint_records[0].error, 1e-9);
  const report::FrameRecord& fr = r.report.frame_records[75];
  EXPECT_NEAR(fr.root_displacement.y(), 18.0, 1e-9);
  EXPECT_EQ(fr.max_angle_change_deg, 0.0);  // only the root's position channels move
  EXPECT_EQ(fr.channels_changed, 1);
  ExpectUntouchedOutsideWindows(l, set, r.values);
}

TEST(Edit, TwoHandsAndRootAtOneFrameAreAllMet) {
  const Loaded l = Walk();
  ConstraintSet set;
  Constraint root;
  root.index = 0;
  root.frame = 60;
  root.effector = Effector::kRoot;
  root.is_offset = true;
  root.target = Vec3(0, -4, 0);
  root.k = 15;
  set.constraints.push_back(root);
  set.constraints.push_back(MakeConstraint(1, 60, Effector::kRightHand, {-10, 40, 25}, true, 15));
  set.constraints.push_back(MakeConstraint(2, 60, Effector::kLeftHand, {10, 40, 25}, true, 15));
  const EditResult r = Edit(l.figure, set, {});
  for (const report::ConstraintRecord& rec : r.report.constraint_records) {
    EXPECT_LT(rec.error, 53e-6) << rec.index << " " << rec.status;
  }
  EXPECT_TRUE(r.all_met);
}

TEST(Edit, SameInputGivesSameBytes) {
  const Loaded l = Walk();
  ConstraintSet set;
  set.constraints.push_back(MakeConstraint(0, 60, Effector::kRightHand, {-5, 25, 15}, true, 20));
  const EditResult a = Edit(l.figure, set, {});
  const EditResult b = Edit(l.figure, set, {});
  EXPECT_EQ(bvh::Write(l.clip, a.values), bvh::Write(l.clip, b.values));
  EXPECT_EQ(report::ToJson(a.report), report::ToJson(b.report));
}

// Real clips: hand goals taken from the wrist positions of other frames (reachable by a human
// arm of that skeleton, up to collar/chest adjustment), plus a root push.
TEST(EditRealClips, GoalsMetOutsideUntouchedEdgesSmooth) {
  const auto files = testing::AllMocapFiles();
  ASSERT_FALSE(files.empty()) << "missing " << testing::MocapDir();
  int edited = 0;
  int total = 0;
  int reached = 0;
  for (const auto& path : files) {
    Loaded l(path.string());
    if (!l.roles.Missing().empty() || l.clip.num_frames < 40) continue;
    SCOPED_TRACE(path.filename().string());
    std::mt19937 rng(12345);
    const int n = l.clip.num_frames;
    skeleton::Pose pose;
    ConstraintSet set;
    // Radii of a few tenths of a second: a B-spline bump's first difference at its edge is about
    // 3 d / k^2 (tests/warp), which a human-scale edit over k >= 10 frames keeps below a joint's
    // own motion.
    const int k = std::max(10, std::min(30, n / 6));
    // Three hand constraints, far apart, each to where that hand was a few frames later.
    for (int i = 0; i < 3; ++i) {
      const int m = (i + 1) * n / 4;
      const int source = std::min(n - 1, m + 5);
      const Effector e = i % 2 ? Effector::kLeftHand : Effector::kRightHand;
      skeleton::ComputePose(l.skeleton, l.clip.Frame(source), &pose);
      const int wrist =
          l.roles[e == Effector::kLeftHand ? figure::Role::kLeftWrist : figure::Role::kRightWrist];
      set.constraints.push_back(
          MakeConstraint(i, m, e, pose.p_world[static_cast<std::size_t>(wrist)], false, k));
    }
    const figure::BodyMeasures body = figure::Measure(l.skeleton, l.roles, l.clip.Frame(0));
    Constraint root;
    root.index = 3;
    root.frame = n / 2 + n / 8;
    root.effector = Effector::kRoot;
    root.is_offset = true;
    root.target = body.up * body.height * 0.02;
    root.k = k;
    set.constraints.push_back(root);
    const EditResult r = Edit(l.figure, set, {});
    for (const report::ConstraintRecord& rec : r.report.constraint_records) {
      ++total;
      if (rec.status == "unreachable" || rec.status == "limited") continue;
      ++reached;
      const double arm = body.upper_arm[1] + body.lower_arm[1];
      EXPECT_LE(rec.error, testing::kPositionRel * std::max(arm, body.height))
          << rec.index << " " << rec.status;
    }
    ExpectUntouchedOutsideWindows(l, set, r.values);
    // No new jump at a window edge: each joint's per-frame world movement stays within 1.5x the
    // original clip's largest per-frame movement of that joint, plus 1e-3 x figure height.
    const std::size_t nj = static_cast<std::size_t>(l.skeleton.size());
    std::vector<double> max_step(nj, 0.0);
    skeleton::Pose a, b;
    for (int f = 1; f < n; ++f) {
      skeleton::ComputePose(l.skeleton, l.clip.Frame(f - 1), &a);
      skeleton::ComputePose(l.skeleton, l.clip.Frame(f), &b);
      for (std::size_t j = 0; j < nj; ++j) {
        max_step[j] = std::max(max_step[j], (a.p_world[j] - b.p_world[j]).norm());
      }
    }
    const std::size_t nc = static_cast<std::size_t>(l.clip.num_channels);
    // Edges of the union of the windows: frames where "inside" changes.
    const std::set<int> windows = Windows(set, n);
    for (int edge = 1; edge < n; ++edge) {
      if (windows.count(edge) == windows.count(edge - 1)) continue;
      skeleton::ComputePose(
          l.skeleton,
          std::span<const double>(r.values.data() + static_cast<std::size_t>(edge - 1) * nc, nc),
          &a);
      skeleton::ComputePose(
          l.skeleton,
          std::span<const double>(r.values.data() + static_cast<std::size_t>(edge) * nc, nc), &b);
      for (std::size_t j = 0; j < nj; ++j) {
        EXPECT_LE((a.p_world[j] - b.p_world[j]).norm(), 1.5 * max_step[j] + 1e-3 * body.height)
            << "joint " << l.skeleton.joint(static_cast<int>(j)).name << " edge " << edge;
      }
    }
    ++edited;
  }
  EXPECT_GE(edited, 15);
  // Goals are poses the same hand had 5 frames later: nearly all are within reach and limits.
  EXPECT_GE(reached, total * 9 / 10) << reached << " of " << total;
  std::printf("%d of %d constraints reached on %d clips\n", reached, total, edited);
}

}  // namespace
}  // namespace mwarp::edit
