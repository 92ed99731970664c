// Skeleton and FK on every clip of ../shared/mocap (read where it is, never copied): position
// policy per file, constant bone lengths over all frames, figure height against SOURCES.md, and the
// SetLocalRotation round trip on real frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "load/load.h"
#include "skeleton/skeleton.h"
#include "support/paths.h"
#include "support/tolerances.h"

namespace mwarp::skeleton {
namespace {

namespace fs = std::filesystem;

// What SOURCES.md says about each file (its "up" and "height" columns), and the position policy the
// rules in skeleton.h give for it (see the header for why).
struct Expected {
  int up;         // 1 = Y, 2 = Z
  double height;  // SOURCES.md's height column, file units
  PositionMode root;
  PositionMode others;
};

constexpr PositionMode kAdd = PositionMode::kAdd;
constexpr PositionMode kRep = PositionMode::kReplace;

const std::map<std::string, Expected>& Table() {
  static const std::map<std::string, Expected> table = {
      {"assimp_boxing_toes.bvh", {1, 173.3, kAdd, kAdd}},
      {"bandai1_kick_normal_001.bvh", {1, 141, kAdd, kRep}},
      {"bandai2_raise_up_right_hand_normal_001.bvh", {1, 141, kAdd, kRep}},
      {"bandai2_wave_right_hand_normal_001.bvh", {1, 141, kAdd, kRep}},
      {"bvhtoolbox_walk01_root_offset.bvh", {1, 185.4, kRep, kAdd}},
      {"cmu_01_01_jumps.bvh", {1, 25.7, kAdd, kAdd}},
      {"cmu_01_03_climb_swing.bvh", {1, 25.7, kAdd, kAdd}},
      {"cmu_02_01_walk.bvh", {1, 23.9, kAdd, kAdd}},
      {"cmu_02_02_walk_daz.bvh", {1, 152.7, kAdd, kAdd}},
      {"cmu_05_02_dance_pirouette.bvh", {1, 25.2, kAdd, kAdd}},
      {"cmu_05_20_dance_daz.bvh", {1, 152.7, kAdd, kAdd}},
      {"cmu_05_20_dance_mb.bvh", {1, 25.2, kAdd, kAdd}},
      {"cmu_06_14_basketball_dribble_shoot.bvh", {1, 26.3, kAdd, kAdd}},
      {"cmu_10_01_soccer_kick_cs.bvh", {1, 64.1, kRep, kAdd}},
      {"cmu_131_01_walk_3dsmax.bvh", {1, 24.3, kAdd, kAdd}},
      {"cmu_60_12_salsa_daz_meters.bvh", {1, 1.19, kAdd, kAdd}},
      {"lafan1_resolved_geno_stance.bvh", {1, 166, kRep, kRep}},
      // Root positions are 0 in all 60 frames: nearer the origin than the OFFSET, so kAdd (the
      // BVH reading); the two readings differ by the 0.9 dm OFFSET only.
      {"makehuman_face_poseunits_zup.bvh", {2, 16.7, kAdd, kAdd}},
      {"makehuman_tpose_zup.bvh", {2, 16.6, kRep, kAdd}},
      {"mixamorig_test_freebvh.bvh", {1, 178.4, kAdd, kAdd}},
      {"mocapbank_test_crlf.bvh", {1, 167.3, kAdd, kAdd}},
      {"opencollar_sl_kneel.bvh", {1, 72.0, kAdd, kAdd}},
      {"pybvh_full_precision_frame_time.bvh", {1, 15, kAdd, kAdd}},
      {"pybvh_rotation_first_root.bvh", {1, 36, kAdd, kAdd}},
      {"pybvh_test1_zup_mixed_orders.bvh", {2, 64.0, kAdd, kAdd}},
      {"pybvh_test2_yxz_crlf.bvh", {1, 182.3, kAdd, kAdd}},
      {"threejs_pirouette_2016.bvh", {1, 152.7, kAdd, kAdd}},
  };
  return table;
}

struct Loaded {
  std::string name;
  bvh::Clip clip;
};

const std::vector<Loaded>& Clips() {
  static const std::vector<Loaded> clips = [] {
    std::vector<Loaded> out;
    for (const fs::path& p : testing::AllMocapFiles())
      out.push_back({p.filename().string(), load::ReadClip(p)});
    return out;
  }();
  return clips;
}

// Bounding-box diagonal of joints and End Sites: the "figure size" tolerances scale with.
double Extent(const Skeleton& s, const Pose& pose, int axis = -1) {
  Vec3 lo = Vec3::Constant(1e300);
  Vec3 hi = Vec3::Constant(-1e300);
  for (int j = 0; j < s.size(); ++j) {
    lo = lo.cwiseMin(pose.p_world[static_cast<std::size_t>(j)]);
    hi = hi.cwiseMax(pose.p_world[static_cast<std::size_t>(j)]);
    if (s.joint(j).has_end_site) {
      lo = lo.cwiseMin(pose.EndSite(s, j));
      hi = hi.cwiseMax(pose.EndSite(s, j));
    }
  }
  return axis < 0 ? (hi - lo).norm() : hi[axis] - lo[axis];
}

TEST(RealClips, AllListedFilesArePresent) {
  const auto files = testing::AllMocapFiles();
  EXPECT_EQ(files.size(), Table().size());
  for (const auto& [name, expected] : Table()) {
    EXPECT_TRUE(fs::exists(testing::MocapDir() / name)) << name;
  }
}

TEST(RealClips, PositionPolicyPerFile) {
  ASSERT_FALSE(Clips().empty());
  for (const Loaded& l : Clips()) {
    SCOPED_TRACE(l.name);
    const auto it = Table().find(l.name);
    ASSERT_NE(it, Table().end()) << "not in the test's table";
    const PositionPolicy p = DetectPositionPolicy(l.clip);
    EXPECT_EQ(p.root, it->second.root) << p.reason;
    EXPECT_EQ(p.others, it->second.others) << p.reason;
    EXPECT_FALSE(p.reason.empty());
  }
}

// Bone lengths over all frames. A joint without position channels sits at |OFFSET| from its
// parent in every frame; one with position channels sits at |LocalTranslation| (which may change
// from frame to frame, in either mode: Bandai's Hips carries the body's motion). Tolerance 1e-9 x
// figure size: double FK through <= 30 levels loses ~1e-15 relative per level.
TEST(RealClips, BoneLengthsAreConstantOverAllFrames) {
  ASSERT_FALSE(Clips().empty());
  for (const Loaded& l : Clips()) {
    SCOPED_TRACE(l.name);
    const Skeleton s(l.clip, DetectPositionPolicy(l.clip));
    Pose pose;
    ComputePose(s, l.clip.Frame(0), &pose);
    const double tol = 1e-9 * Extent(s, pose);
    int checked = 0;
    for (int f = 0; f < l.clip.num_frames; ++f) {
      const auto frame = l.clip.Frame(f);
      ComputePose(s, frame, &pose);
      for (int j = 0; j < s.size(); ++j) {
        const Joint& jt = s.joint(j);
        const auto uj = static_cast<std::size_t>(j);
        if (jt.has_end_site) {
          const double d = (pose.EndSite(s, j) - pose.p_world[uj]).norm();
          ASSERT_NEAR(d, jt.end_site_offset.norm(), tol) << jt.name << " End Site, frame " << f;
        }
        if (jt.parent == kNoParent) continue;
        const double d =
            (pose.p_world[uj] - pose.p_world[static_cast<std::size_t>(jt.parent)]).norm();
        const bool has_positions = jt.position_channel[0] >= 0 || jt.position_channel[1] >= 0 ||
                                   jt.position_channel[2] >= 0;
        const double want = has_positions ? s.LocalTranslation(j, frame).norm() : jt.offset.norm();
        ASSERT_NEAR(d, want, tol) << jt.name << " frame " << f;
        ++checked;
      }
    }
    EXPECT_GT(checked, 0);
  }
}

// Where the policy replaces OFFSET on non-root joints (Bandai, Geno), the values are OFFSETs up to
// export noise, so the bones keep their rest length except the motion carriers. Reading them with
// kAdd instead would double them: the test shows the policy is what keeps the figure intact.
TEST(RealClips, ReplacedChildPositionsKeepRestLengths) {
  int files = 0;
  for (const Loaded& l : Clips()) {
    const PositionPolicy policy = DetectPositionPolicy(l.clip);
    if (policy.others != PositionMode::kReplace) continue;
    SCOPED_TRACE(l.name);
    ++files;
    const Skeleton s(l.clip, policy);
    const Skeleton doubled(l.clip, ForcedPolicy(PositionMode::kAdd));
    int near_rest = 0;
    int with_positions = 0;
    for (int j = 0; j < s.size(); ++j) {
      const Joint& jt = s.joint(j);
      if (jt.parent == kNoParent || jt.position_channel[0] < 0) continue;
      ++with_positions;
      const double rest = jt.offset.norm();
      const double replaced = s.LocalTranslation(j, l.clip.Frame(0)).norm();
      // 1e-3 relative: the files print OFFSET-equal values with ~6 significant digits and noise
      // of ~1e-5 units on zero coordinates.
      if (std::abs(replaced - rest) <= 1e-3 * std::max(1.0, rest)) {
        ++near_rest;
        if (rest > 1.0) {
          EXPECT_NEAR(doubled.LocalTranslation(j, l.clip.Frame(0)).norm(), 2 * rest, 1e-3 * rest)
              << jt.name;
        }
      }
    }
    // All but the motion carrier (Bandai: Hips under joint_Root; Geno: none).
    EXPECT_GE(near_rest, with_positions - 1);
  }
  EXPECT_EQ(files, 4);  // three Bandai files and Geno
}

// Figure height: the extent along the file's up axis after FK of frame 0, against SOURCES.md's
// height column (rest pose or frame 0, to the head joint or End Site): within a factor 1.5.
TEST(RealClips, FigureHeightIsPlausible) {
  ASSERT_FALSE(Clips().empty());
  for (const Loaded& l : Clips()) {
    SCOPED_TRACE(l.name);
    const Expected& e = Table().at(l.name);
    const Skeleton s(l.clip, DetectPositionPolicy(l.clip));
    Pose pose;
    ComputePose(s, l.clip.Frame(0), &pose);
    const double up = Extent(s, pose, e.up);
    EXPECT_GT(up, e.height / 1.5) << "up extent " << up;
    EXPECT_LT(up, e.height * 1.5) << "up extent " << up;
    // And the up axis is the longest extent of a standing figure... except in a T-pose, where the
    // arm span rivals the height: check only that it is not the smallest.
    const double other = Extent(s, pose, e.up == 1 ? 2 : 1);
    EXPECT_GT(up, 0.3 * other);
  }
}

// Writing each joint's own LocalRotation back with the frame as reference changes no channel by
// more than 1e-9 degrees, on every frame of every clip (the editor's no-op must be a no-op).
TEST(RealClips, SetLocalRotationRoundTripOnRealFrames) {
  ASSERT_FALSE(Clips().empty());
  for (const Loaded& l : Clips()) {
    SCOPED_TRACE(l.name);
    const Skeleton s(l.clip, DetectPositionPolicy(l.clip));
    std::vector<double> out(static_cast<std::size_t>(l.clip.num_channels));
    int joints_with_order = 0;
    // Every frame of the smaller clips; every 7th of the longer ones keeps the test fast.
    const int stride = l.clip.num_frames > 1000 ? 7 : 1;
    for (int f = 0; f < l.clip.num_frames; f += stride) {
      const auto frame = l.clip.Frame(f);
      std::copy(frame.begin(), frame.end(), out.begin());
      for (int j = 0; j < s.size(); ++j) {
        if (!s.joint(j).euler_order) continue;
        if (f == 0) ++joints_with_order;
        s.SetLocalRotation(j, s.LocalRotation(j, frame), frame, out);
      }
      for (std::size_t c = 0; c < out.size(); ++c) {
        // deg -> rad -> matrix -> rad -> deg costs ~1e-13 deg on angles up to ~1000.
        ASSERT_NEAR(out[c], frame[c], testing::kNoFlipDeg) << "frame " << f << " channel " << c;
      }
    }
    EXPECT_GT(joints_with_order, 0);
  }
}

// FK against an independent composition (Eigen isometries from EulerToMatrix and the policy's
// translation) on real frames, for every joint.
TEST(RealClips, ComputePoseMatchesIndependentComposition) {
  for (const Loaded& l : Clips()) {
    SCOPED_TRACE(l.name);
    const Skeleton s(l.clip, DetectPositionPolicy(l.clip));
    Pose pose;
    const int f = l.clip.num_frames / 2;
    const auto frame = l.clip.Frame(f);
    ComputePose(s, frame, &pose);
    Extent(s, pose);
    const double tol = 1e-9 * Extent(s, pose);
    std::vector<Eigen::Isometry3d> world(static_cast<std::size_t>(s.size()));
    for (int j = 0; j < s.size(); ++j) {
      const Joint& jt = s.joint(j);
      Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
      Vec3 t = jt.offset;
      for (int a = 0; a < 3; ++a) {
        const int c = jt.position_channel[static_cast<std::size_t>(a)];
        if (c < 0) continue;
        const double v = frame[static_cast<std::size_t>(c)];
        t[a] = jt.position_mode == PositionMode::kReplace ? v : t[a] + v;
      }
      local.translation() = t;
      Mat3 r = Mat3::Identity();
      for (const auto& rc : jt.rotation_channels) {
        r = r *
            Eigen::AngleAxisd(frame[static_cast<std::size_t>(rc[1])] * kDegToRad, Vec3::Unit(rc[0]))
                .toRotationMatrix();
      }
      local.linear() = r;
      const auto uj = static_cast<std::size_t>(j);
      world[uj] =
          jt.parent == kNoParent ? local : world[static_cast<std::size_t>(jt.parent)] * local;
      ASSERT_LT((pose.p_world[uj] - world[uj].translation()).norm(), tol) << jt.name;
      ASSERT_LT((pose.world_R_joint[uj] - world[uj].linear()).norm(), 1e-12) << jt.name;
    }
  }
}

// FK of a joint list (every listed joint's parent listed too) equals full FK bit for bit on the
// listed joints and leaves the others as they were.
TEST(RealClips, ComputePoseOfAJointListMatchesFullPoseExactly) {
  for (const Loaded& l : Clips()) {
    SCOPED_TRACE(l.name);
    const Skeleton s(l.clip, DetectPositionPolicy(l.clip));
    // The path from the last joint up to the root, and from the middle one.
    std::vector<int> joints;
    for (int start : {s.size() - 1, s.size() / 2}) {
      for (int j = start; j != kNoParent; j = s.joint(j).parent) joints.push_back(j);
    }
    std::sort(joints.begin(), joints.end());
    joints.erase(std::unique(joints.begin(), joints.end()), joints.end());
    Pose full;
    Pose part;
    const auto frame = l.clip.Frame(l.clip.num_frames / 3);
    ComputePose(s, frame, &full);
    ComputePose(s, l.clip.Frame(0), &part);
    const Pose before = part;
    ComputePose(s, frame, joints, &part);
    for (int j = 0; j < s.size(); ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const bool listed = std::binary_search(joints.begin(), joints.end(), j);
      const Pose& want = listed ? full : before;
      ASSERT_EQ(part.p_world[uj], want.p_world[uj]) << s.joint(j).name;
      ASSERT_EQ(part.world_R_joint[uj], want.world_R_joint[uj]) << s.joint(j).name;
    }
  }
}

// A motion fact from SOURCES.md, found by FK: in CMU 10_01 the figure runs in and the right foot
// rises at about frame 160 (the kick).
TEST(RealClips, Cmu1001RightFootRisesForTheKick) {
  const auto it = std::find_if(Clips().begin(), Clips().end(), [](const Loaded& l) {
    return l.name == "cmu_10_01_soccer_kick_cs.bvh";
  });
  ASSERT_NE(it, Clips().end());
  const Skeleton s(it->clip, DetectPositionPolicy(it->clip));
  const int foot = s.Find("RightAnkle");
  ASSERT_GE(foot, 0);
  Pose pose;
  int highest = -1;
  double best = -1e300;
  for (int f = 0; f < it->clip.num_frames; ++f) {
    ComputePose(s, it->clip.Frame(f), &pose);
    if (pose.p_world[static_cast<std::size_t>(foot)].y() > best) {
      best = pose.p_world[static_cast<std::size_t>(foot)].y();
      highest = f;
    }
  }
  EXPECT_NEAR(highest, 160, 25);
}

}  // namespace
}  // namespace mwarp::skeleton
