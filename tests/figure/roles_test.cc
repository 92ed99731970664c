// Role detection, overrides, roles files and body measures.
//
// Truth: the expected role maps are the "joint roles" column of ../shared/mocap/SOURCES.md, written
// out per file below (chest = the joint the collars hang from). Synthetic skeletons have lengths
// chosen by hand, so their measures are known exactly.
#include "figure/roles.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "core/error.h"
#include "skeleton/skeleton.h"
#include "support/clips.h"
#include "support/paths.h"

namespace mwarp::figure {
namespace {

using Names = std::array<std::string, kNumRoles>;

struct Loaded {
  bvh::Clip clip;
  skeleton::Skeleton skel;
  explicit Loaded(bvh::Clip c)
      : clip(std::move(c)), skel(clip, skeleton::DetectPositionPolicy(clip)) {}
};

Loaded LoadMocap(const std::string& name) { return Loaded(testing::LoadMocap(name)); }

Loaded FromText(const std::string& text) { return Loaded(bvh::Parse(text, "test.bvh")); }

// Role order: hips chest neck head, left collar shoulder elbow wrist, right collar shoulder elbow
// wrist, left hip knee ankle, right hip knee ankle.
Names CmuMb(const std::string& chest, const std::string& prefix = "") {
  Names n = {"Hips",        chest,      "Neck",          "Head",       "LeftShoulder", "LeftArm",
             "LeftForeArm", "LeftHand", "RightShoulder", "RightArm",   "RightForeArm", "RightHand",
             "LeftUpLeg",   "LeftLeg",  "LeftFoot",      "RightUpLeg", "RightLeg",     "RightFoot"};
  if (!prefix.empty()) {
    for (std::string& s : n) s = prefix + s;
  }
  return n;
}
Names Biovision(const std::string& chest) {
  return {"Hips",      chest,       "Neck",        "Head",          "LeftCollar", "LeftShoulder",
          "LeftElbow", "LeftWrist", "RightCollar", "RightShoulder", "RightElbow", "RightWrist",
          "LeftHip",   "LeftKnee",  "LeftAnkle",   "RightHip",      "RightKnee",  "RightAnkle"};
}
Names Daz() {
  return {"hip",      "chest", "neck",    "head",   "lCollar",  "lShldr",
          "lForeArm", "lHand", "rCollar", "rShldr", "rForeArm", "rHand",
          "lThigh",   "lShin", "lFoot",   "rThigh", "rShin",    "rFoot"};
}
Names Bandai() {
  return {"Hips",       "Chest",      "Neck",       "Head",       "Shoulder_L", "UpperArm_L",
          "LowerArm_L", "Hand_L",     "Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R",
          "UpperLeg_L", "LowerLeg_L", "Foot_L",     "UpperLeg_R", "LowerLeg_R", "Foot_R"};
}
Names MakeHuman() {
  return {"root",         "spine01",      "neck01",       "head",         "clavicle.L",
          "upperarm01.L", "lowerarm01.L", "wrist.L",      "clavicle.R",   "upperarm01.R",
          "lowerarm01.R", "wrist.R",      "upperleg01.L", "lowerleg01.L", "foot.L",
          "upperleg01.R", "lowerleg01.R", "foot.R"};
}

// SOURCES.md, "joint roles" column. cmu_131_01 lists "neck=lowerneck+Neck": we map the joint named
// exactly Neck (the one the head hangs from); lowerneck is an extra joint left as it is.
const std::map<std::string, Names>& ExpectedMaps() {
  static const std::map<std::string, Names> m = {
      {"assimp_boxing_toes.bvh", Biovision("Chest")},
      {"bandai1_kick_normal_001.bvh", Bandai()},
      {"bandai2_raise_up_right_hand_normal_001.bvh", Bandai()},
      {"bandai2_wave_right_hand_normal_001.bvh", Bandai()},
      {"bvhtoolbox_walk01_root_offset.bvh", CmuMb("Spine1")},
      {"cmu_01_01_jumps.bvh", CmuMb("Spine1")},
      {"cmu_01_03_climb_swing.bvh", CmuMb("Spine1")},
      {"cmu_02_01_walk.bvh", CmuMb("Spine1")},
      {"cmu_02_02_walk_daz.bvh", Daz()},
      {"cmu_05_02_dance_pirouette.bvh", CmuMb("Spine1")},
      {"cmu_05_20_dance_daz.bvh", Daz()},
      {"cmu_05_20_dance_mb.bvh", CmuMb("Spine1")},
      {"cmu_06_14_basketball_dribble_shoot.bvh", CmuMb("Spine1")},
      {"cmu_10_01_soccer_kick_cs.bvh", Biovision("CS_BVH")},
      {"cmu_131_01_walk_3dsmax.bvh", Biovision("Chest2")},
      {"cmu_60_12_salsa_daz_meters.bvh", Daz()},
      {"lafan1_resolved_geno_stance.bvh", CmuMb("Spine3")},
      {"makehuman_face_poseunits_zup.bvh", MakeHuman()},
      {"makehuman_tpose_zup.bvh", MakeHuman()},
      {"mixamorig_test_freebvh.bvh", CmuMb("Spine2", "mixamorig:")},
      {"mocapbank_test_crlf.bvh", Biovision("Chest2")},
      {"opencollar_sl_kneel.bvh", Daz()},
      {"pybvh_test1_zup_mixed_orders.bvh", CmuMb("Spine3")},
      {"pybvh_test2_yxz_crlf.bvh", Biovision("Chest4")},
      {"threejs_pirouette_2016.bvh", Daz()},
  };
  return m;
}

// SOURCES.md "up" and "height" columns.
struct UpHeight {
  const char* up;
  double height;
};
const std::map<std::string, UpHeight>& ExpectedUpHeight() {
  static const std::map<std::string, UpHeight> m = {
      {"assimp_boxing_toes.bvh", {"+Y", 173.3}},
      {"bandai1_kick_normal_001.bvh", {"+Y", 141}},
      {"bandai2_raise_up_right_hand_normal_001.bvh", {"+Y", 141}},
      {"bandai2_wave_right_hand_normal_001.bvh", {"+Y", 141}},
      {"bvhtoolbox_walk01_root_offset.bvh", {"+Y", 185.4}},
      {"cmu_01_01_jumps.bvh", {"+Y", 25.7}},
      {"cmu_01_03_climb_swing.bvh", {"+Y", 25.7}},
      {"cmu_02_01_walk.bvh", {"+Y", 23.9}},
      {"cmu_02_02_walk_daz.bvh", {"+Y", 152.7}},
      {"cmu_05_02_dance_pirouette.bvh", {"+Y", 25.2}},
      {"cmu_05_20_dance_daz.bvh", {"+Y", 152.7}},
      {"cmu_05_20_dance_mb.bvh", {"+Y", 25.2}},
      {"cmu_06_14_basketball_dribble_shoot.bvh", {"+Y", 26.3}},
      {"cmu_10_01_soccer_kick_cs.bvh", {"+Y", 64.1}},
      {"cmu_131_01_walk_3dsmax.bvh", {"+Y", 24.3}},
      {"cmu_60_12_salsa_daz_meters.bvh", {"+Y", 1.19}},
      {"lafan1_resolved_geno_stance.bvh", {"+Y", 166}},
      {"makehuman_face_poseunits_zup.bvh", {"+Z", 16.7}},
      {"makehuman_tpose_zup.bvh", {"+Z", 16.6}},
      {"mixamorig_test_freebvh.bvh", {"+Y", 178.4}},
      {"mocapbank_test_crlf.bvh", {"+Y", 167.3}},
      {"opencollar_sl_kneel.bvh", {"+Y", 72.0}},
      {"pybvh_test1_zup_mixed_orders.bvh", {"+Z", 64.0}},
      {"pybvh_test2_yxz_crlf.bvh", {"+Y", 182.3}},
      {"threejs_pirouette_2016.bvh", {"+Y", 152.7}},
  };
  return m;
}

std::string MapToString(const skeleton::Skeleton& s, const RoleMap& map) {
  std::string out;
  for (int i = 0; i < kNumRoles; ++i) {
    const Role r = static_cast<Role>(i);
    out += std::string(RoleKey(r)) + "=" + (map[r] >= 0 ? s.joint(map[r]).name : "-") + " ";
  }
  return out;
}

TEST(Roles, KeysRoundTrip) {
  const std::vector<std::string> keys = {
      "hips",       "chest",      "neck",         "head",           "left_collar", "left_shoulder",
      "left_elbow", "left_wrist", "right_collar", "right_shoulder", "right_elbow", "right_wrist",
      "left_hip",   "left_knee",  "left_ankle",   "right_hip",      "right_knee",  "right_ankle"};
  ASSERT_EQ(keys.size(), static_cast<std::size_t>(kNumRoles));
  for (int i = 0; i < kNumRoles; ++i) {
    EXPECT_EQ(RoleKey(static_cast<Role>(i)), keys[static_cast<std::size_t>(i)]);
    EXPECT_EQ(RoleFromKey(keys[static_cast<std::size_t>(i)]), static_cast<Role>(i));
  }
  EXPECT_FALSE(RoleFromKey("right_hand").has_value());
  EXPECT_FALSE(RoleFromKey("Hips").has_value());
}

TEST(Roles, EveryHumanClipInSharedMocapMapsAsSourcesSays) {
  // Every human clip of the folder is listed: a new file there must be added here.
  std::vector<std::string> on_disk;
  for (const std::filesystem::path& p : testing::AllMocapFiles()) {
    on_disk.push_back(p.filename().string());
  }
  ASSERT_FALSE(on_disk.empty()) << "no clips in " << testing::MocapDir();
  for (const std::string& f : on_disk) {
    const bool synthetic = f.rfind("pybvh_rotation_first_root", 0) == 0 ||
                           f.rfind("pybvh_full_precision_frame_time", 0) == 0;
    EXPECT_TRUE(synthetic || ExpectedMaps().count(f) == 1) << f << " has no expected role map";
  }
  for (const auto& [file, names] : ExpectedMaps()) {
    SCOPED_TRACE(file);
    const Loaded l = LoadMocap(file);
    const RoleMap map = DetectRoles(l.skel);
    EXPECT_TRUE(map.Missing().empty()) << MapToString(l.skel, map);
    for (int i = 0; i < kNumRoles; ++i) {
      const Role r = static_cast<Role>(i);
      const std::string got = map[r] >= 0 ? l.skel.joint(map[r]).name : "(unmapped)";
      EXPECT_EQ(got, names[static_cast<std::size_t>(i)]) << "role " << RoleKey(r);
      EXPECT_FALSE(map.overridden[static_cast<std::size_t>(i)]);
    }
  }
}

TEST(Roles, SyntheticFixturesReportTheirMissingRoles) {
  {
    // Hips -> Spine -> Head, Hips -> LeftLeg (a knee-named joint without thigh or foot).
    const Loaded l = LoadMocap("pybvh_rotation_first_root.bvh");
    const RoleMap map = DetectRoles(l.skel);
    EXPECT_EQ(l.skel.joint(map[Role::kHips]).name, "Hips");
    EXPECT_EQ(l.skel.joint(map[Role::kChest]).name, "Spine");
    EXPECT_EQ(l.skel.joint(map[Role::kHead]).name, "Head");
    ASSERT_GE(map[Role::kLeftKnee], 0);
    EXPECT_EQ(l.skel.joint(map[Role::kLeftKnee]).name, "LeftLeg");
    const std::vector<Role> expected = {
        Role::kNeck,       Role::kLeftCollar,  Role::kLeftShoulder,  Role::kLeftElbow,
        Role::kLeftWrist,  Role::kRightCollar, Role::kRightShoulder, Role::kRightElbow,
        Role::kRightWrist, Role::kLeftHip,     Role::kLeftAnkle,     Role::kRightHip,
        Role::kRightKnee,  Role::kRightAnkle};
    EXPECT_EQ(map.Missing(), expected) << MapToString(l.skel, map);
  }
  {
    const Loaded l = LoadMocap("pybvh_full_precision_frame_time.bvh");
    const RoleMap map = DetectRoles(l.skel);
    EXPECT_EQ(l.skel.joint(map[Role::kHips]).name, "Hips");
    EXPECT_EQ(l.skel.joint(map[Role::kHead]).name, "Head");
    const std::vector<Role> missing = map.Missing();
    EXPECT_EQ(missing.size(), 16u) << MapToString(l.skel, map);
    EXPECT_EQ(std::count(missing.begin(), missing.end(), Role::kHips), 0);
    EXPECT_EQ(std::count(missing.begin(), missing.end(), Role::kHead), 0);
  }
}

// A T-pose with the paper's joint names, Y up, lengths chosen so every measure is known:
// upper arm 30, lower arm 25, upper leg 45, lower leg 42; lowest point the ankles' End Sites
// (y = 100 - 10 - 45 - 42 - 8 = -5), highest the head's End Site (100 + 20 + 30 + 10 + 18 = 178).
std::string ReplaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

constexpr int kPaperChannels = 6 + 3 * 3 + 2 * 4 * 3 + 2 * 3 * 3;

// A T-pose with the paper's joint names, Y up, lengths chosen so every measure is known:
// upper arm 30, lower arm 25, upper leg 45, lower leg 42; lowest point the ankles' End Sites
// (y = 100 - 10 - 45 - 42 - 8 = -5), highest the head's End Site (100 + 20 + 30 + 10 + 18 = 178).
std::string PaperSkeleton(const std::string& frame_values = "") {
  const std::string arm = R"(
    JOINT SIDECollar
    {
      OFFSET SGN5 5 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT SIDEShoulder
      {
        OFFSET SGN15 0 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT SIDEElbow
        {
          OFFSET SGN30 0 0
          CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT SIDEWrist
          {
            OFFSET SGN25 0 0
            CHANNELS 3 Zrotation Xrotation Yrotation
            End Site
            {
              OFFSET SGN8 0 0
            }
          }
        }
      }
    })";
  const std::string leg = R"(
  JOINT SIDEHip
  {
    OFFSET SGN9 -10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT SIDEKnee
    {
      OFFSET 0 -45 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT SIDEAnkle
      {
        OFFSET 0 -42 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        End Site
        {
          OFFSET 0 -8 5
        }
      }
    }
  })";
  auto side = [](const std::string& t, const std::string& letter, const std::string& sign) {
    return ReplaceAll(ReplaceAll(t, "SIDE", letter), "SGN", sign);
  };
  std::string text =
      "HIERARCHY\nROOT Hip\n{\n  OFFSET 0 100 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT Chest\n  {\n    OFFSET 0 20 0\n"
      "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    JOINT Neck\n    {\n      OFFSET 0 30 0\n"
      "      CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "      JOINT Head\n      {\n        OFFSET 0 10 0\n"
      "        CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "        End Site\n        {\n          OFFSET 0 18 0\n        }\n      }\n"
      "    }";
  text += side(arm, "r", "-") + side(arm, "l", "") + "\n  }";
  text += side(leg, "r", "-") + side(leg, "l", "");
  text += "\n}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n";
  if (frame_values.empty()) {
    std::string values = "0 100 0";  // root positions equal to its OFFSET
    for (int i = 3; i < kPaperChannels; ++i) values += " 0";
    text += values + "\n";
  } else {
    text += frame_values + "\n";
  }
  return text;
}

