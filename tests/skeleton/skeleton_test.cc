// Skeleton and forward kinematics on hand-built clips: hand-worked cases, every channel order,
// both position modes, rotations listed before positions, the policy rules, and Set* inverses.
#include "skeleton/skeleton.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "support/tolerances.h"

namespace mwarp::skeleton {
namespace {

using bvh::Channel;

// Tolerances. Hand-worked cases use lengths of order 1..10 and a few products of exactly known
// rotations; double rounding leaves ~1e-15 per entry, so 1e-12 is safe and still catches any wrong
// sign, axis or order (errors of order 1).
constexpr double kTol = 1e-12;

// A tiny builder for bvh::Clip: joints in file order, channels counted as they are added.
struct ClipBuilder {
  bvh::Clip clip;
  int Add(const std::string& name, int parent, Vec3 offset, std::vector<Channel> channels) {
    bvh::Joint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    j.channels = std::move(channels);
    j.first_channel = clip.num_channels;
    clip.num_channels += static_cast<int>(j.channels.size());
    clip.joints.push_back(std::move(j));
    return static_cast<int>(clip.joints.size()) - 1;
  }
  void EndSite(int j, Vec3 offset) {
    clip.joints[static_cast<std::size_t>(j)].has_end_site = true;
    clip.joints[static_cast<std::size_t>(j)].end_site_offset = offset;
  }
  void Frames(std::vector<std::vector<double>> frames) {
    clip.num_frames = static_cast<int>(frames.size());
    clip.declared_frames = clip.num_frames;
    clip.frame_time = 1.0 / 30;
    clip.values.clear();
    for (auto& f : frames) {
      EXPECT_EQ(static_cast<int>(f.size()), clip.num_channels);
      clip.values.insert(clip.values.end(), f.begin(), f.end());
    }
  }
};

const std::vector<Channel> kPosZXY = {Channel::kXpos, Channel::kYpos, Channel::kZpos,
                                      Channel::kZrot, Channel::kXrot, Channel::kYrot};
const std::vector<Channel> kZXY = {Channel::kZrot, Channel::kXrot, Channel::kYrot};

void ExpectNear(const Vec3& got, const Vec3& want, double tol = kTol) {
  EXPECT_LT((got - want).norm(), tol) << "got " << got.transpose() << " want " << want.transpose()
                                      << " |diff| " << (got - want).norm();
}

// Three-joint chain: root at the origin, a 2-long bone along +Y, a 3-long bone along +Y, End Site 1
// along +Y. With root Zrot 90 (turns +Y to -X) and middle Xrot 90 (turns +Y to +Z in the middle's
// frame, which the root has turned about Z, so +Z stays +Z):
//   root   (0,0,0) + (1,2,3) position channels = (1,2,3)
//   mid    root + Rz(90) (0,2,0)            = (1,2,3) + (-2,0,0)   = (-1,2,3)
//   tip    mid + Rz(90) Rx(90) (0,3,0)       = (-1,2,3) + (0,0,3)   = (-1,2,6)
//   end    tip + Rz(90) Rx(90) (0,1,0)       = (-1,2,7)
TEST(ComputePose, HandWorkedThreeJointChain) {
  ClipBuilder b;
  const int root = b.Add("root", kNoParent, Vec3::Zero(), kPosZXY);
  const int mid = b.Add("mid", root, Vec3(0, 2, 0), kZXY);
  const int tip = b.Add("tip", mid, Vec3(0, 3, 0), kZXY);
  b.EndSite(tip, Vec3(0, 1, 0));
  b.Frames({{1, 2, 3, 90, 0, 0, 0, 90, 0, 0, 0, 0}});
  const Skeleton s(b.clip, ForcedPolicy(PositionMode::kAdd));
  ASSERT_EQ(s.size(), 3);
  EXPECT_EQ(s.joint(root).children, std::vector<int>{mid});
  EXPECT_EQ(s.joint(mid).children, std::vector<int>{tip});
  EXPECT_TRUE(s.joint(tip).children.empty());
  EXPECT_EQ(s.Find("tip"), tip);
  EXPECT_EQ(s.Find("nope"), -1);

  Pose pose;
  ComputePose(s, b.clip.Frame(0), &pose);
  ExpectNear(pose.p_world[0], Vec3(1, 2, 3));
  ExpectNear(pose.p_world[1], Vec3(-1, 2, 3));
  ExpectNear(pose.p_world[2], Vec3(-1, 2, 6));
  ExpectNear(pose.EndSite(s, tip), Vec3(-1, 2, 7));
  // Orientation of the tip: Rz(90) Rx(90) maps x -> y, y -> z, z -> x.
  const Mat3& r = pose.world_R_joint[2];
  ExpectNear(r * Vec3::UnitX(), Vec3::UnitY());
  ExpectNear(r * Vec3::UnitY(), Vec3::UnitZ());
}

TEST(Skeleton, ChannelLayoutAndEulerOrders) {
  ClipBuilder b;
  const int root = b.Add("root", kNoParent, Vec3(0, 1, 0),
                         {Channel::kZrot, Channel::kXrot, Channel::kYrot, Channel::kXpos,
                          Channel::kYpos, Channel::kZpos});
  const int two = b.Add("two", root, Vec3(1, 0, 0), {Channel::kXrot, Channel::kZrot});
  const int dup =
      b.Add("dup", two, Vec3(1, 0, 0), {Channel::kXrot, Channel::kYrot, Channel::kXrot});
  const int none = b.Add("none", dup, Vec3(1, 0, 0), {});
  const int ypos = b.Add("ypos", none, Vec3(1, 0, 0),
                         {Channel::kYpos, Channel::kYrot, Channel::kXrot, Channel::kZrot});
  b.Frames({std::vector<double>(static_cast<std::size_t>(b.clip.num_channels), 0.0)});
  const Skeleton s(b.clip, ForcedPolicy(PositionMode::kReplace));
  EXPECT_EQ(s.num_channels(), 6 + 2 + 3 + 0 + 4);
  EXPECT_EQ(s.joint(root).position_channel, (std::array<int, 3>{3, 4, 5}));
  ASSERT_EQ(s.joint(root).rotation_channels.size(), 3u);
  EXPECT_EQ(s.joint(root).rotation_channels[0], (std::array<int, 2>{2, 0}));
  EXPECT_EQ(s.joint(root).euler_order->ToString(), "ZXY");
  EXPECT_FALSE(s.joint(two).euler_order.has_value());  // only two axes
  EXPECT_FALSE(s.joint(dup).euler_order.has_value());  // X twice
  EXPECT_FALSE(s.joint(none).euler_order.has_value());
  EXPECT_EQ(s.joint(ypos).euler_order->ToString(), "YXZ");
  EXPECT_EQ(s.joint(ypos).position_channel, (std::array<int, 3>{-1, 11, -1}));
  EXPECT_EQ(s.joint(root).position_mode, PositionMode::kReplace);
  EXPECT_EQ(s.joint(ypos).position_mode, PositionMode::kReplace);
}

// Every one of the six orders: FK of a one-joint child equals OFFSET-translated rotation of the
// matrix built independently with Eigen::AngleAxisd in the listed order.
TEST(ComputePose, EveryChannelOrderMatchesAngleAxisProducts) {
  const std::vector<std::vector<Channel>> orders = {
      {Channel::kXrot, Channel::kYrot, Channel::kZrot},
      {Channel::kXrot, Channel::kZrot, Channel::kYrot},
      {Channel::kYrot, Channel::kXrot, Channel::kZrot},
      {Channel::kYrot, Channel::kZrot, Channel::kXrot},
      {Channel::kZrot, Channel::kXrot, Channel::kYrot},
      {Channel::kZrot, Channel::kYrot, Channel::kXrot}};
  const double deg[3] = {31.0, -47.0, 113.0};
  for (const auto& order : orders) {
    ClipBuilder b;
    const int root = b.Add("root", kNoParent, Vec3(0.5, -1, 2), order);
    const int child = b.Add("child", root, Vec3(1, 2, 3), order);
    b.EndSite(child, Vec3(0, 0, 4));
    b.Frames({{deg[0], deg[1], deg[2], deg[2], deg[0], deg[1]}});
    const Skeleton s(b.clip, ForcedPolicy(PositionMode::kAdd));
    Mat3 r_root = Mat3::Identity();
    Mat3 r_child = Mat3::Identity();
    for (int k = 0; k < 3; ++k) {
      const Vec3 axis = Vec3::Unit(bvh::AxisOf(order[static_cast<std::size_t>(k)]));
      r_root *= Eigen::AngleAxisd(deg[k] * kDegToRad, axis).toRotationMatrix();
      r_child *= Eigen::AngleAxisd(deg[(k + 2) % 3] * kDegToRad, axis).toRotationMatrix();
    }
    Pose pose;
    ComputePose(s, b.clip.Frame(0), &pose);
    const std::string name = s.joint(root).euler_order->ToString();
    SCOPED_TRACE(name);
    EXPECT_LT((pose.world_R_joint[0] - r_root).norm(), kTol);
    EXPECT_LT((pose.world_R_joint[1] - r_root * r_child).norm(), kTol);
    ExpectNear(pose.p_world[0], Vec3(0.5, -1, 2));
    ExpectNear(pose.p_world[1], Vec3(0.5, -1, 2) + r_root * Vec3(1, 2, 3));
    ExpectNear(pose.EndSite(s, child), pose.p_world[1] + r_root * r_child * Vec3(0, 0, 4));
    EXPECT_LT((s.LocalRotation(child, b.clip.Frame(0)) - r_child).norm(), kTol);
    EXPECT_LT((s.LocalRotation(child, b.clip.Frame(0)) -
               EulerToMatrix(*s.joint(child).euler_order, Vec3(deg[2], deg[0], deg[1]) * kDegToRad))
                  .norm(),
              kTol);
  }
}

// Position channels in both modes, on the root and on a child, including a missing axis.
TEST(ComputePose, PositionChannelsAddAndReplace) {
  ClipBuilder b;
  const int root = b.Add("root", kNoParent, Vec3(10, 20, 30), kPosZXY);
  // Child with X and Z position channels only (Y missing), no rotation.
  const int child = b.Add("child", root, Vec3(1, 2, 3), {Channel::kZpos, Channel::kXpos});
  b.Frames({{4, 5, 6, 0, 0, 0, /*z*/ 7, /*x*/ 8}});

  const Skeleton add(b.clip, ForcedPolicy(PositionMode::kAdd));
  Pose pose;
  ComputePose(add, b.clip.Frame(0), &pose);
  ExpectNear(add.LocalTranslation(root, b.clip.Frame(0)), Vec3(14, 25, 36));
  ExpectNear(add.LocalTranslation(child, b.clip.Frame(0)), Vec3(1 + 8, 2, 3 + 7));
  ExpectNear(pose.p_world[0], Vec3(14, 25, 36));
  ExpectNear(pose.p_world[1], Vec3(14 + 9, 25 + 2, 36 + 10));

  const Skeleton replace(b.clip, ForcedPolicy(PositionMode::kReplace));
  ComputePose(replace, b.clip.Frame(0), &pose);
  ExpectNear(replace.LocalTranslation(root, b.clip.Frame(0)), Vec3(4, 5, 6));
  // The missing Y keeps the OFFSET's coordinate.
  ExpectNear(replace.LocalTranslation(child, b.clip.Frame(0)), Vec3(8, 2, 7));
  ExpectNear(pose.p_world[0], Vec3(4, 5, 6));
  ExpectNear(pose.p_world[1], Vec3(12, 7, 13));

  // Mixed: root replace, others add.
  PositionPolicy mixed;
  mixed.root = PositionMode::kReplace;
  mixed.others = PositionMode::kAdd;
  const Skeleton m(b.clip, mixed);
  ComputePose(m, b.clip.Frame(0), &pose);
  ExpectNear(pose.p_world[1], Vec3(4 + 9, 5 + 2, 6 + 10));
}

// The translation comes first whatever the listing order: a root listing rotations before
// positions is still Translate(t) * R (three.js, Blender).
TEST(ComputePose, RotationsListedBeforePositions) {
  ClipBuilder b;
  const int root = b.Add("root", kNoParent, Vec3::Zero(),
                         {Channel::kZrot, Channel::kXrot, Channel::kYrot, Channel::kXpos,
                          Channel::kYpos, Channel::kZpos});
  b.Add("child", root, Vec3(0, 2, 0), {});
  b.Frames({{90, 0, 0, 10, 50, -20}});
  const Skeleton s(b.clip, ForcedPolicy(PositionMode::kAdd));
  Pose pose;
  ComputePose(s, b.clip.Frame(0), &pose);
  ExpectNear(pose.p_world[0], Vec3(10, 50, -20));      // not rotated by Rz(90)
  ExpectNear(pose.p_world[1], Vec3(10 - 2, 50, -20));  // Rz(90) turns (0,2,0) into (-2,0,0)
}

TEST(ComputePose, ReusedPoseDoesNotReallocateAndSeveralRoots) {
  ClipBuilder b;
  const int r1 = b.Add("r1", kNoParent, Vec3(1, 0, 0), kZXY);
  b.Add("c1", r1, Vec3(0, 1, 0), kZXY);
  b.Add("r2", kNoParent, Vec3(-1, 0, 0), kZXY);  // a second ROOT: its parent is the world
  b.Frames({{0, 0, 0, 0, 0, 0, 0, 0, 0}, {90, 0, 0, 0, 0, 0, 0, 0, 0}});
  const Skeleton s(b.clip, ForcedPolicy(PositionMode::kAdd));
  Pose pose;
  ComputePose(s, b.clip.Frame(0), &pose);
  const Vec3* p_data = pose.p_world.data();
  const Mat3* r_data = pose.world_R_joint.data();
  ComputePose(s, b.clip.Frame(1), &pose);
  EXPECT_EQ(pose.p_world.data(), p_data);
  EXPECT_EQ(pose.world_R_joint.data(), r_data);
  ExpectNear(pose.p_world[1], Vec3(0, 0, 0));  // (1,0,0) + Rz(90)(0,1,0)
  ExpectNear(pose.p_world[2], Vec3(-1, 0, 0));
}

TEST(Skeleton, SetLocalRotationRoundTripsAndFollowsTheReference) {
  ClipBuilder b;
  const int root = b.Add("root", kNoParent, Vec3::Zero(), kZXY);
  b.Frames({{350, 100, -200}});  // beyond +-180 and on the alternative branch (|x| > 90)
  const Skeleton s(b.clip, ForcedPolicy(PositionMode::kAdd));
  const auto frame0 = b.clip.Frame(0);
  std::vector<double> out(3, 0.0);
  s.SetLocalRotation(root, s.LocalRotation(root, frame0), frame0, out);
  // Conversion deg -> rad -> matrix -> rad -> deg on angles of a few hundred degrees.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(out[static_cast<std::size_t>(k)], frame0[static_cast<std::size_t>(k)],
                testing::kNoFlipDeg);
  }

