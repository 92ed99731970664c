// The position-channel reading (skeleton.h DetectPositionPolicy) on the shared Bandai Namco clips
// whose Hips OFFSET is moved far from the origin in the text, as many clips of the same library
// have it (a zero joint_Root, the Hips OFFSET where the capture started, z = -427 where the shared
// clips have -3): the one moving Hips must not outvote the 20 steady joints, so the reading stays
// "others replace" and the figure keeps the height figure::Measure gives the original.
//
// Truth: under "replace" a joint's OFFSET is not read at all wherever all three position channels
// are present, so the moved clip's FK must equal the original's bit for bit; the doubled reading
// ("add") is measured too, to show the test tells the two apart.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "figure/roles.h"
#include "skeleton/skeleton.h"
#include "support/clips.h"

namespace mwarp::figure {
namespace {

const char* const kBandai[] = {"bandai1_kick_normal_001.bvh",
                               "bandai2_raise_up_right_hand_normal_001.bvh",
                               "bandai2_wave_right_hand_normal_001.bvh"};

// `text` with the OFFSET line of JOINT `joint` replaced by "OFFSET x y z".
std::string MoveOffset(const std::string& text, const std::string& joint, const Vec3& offset) {
  const std::size_t at = text.find("JOINT " + joint);
  EXPECT_NE(at, std::string::npos) << joint;
  const std::size_t begin = text.find("OFFSET", at);
  const std::size_t end = text.find_first_of("\r\n", begin);
  char line[128];
  std::snprintf(line, sizeof line, "OFFSET %.17g %.17g %.17g", offset.x(), offset.y(), offset.z());
  return text.substr(0, begin) + line + text.substr(end);
}

double HeightOf(const bvh::Clip& clip, const skeleton::PositionPolicy& policy) {
  const skeleton::Skeleton s(clip, policy);
  return Measure(s, DetectRoles(s), clip.Frame(0)).height;
}

TEST(PositionPolicy, AHipsOffsetFarFromTheOriginDoesNotOutvoteTheSteadyJoints) {
  // The library's far starts (z = -427 as the issue found), the opposite side, along x, and both.
  const std::vector<Vec3> moves = {{0, 93.9241, -427}, {0, 93.9241, 427},    {-427, 93.9241, -3},
                                   {600, 93.9241, 0},  {300, 93.9241, -800}, {0, 600, -427}};
  for (const char* name : kBandai) {
    const bvh::Clip original = testing::LoadMocap(name);
    const skeleton::PositionPolicy read = skeleton::DetectPositionPolicy(original);
    ASSERT_EQ(read.others, skeleton::PositionMode::kReplace) << name << ": " << read.reason;
    const double height = HeightOf(original, read);
    EXPECT_GT(height, 121) << name;
    EXPECT_LT(height, 151) << name;
    const skeleton::Skeleton s0(original, read);
    for (const Vec3& move : moves) {
      SCOPED_TRACE(std::string(name) + " with Hips OFFSET (" + std::to_string(move.x()) + ", " +
                   std::to_string(move.y()) + ", " + std::to_string(move.z()) + ")");
      const bvh::Clip moved = bvh::Parse(MoveOffset(original.text, "Hips", move), name);
      const skeleton::PositionPolicy p = skeleton::DetectPositionPolicy(moved);
      // The frame-0 votes disagree (the Hips alone nearer the origin): the old unanimity rule
      // read "add" here.
      EXPECT_NE(p.reason.find("1 nearer to the origin"), std::string::npos) << p.reason;
      EXPECT_NE(p.reason.find("not voting: Hips"), std::string::npos) << p.reason;
      EXPECT_EQ(p.root, read.root) << p.reason;
      EXPECT_EQ(p.others, skeleton::PositionMode::kReplace) << p.reason;
      EXPECT_EQ(HeightOf(moved, p), height);
      // Replace does not read the OFFSET of a joint with three position channels: the same FK.
      const skeleton::Skeleton s1(moved, p);
      skeleton::Pose a, b;
      for (int f = 0; f < original.num_frames; f += 17) {
        skeleton::ComputePose(s0, original.Frame(f), &a);
        skeleton::ComputePose(s1, moved.Frame(f), &b);
        ASSERT_EQ(a.p_world, b.p_world) << "frame " << f;
      }
      // The reading the old rule gave doubles every bone.
      EXPECT_GT(HeightOf(moved, skeleton::ForcedPolicy(skeleton::PositionMode::kAdd)),
                1.7 * height);
    }
  }
}

}  // namespace
}  // namespace mwarp::figure