TEST(Roles, PaperNamesMapAndMeasureExactly) {
  const Loaded l = FromText(PaperSkeleton());
  const RoleMap map = DetectRoles(l.skel);
  ASSERT_TRUE(map.Missing().empty()) << MapToString(l.skel, map);
  const Names expected = {"Hip",    "Chest",  "Neck",    "Head",      "lCollar", "lShoulder",
                          "lElbow", "lWrist", "rCollar", "rShoulder", "rElbow",  "rWrist",
                          "lHip",   "lKnee",  "lAnkle",  "rHip",      "rKnee",   "rAnkle"};
  for (int i = 0; i < kNumRoles; ++i) {
    EXPECT_EQ(l.skel.joint(map[static_cast<Role>(i)]).name, expected[static_cast<std::size_t>(i)]);
  }
  const BodyMeasures m = Measure(l.skel, map, l.clip.Frame(0));
  // Exact up to double rounding of sums of small integers: 1e-12.
  for (int side = 0; side < 2; ++side) {
    EXPECT_NEAR(m.upper_arm[side], 30.0, 1e-12);
    EXPECT_NEAR(m.lower_arm[side], 25.0, 1e-12);
    EXPECT_NEAR(m.upper_leg[side], 45.0, 1e-12);
    EXPECT_NEAR(m.lower_leg[side], 42.0, 1e-12);
  }
  EXPECT_EQ(m.up_label, "+Y");
  EXPECT_EQ(m.up, Vec3::UnitY());
  EXPECT_NEAR(m.height, 178.0 - (-5.0), 1e-12);
}