  // A rotation 1 degree about local X further: angles stay on the reference's branch and wraps.
  // The middle angle is 10 degrees from gimbal lock, where a 1-degree turn can move the outer
  // angles by up to 1 / sin(10 deg) ~ 5.8 degrees; 10 degrees still rules out any branch flip
  // (~180) or wrap (360).
  const Mat3 turned = s.LocalRotation(root, frame0) * AxisRotation(0, kDegToRad);
  s.SetLocalRotation(root, turned, frame0, out);
  EXPECT_LT((s.LocalRotation(root, out) - turned).norm(), kTol);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(out[static_cast<std::size_t>(k)], frame0[static_cast<std::size_t>(k)], 10.0);
}

TEST(Skeleton, SetLocalTranslationInvertsLocalTranslation) {
  ClipBuilder b;
  const int root = b.Add("root", kNoParent, Vec3(1, 2, 3), kPosZXY);
  const int child = b.Add("child", root, Vec3(4, 5, 6), {Channel::kYpos, Channel::kXrot});
  b.Frames({{0, 0, 0, 0, 0, 0, 0, 0}});
  for (PositionMode mode : {PositionMode::kAdd, PositionMode::kReplace}) {
    const Skeleton s(b.clip, ForcedPolicy(mode));
    std::vector<double> frame(b.clip.values);
    s.SetLocalTranslation(root, Vec3(-7, 8, 9.5), frame);
    ExpectNear(s.LocalTranslation(root, frame), Vec3(-7, 8, 9.5));
    // Only Y has a channel on the child: X and Z stay at the OFFSET.
    s.SetLocalTranslation(child, Vec3(100, -3, 100), frame);
    ExpectNear(s.LocalTranslation(child, frame), Vec3(4, -3, 6));
    EXPECT_EQ(frame[7], 0.0);  // the rotation channel is untouched
    EXPECT_DOUBLE_EQ(frame[6], mode == PositionMode::kAdd ? -8.0 : -3.0);
  }
}