TEST(Roles, UpAxisFollowsTheFigureNotTheFile) {
  // The same figure turned by Xrotation -90 at the root: R_x(-90) maps +Y to -Z.
  std::string values = "0 0 0 0 -90 0";
  for (int i = 6; i < kPaperChannels; ++i) values += " 0";
  const Loaded l = FromText(PaperSkeleton(values));
  const RoleMap map = DetectRoles(l.skel);
  const BodyMeasures m = Measure(l.skel, map, l.clip.Frame(0));
  EXPECT_EQ(m.up_label, "-Z");
  EXPECT_EQ(m.up, -Vec3::UnitZ());
  // Rotation of the whole figure does not change its extent along its own up axis (1e-9: the
  // rotation by 90 degrees is computed with cos(pi/2) ~ 6e-17, times lengths ~ 200).
  EXPECT_NEAR(m.height, 183.0, 1e-9);
}

TEST(Roles, NamesAreCaseAndPrefixInsensitive) {
  // Mixamo names in another namespace and in lower case, with an extra upper-arm twist joint.
  std::string text = R"(HIERARCHY
ROOT rig|hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT rig|spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT rig|NECK
    {
      OFFSET 0 10 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT rig|HEAD
      {
        OFFSET 0 5 0
        CHANNELS 3 Zrotation Yrotation Xrotation
        End Site
        {
          OFFSET 0 5 0
        }
      }
    }
    JOINT rig|leftshoulder
    {
      OFFSET 2 8 0
      CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT rig|leftarm
      {
        OFFSET 3 0 0
        CHANNELS 3 Zrotation Yrotation Xrotation
        JOINT rig|leftarm_twist
        {
          OFFSET 3 0 0
          CHANNELS 3 Zrotation Yrotation Xrotation
          JOINT rig|leftforearm
          {
            OFFSET 3 0 0
            CHANNELS 3 Zrotation Yrotation Xrotation
            JOINT rig|lefthand
            {
              OFFSET 5 0 0
              CHANNELS 3 Zrotation Yrotation Xrotation
              End Site
              {
                OFFSET 2 0 0
              }
            }
          }
        }
      }
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.1
0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
)";
  const Loaded l = FromText(text);
  const RoleMap map = DetectRoles(l.skel);
  auto name = [&](Role r) { return map[r] >= 0 ? l.skel.joint(map[r]).name : "-"; };
  EXPECT_EQ(name(Role::kHips), "rig|hips");
  EXPECT_EQ(name(Role::kChest), "rig|spine");
  EXPECT_EQ(name(Role::kNeck), "rig|NECK");
  EXPECT_EQ(name(Role::kHead), "rig|HEAD");
  EXPECT_EQ(name(Role::kLeftCollar), "rig|leftshoulder");
  EXPECT_EQ(name(Role::kLeftShoulder), "rig|leftarm");
  EXPECT_EQ(name(Role::kLeftElbow), "rig|leftforearm");
  EXPECT_EQ(name(Role::kLeftWrist), "rig|lefthand");
  // No right arm and no legs: those roles are reported missing, never borrowed from the left.
  for (Role r : {Role::kRightCollar, Role::kRightShoulder, Role::kRightElbow, Role::kRightWrist,
                 Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle, Role::kRightHip,
                 Role::kRightKnee, Role::kRightAnkle}) {
    EXPECT_EQ(map[r], -1) << RoleKey(r);
  }
  const BodyMeasures m = Measure(l.skel, map, l.clip.Frame(0));
  EXPECT_NEAR(m.upper_arm[0], 6.0, 1e-12);  // leftarm -> leftforearm through the twist joint
  EXPECT_NEAR(m.lower_arm[0], 5.0, 1e-12);
  EXPECT_EQ(m.upper_arm[1], 0.0);  // unmapped roles give 0
  EXPECT_EQ(m.up_label, "+Y");     // no ankles: from the hips towards the head
}