// Random poses: FK through ComputePose agrees with composing LocalTranslation/LocalRotation by
// hand.
TEST(ComputePose, AgreesWithComposedLocalTransforms) {
  ClipBuilder b;
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::vector<std::vector<Channel>> layouts = {
      kPosZXY,
      kZXY,
      {Channel::kYrot, Channel::kZrot, Channel::kXrot},
      {Channel::kXrot},
      {Channel::kXpos, Channel::kZrot, Channel::kYpos, Channel::kXrot, Channel::kZpos,
       Channel::kYrot}};
  b.Add("j0", kNoParent, Vec3(u(rng), u(rng), u(rng)), kPosZXY);
  for (int i = 1; i < 30; ++i) {
    std::uniform_int_distribution<int> parent(0, i - 1);
    std::string name = "j";  // built in two steps: GCC 12 warns (-Wrestrict) on "j" + to_string
    name += std::to_string(i);
    b.Add(name, parent(rng), Vec3(u(rng), u(rng), u(rng)),
          layouts[static_cast<std::size_t>(i) % layouts.size()]);
  }
  std::vector<double> f(static_cast<std::size_t>(b.clip.num_channels));
  for (double& v : f) v = 400 * u(rng);
  b.Frames({f});
  for (PositionMode mode : {PositionMode::kAdd, PositionMode::kReplace}) {
    const Skeleton s(b.clip, ForcedPolicy(mode));
    Pose pose;
    ComputePose(s, f, &pose);
    std::vector<Eigen::Isometry3d> world(static_cast<std::size_t>(s.size()));
    for (int j = 0; j < s.size(); ++j) {
      Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
      local.translation() = s.LocalTranslation(j, f);
      local.linear() = s.LocalRotation(j, f);
      const int p = s.joint(j).parent;
      world[static_cast<std::size_t>(j)] =
          p == kNoParent ? local : world[static_cast<std::size_t>(p)] * local;
      // 1e-12: at most 30 chained products of unit-length bones.
      ExpectNear(pose.p_world[static_cast<std::size_t>(j)],
                 world[static_cast<std::size_t>(j)].translation());
      EXPECT_LT((pose.world_R_joint[static_cast<std::size_t>(j)] -
                 world[static_cast<std::size_t>(j)].linear())
                    .norm(),
                kTol);
    }
  }
}

// Policy rules on small hand-built clips shaped like the real cases.
TEST(DetectPositionPolicy, RootOffsetWithAbsolutePositionsIsReplace) {
  ClipBuilder b;
  const int root = b.Add("Hips", kNoParent, Vec3(0, 103.5, 0), kPosZXY);
  b.Add("Spine", root, Vec3(0, 10, 0), kZXY);
  // Hip height ~103 in the channels, walking along Z far away: still nearer the OFFSET.
  b.Frames({{0, 103.5, 0, 0, 0, 0, 0, 0, 0}, {5, 101, 800, 0, 0, 0, 0, 0, 0}});
  const PositionPolicy p = DetectPositionPolicy(b.clip);
  EXPECT_EQ(p.root, PositionMode::kReplace);
  EXPECT_EQ(p.others, PositionMode::kAdd);
  EXPECT_NE(p.reason.find("root: position channels replace OFFSET"), std::string::npos) << p.reason;
  EXPECT_NE(p.reason.find("other joints: no position channels"), std::string::npos) << p.reason;
}

TEST(DetectPositionPolicy, TravelAlongTheGroundDoesNotHideAbsoluteHeight) {
  // Shaped like CMU 10_01: OFFSET (-6, 38, 32), the hips stay at height ~38 while the figure runs
  // 90 units along Z. In plain 3D distance the mean (10, 38, -15) is nearer the origin; weighted
  // by each axis's variance the steady height decides: absolute positions.
  ClipBuilder b;
  b.Add("Hips", kNoParent, Vec3(-6, 38, 32), kPosZXY);
  std::vector<std::vector<double>> frames;
  for (int f = 0; f <= 30; ++f) {
    frames.push_back({10 + 0.3 * (f - 15), 38 + 0.5 * std::sin(f), 30 - 3.0 * f, 0, 0, 0});
  }
  b.Frames(frames);
  const PositionPolicy p = DetectPositionPolicy(b.clip);
  EXPECT_EQ(p.root, PositionMode::kReplace) << p.reason;
  // Adding would have put the hips at ~76, twice the height.
  const Skeleton s(b.clip, p);
  EXPECT_NEAR(s.LocalTranslation(0, b.clip.Frame(0)).y(), 38, 1e-12);
}