TEST(Roles, MeasuresOnSharedClipsAgreeWithSources) {
  for (const auto& [file, expected] : ExpectedUpHeight()) {
    SCOPED_TRACE(file);
    const Loaded l = LoadMocap(file);
    const RoleMap map = DetectRoles(l.skel);
    const BodyMeasures m = Measure(l.skel, map, l.clip.Frame(0));
    EXPECT_EQ(m.up_label, expected.up);
    // SOURCES.md measured heights on the rest OFFSETs or to the head joint; frame 0's posture
    // (bent knees, tilted head, a kick) changes the extent by a few percent: allow 10%.
    EXPECT_NEAR(m.height, expected.height, 0.10 * expected.height);
    // Left and right limbs of a captured skeleton differ only by the marker fit: up to 11% in
    // this corpus (cmu_06_14 lower arm 3.520 vs 3.130; cmu_10_01 upper leg 12.08 vs 11.08), so
    // 15%. That still catches an arm mapped on one side and a leg on the other.
    for (auto pair : {m.upper_arm, m.lower_arm, m.upper_leg, m.lower_leg}) {
      EXPECT_GT(pair[0], 0.0);
      EXPECT_NEAR(pair[0], pair[1], 0.15 * std::max(pair[0], pair[1]));
    }
    // Plausible human proportions: a lower leg is longer than a lower arm.
    EXPECT_GT(m.lower_leg[0], m.lower_arm[0]);
  }
}