TEST(DetectPositionPolicy, ZeroRootOffsetIsAdd) {
  ClipBuilder b;
  b.Add("Hips", kNoParent, Vec3::Zero(), kPosZXY);
  b.Frames({{1, 17, 3, 0, 0, 0}});
  const PositionPolicy p = DetectPositionPolicy(b.clip);
  EXPECT_EQ(p.root, PositionMode::kAdd);
  EXPECT_NE(p.reason.find("zero OFFSET"), std::string::npos) << p.reason;
}

TEST(DetectPositionPolicy, RootValuesNearOriginIsAdd) {
  ClipBuilder b;
  b.Add("root", kNoParent, Vec3(0, 6, 6), kPosZXY);
  b.Frames({{0, 0, 0, 0, 0, 0}, {0.5, 0.1, 0, 0, 0, 0}});
  EXPECT_EQ(DetectPositionPolicy(b.clip).root, PositionMode::kAdd);
}

TEST(DetectPositionPolicy, ChildValuesEqualToOffsetsIsReplace) {
  ClipBuilder b;
  const int root = b.Add("joint_Root", kNoParent, Vec3::Zero(), kPosZXY);
  const int hips = b.Add("Hips", root, Vec3(0, 93.9, -3), kPosZXY);
  b.Add("Spine", hips, Vec3(15.7357, 0, 0), kPosZXY);
  // Hips carries the motion (86.6 high, not its 93.9 OFFSET), Spine equals its OFFSET to 1e-5.
  b.Frames({{0, 0, 0, 0, 0, 0, -4.5, 86.6, -1.6, 0, 0, 0, 15.7357, 5e-6, -5e-7, 0, 0, 0}});
  const PositionPolicy p = DetectPositionPolicy(b.clip);
  EXPECT_EQ(p.root, PositionMode::kAdd);
  EXPECT_EQ(p.others, PositionMode::kReplace);
  EXPECT_NE(p.reason.find("2 of 2 non-root joints"), std::string::npos) << p.reason;
}

TEST(DetectPositionPolicy, ChildZeroValuesUnderOffsetsIsAdd) {
  ClipBuilder b;
  const int root = b.Add("root", kNoParent, Vec3::Zero(), kPosZXY);
  const int a = b.Add("a", root, Vec3(0, 1, 0), kPosZXY);
  b.Add("b", a, Vec3(0, 0, 0), kPosZXY);  // zero OFFSET and zero values: no evidence either way
  b.Frames({std::vector<double>(18, 0.0)});
  const PositionPolicy p = DetectPositionPolicy(b.clip);
  EXPECT_EQ(p.others, PositionMode::kAdd);
  EXPECT_NE(p.reason.find("0 of 2"), std::string::npos) << p.reason;
  EXPECT_NE(p.reason.find("1 nearer to the origin"), std::string::npos) << p.reason;
}

TEST(ForcedPolicy, SetsBothAndSaysSo) {
  const PositionPolicy p = ForcedPolicy(PositionMode::kReplace);
  EXPECT_EQ(p.root, PositionMode::kReplace);
  EXPECT_EQ(p.others, PositionMode::kReplace);
  EXPECT_NE(p.reason.find("--position-channels replace"), std::string::npos);
  EXPECT_NE(ForcedPolicy(PositionMode::kAdd).reason.find("--position-channels add"),
            std::string::npos);
}

}  // namespace
}  // namespace mwarp::skeleton