TEST(Roles, OverridesReplaceSingleEntries) {
  const Loaded l = FromText(PaperSkeleton());
  RoleMap map = DetectRoles(l.skel);
  const int old_neck = map[Role::kNeck];
  ApplyOverrides(l.skel, {{"chest", "Neck"}, {"right_wrist", "rElbow"}}, "c.json", "skeleton.roles",
                 &map);
  EXPECT_EQ(map[Role::kChest], l.skel.Find("Neck"));
  EXPECT_EQ(map[Role::kRightWrist], l.skel.Find("rElbow"));
  EXPECT_TRUE(map.overridden[static_cast<std::size_t>(Role::kChest)]);
  EXPECT_TRUE(map.overridden[static_cast<std::size_t>(Role::kRightWrist)]);
  EXPECT_FALSE(map.overridden[static_cast<std::size_t>(Role::kNeck)]);
  EXPECT_EQ(map[Role::kNeck], old_neck);
}

void ExpectInputError(const std::function<void()>& f, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no InputError; expected: " << what;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), what);
  }
}

TEST(Roles, OverrideErrorsNameTheJsonPath) {
  const Loaded l = FromText(PaperSkeleton());
  RoleMap map = DetectRoles(l.skel);
  ExpectInputError(
      [&] {
        ApplyOverrides(l.skel, {{"right_hand", "rWrist"}}, "c.json", "skeleton.roles", &map);
      },
      "c.json: error: skeleton.roles.right_hand: unknown role; expected one of "
      "hips, chest, neck, head, left_collar, left_shoulder, left_elbow, left_wrist, "
      "right_collar, right_shoulder, right_elbow, right_wrist, left_hip, left_knee, "
      "left_ankle, right_hip, right_knee, right_ankle");
  ExpectInputError(
      [&] {
        ApplyOverrides(l.skel, {{"right_wrist", "RightHand"}}, "r.json", "roles", &map);
      },
      "r.json: error: roles.right_wrist: the clip has no joint named \"RightHand\"");
}

// Roles files are parsed from their text (the command line reads the file: a missing one is an
// IoError there: tests/cli info_roles_file_missing, edit_limits_file_missing).
TEST(RolesFile, ReadsRoles) {
  const RoleOverrides o =
      ParseRolesFile(R"({"roles": {"right_wrist": "RightHand", "chest": "Spine2"}})", "r.json");
  EXPECT_EQ(o, (RoleOverrides{{"chest", "Spine2"}, {"right_wrist", "RightHand"}}));
}

TEST(RolesFile, RejectsBadShapes) {
  const auto parse = [](const char* text) { return [text] { ParseRolesFile(text, "r.json"); }; };
  ExpectInputError(parse(R"({"roles": {"right_wrist": 3}})"),
                   "r.json: error: roles.right_wrist: expected a joint name (string), found 3");
  // The wording of every JSON input file (json/json.h): unknown keys list what is allowed, the
  // top level is "a JSON object at the top level" (these two used to be worded for this file
  // alone: 'expected "roles"' and 'expected an object {"roles": {...}}').
  ExpectInputError(parse(R"({"role": {}})"),
                   "r.json: error: role: unknown key; expected one of roles");
  ExpectInputError(parse(R"({"roles": {"wrist": "X"}})"),
                   "r.json: error: roles.wrist: unknown role");
  ExpectInputError(parse(R"([1])"),
                   "r.json: error: expected a JSON object at the top level, found an array of 1");
  ExpectInputError(parse(R"({"roles": []})"),
                   "r.json: error: roles: expected an object of role: joint name, found an array "
                   "of 0");
  ExpectInputError(parse(R"({})"),
                   "r.json: error: roles: missing; expected an object of role: joint name");
}

TEST(RolesFile, BrokenJsonGivesLineAndColumn) {
  // Line 2, column 16 is the '}' after the trailing comma (byte offsets counted by hand).
  try {
    ParseRolesFile("{\"roles\": {\n  \"chest\": \"A\",}\n}", "r.json");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.column(), 16);
    EXPECT_NE(e.message().find("invalid JSON"), std::string::npos) << e.message();
  }
}

TEST(RolesFile, DuplicateKeysAreErrors) {
  ExpectInputError([] { ParseRolesFile(R"({"roles": {"chest": "A", "chest": "B"}})", "r.json"); },
                   "r.json: error: roles.chest: duplicate key");
}

TEST(RolesFile, ConstraintFileTableReadsTheSame) {
  // ReadOverrides is the reader of both files' tables: the same text gives the same overrides.
  const json_text::Document doc =
      json_text::ParseJsonText(R"({"right_wrist": "RightHand", "chest": "Spine2"})", "c.json");
  EXPECT_EQ(ReadOverrides(json_text::Value(doc)),
            (RoleOverrides{{"chest", "Spine2"}, {"right_wrist", "RightHand"}}));
}

}  // namespace
}  // namespace mwarp::figure
