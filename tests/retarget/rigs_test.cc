// Every human clip of ../shared/mocap retargeted onto four other rigs of it (MotionBuilder, Daz,
// 3ds Max, Mixamo, Bandai, a Z-up rig, a metre rig; the target given is the rig's HIERARCHY plus
// its frame 0), each clip cut to its first kFrames frames to keep the suite fast. Read back by the
// independent FK of retarget_support.h: no NaN; no limb flipped (each of the ten segments turns
// from frame to frame no more than the source's segment did, plus kTurnMarginDeg); the feet on the
// target's ground on the frames of the holds the report says were met; the report's foot heights
// and its count of keys met are what the FK gives. Also: a clip onto its own skeleton with
// `--contacts off` writes the source's frames byte for byte, and with the contacts kept moves no
// joint by more than 1e-6 x height; a map written by one run and given to another decides the
// same output.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "contacts/contacts.h"
#include "edit/edit.h"
#include "figure/roles.h"
#include "retarget/retarget.h"
#include "retarget_support.h"
#include "skeleton/skeleton.h"
#include "support/clips.h"
#include "support/human_clips.h"

namespace mwarp::retarget {
namespace {

using figure::Role;
using testing::Fk;

constexpr int kFrames = 240;
constexpr double kTurnMarginDeg = 25.0;  // a flip or a twist through the limb turns ~180 deg
// Feet on the ground on the frames of met holds: the foot's lowest point within this share of the
// target's height of where the holds put it (the source's clearance above its ground, scaled;
// 0 where the source's foot dipped below it). Most pairs are within 1 %; the feet differ in shape
// from rig to rig (toes, End Sites), so the lowest point of a foot turned as the source's is not
// where the source's was: the worst measured, 4.8 %, are opencollar_sl_kneel and cmu_02_02_walk_daz
// onto the Daz and MotionBuilder rigs (a known shortfall, stated in issue 23's report).
constexpr double kOnGroundRel = 0.05;
constexpr double kReportRel = 1e-3;  // report against this FK: rounding of the written numbers

// The rigs a clip goes onto, and their up axes.
struct Rig {
  const char* file;
  int up;
};
constexpr std::array<Rig, 7> kRigs = {{{"cmu_05_20_dance_mb.bvh", 1},
                                       {"cmu_05_20_dance_daz.bvh", 1},
                                       {"cmu_131_01_walk_3dsmax.bvh", 1},
                                       {"mixamorig_test_freebvh.bvh", 1},
                                       {"bandai2_raise_up_right_hand_normal_001.bvh", 1},
                                       {"pybvh_test1_zup_mixed_orders.bvh", 2},
                                       {"cmu_60_12_salsa_daz_meters.bvh", 1}}};

// The 25 human clips (support/human_clips.h; guarded by HumanClipsAreTheseFiles).
const std::vector<std::string>& Clips() {
  static const std::vector<std::string> clips = {"assimp_boxing_toes.bvh",
                                                 "bandai1_kick_normal_001.bvh",
                                                 "bandai2_raise_up_right_hand_normal_001.bvh",
                                                 "bandai2_wave_right_hand_normal_001.bvh",
                                                 "bvhtoolbox_walk01_root_offset.bvh",
                                                 "cmu_01_01_jumps.bvh",
                                                 "cmu_01_03_climb_swing.bvh",
                                                 "cmu_02_01_walk.bvh",
                                                 "cmu_02_02_walk_daz.bvh",
                                                 "cmu_05_02_dance_pirouette.bvh",
                                                 "cmu_05_20_dance_daz.bvh",
                                                 "cmu_05_20_dance_mb.bvh",
                                                 "cmu_06_14_basketball_dribble_shoot.bvh",
                                                 "cmu_10_01_soccer_kick_cs.bvh",
                                                 "cmu_131_01_walk_3dsmax.bvh",
                                                 "cmu_60_12_salsa_daz_meters.bvh",
                                                 "lafan1_resolved_geno_stance.bvh",
                                                 "makehuman_face_poseunits_zup.bvh",
                                                 "makehuman_tpose_zup.bvh",
                                                 "mixamorig_test_freebvh.bvh",
                                                 "mocapbank_test_crlf.bvh",
                                                 "opencollar_sl_kneel.bvh",
                                                 "pybvh_test1_zup_mixed_orders.bvh",
                                                 "pybvh_test2_yxz_crlf.bvh",
                                                 "threejs_pirouette_2016.bvh"};
  return clips;
}

TEST(RetargetRigs, HumanClipsAreTheseFiles) {
  std::vector<std::string> human;
  for (const auto& c : mwarp::testing::HumanClips()) human.push_back(c.name);
  EXPECT_EQ(human.size(), mwarp::testing::kExpectedHumanClips);
  EXPECT_EQ(human, Clips());
}

const std::array<std::pair<Role, Role>, 10> kSegments = {{{Role::kLeftShoulder, Role::kLeftElbow},
                                                          {Role::kLeftElbow, Role::kLeftWrist},
                                                          {Role::kRightShoulder, Role::kRightElbow},
                                                          {Role::kRightElbow, Role::kRightWrist},
                                                          {Role::kLeftHip, Role::kLeftKnee},
                                                          {Role::kLeftKnee, Role::kLeftAnkle},
                                                          {Role::kRightHip, Role::kRightKnee},
                                                          {Role::kRightKnee, Role::kRightAnkle},
                                                          {Role::kHips, Role::kChest},
                                                          {Role::kNeck, Role::kHead}}};

figure::RoleMap RolesOf(const bvh::Clip& clip) {
  return figure::DetectRoles(skeleton::Skeleton(clip, skeleton::DetectPositionPolicy(clip)));
}

// One retarget of `source` (cut) onto `rig`, checked.
void OntoRig(const bvh::Clip& source, const std::string& source_name, const Rig& rig) {
  SCOPED_TRACE(source_name + " -> " + rig.file);
  const bvh::Clip rig_clip = mwarp::testing::LoadMocap(rig.file);
  const bvh::Clip target = testing::TargetOf(rig_clip, rig.file);
  Request r;
  r.source = &source;
  r.target = &target;
  r.source_name = source_name;
  r.target_name = rig.file;
  r.output_name = "out.bvh";
  r.report = ReportFormat::kJson;
  const Outcome out = retarget::Run(r);
  const bvh::Clip got = bvh::Parse(out.bvh, "out.bvh");
  ASSERT_EQ(got.num_frames, source.num_frames);
  for (double v : got.values) ASSERT_TRUE(std::isfinite(v));
  const figure::RoleMap roles = RolesOf(got);
  const std::vector<Fk> fk = testing::AllFrames(got);
  const double height = testing::RestHeight(got, rig.up);

  // The source's segments by mwarp's FK (its position-channel policies are not under test).
  const skeleton::Skeleton ss(source, skeleton::DetectPositionPolicy(source));
  const figure::RoleMap sroles = figure::DetectRoles(ss);
  std::vector<skeleton::Pose> sposes(static_cast<std::size_t>(source.num_frames));
  for (int f = 0; f < source.num_frames; ++f) {
    skeleton::ComputePose(ss, source.Frame(f), &sposes[static_cast<std::size_t>(f)]);
  }
  auto seg_out = [&](int f, const std::pair<Role, Role>& s) {
    const Fk& k = fk[static_cast<std::size_t>(f)];
    return Vec3(k.joint[static_cast<std::size_t>(roles[s.second])] -
                k.joint[static_cast<std::size_t>(roles[s.first])]);
  };
  auto seg_src = [&](int f, const std::pair<Role, Role>& s) {
    const skeleton::Pose& p = sposes[static_cast<std::size_t>(f)];
    return Vec3(p.p_world[static_cast<std::size_t>(sroles[s.second])] -
                p.p_world[static_cast<std::size_t>(sroles[s.first])]);
  };
  double worst_turn = 0;
  for (int f = 1; f < got.num_frames; ++f) {
    for (const auto& s : kSegments) {
      const double turn = testing::AngleDeg(seg_out(f, s), seg_out(f - 1, s));
      const double own = testing::AngleDeg(seg_src(f, s), seg_src(f - 1, s));
      worst_turn = std::max(worst_turn, turn - own);
    }
  }
  EXPECT_LE(worst_turn, kTurnMarginDeg);

  // Feet and holds, against the report's ground.
  const nlohmann::json report = nlohmann::json::parse(out.report);
  const double ground = report["ground"]["target"].get<double>();
  const double sground = report["ground"]["source"].get<double>();
  const skeleton::Pose& p0 = sposes.front();
  Vec3 sup = p0.p_world[static_cast<std::size_t>(sroles[Role::kHead])] -
             p0.p_world[static_cast<std::size_t>(sroles[Role::kHips])];
  const int axis = std::abs(sup[2]) > std::abs(sup[1]) ? 2 : 1;  // the shared clips: Y or Z up
  sup = Vec3::Unit(axis);
  for (const FootSeries& foot : out.feet) {
    const Role ankle = foot.effector == "left_foot" ? Role::kLeftAnkle : Role::kRightAnkle;
    const std::vector<int> below = testing::Below(got, roles[ankle]);
    for (int f = 0; f < got.num_frames; ++f) {
      const double h = testing::FootLow(fk[static_cast<std::size_t>(f)], below, rig.up) - ground;
      ASSERT_NEAR(foot.height[static_cast<std::size_t>(f)], h, kReportRel * height)
          << foot.effector << " frame " << f;
    }
  }
  int keys = 0, met = 0;
  for (const ContactHold& c : out.contacts) {
    keys += c.keys;
    met += c.met;
    if (c.met < c.keys) continue;  // the report says so (and the exit code)
    const Role ankle = c.effector == "left_foot" ? Role::kLeftAnkle : Role::kRightAnkle;
    const std::vector<int> below = testing::Below(got, roles[ankle]);
    const int sankle = sroles[ankle];
    for (int f = c.start; f <= c.end; ++f) {
      const skeleton::Pose& p = sposes[static_cast<std::size_t>(f)];
      double low = std::numeric_limits<double>::infinity();
      for (const Vec3& q : contacts::FootPoints(ss, sankle, p)) low = std::min(low, q.dot(sup));
      const double want = out.map.scale_vertical * std::max(0.0, low - sground);
      const double h = testing::FootLow(fk[static_cast<std::size_t>(f)], below, rig.up) - ground;
      EXPECT_NEAR(h, want, kOnGroundRel * height) << c.effector << " frame " << f;
    }
  }
  EXPECT_EQ(keys, out.summary.keys);
  EXPECT_EQ(met, out.summary.keys_met);
  EXPECT_EQ(out.exit, met == keys ? ExitCode::kOk : ExitCode::kUnreachable);
  std::printf("%s -> %s: %d of %d keys met, worst turn beyond the source's %.1f deg\n",
              source_name.c_str(), rig.file, met, keys, worst_turn);
}

class OntoFourRigs : public ::testing::TestWithParam<std::string> {};

TEST_P(OntoFourRigs, ReadBackByIndependentFk) {
  const std::string& name = GetParam();
  const bvh::Clip whole = mwarp::testing::LoadMocap(name);
  const bvh::Clip source =
      bvh::Parse(testing::Cut(whole, std::min(kFrames, whole.num_frames)), name);
  const std::size_t i =
      static_cast<std::size_t>(std::find(Clips().begin(), Clips().end(), name) - Clips().begin());
  int done = 0;
  for (std::size_t j = 0; done < 4; ++j) {
    const Rig& rig = kRigs[(i + j) % kRigs.size()];
    if (name == rig.file) continue;
    OntoRig(source, name, rig);
    ++done;
  }
}

INSTANTIATE_TEST_SUITE_P(HumanClips, OntoFourRigs, ::testing::ValuesIn(Clips()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string n = p.param.substr(0, p.param.size() - 4);
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

// Onto its own skeleton: `--contacts off` writes the source's frame lines as they were; with the
// contacts kept, every joint within 1e-6 x height of the source's (mwarp diff's measure).
// cmu_05_20_dance_mb's first frame line ends in LF among CRLF lines: each line keeps its own.
class OwnSkeleton : public ::testing::TestWithParam<std::string> {};

TEST_P(OwnSkeleton, GivesTheSourceMotion) {
  const std::string& name = GetParam();
  const bvh::Clip source = mwarp::testing::LoadMocap(name);
  const bvh::Clip target = testing::TargetOf(source, name);
  Request r;
  r.source = &source;
  r.target = &target;
  r.source_name = r.target_name = name;
  r.output_name = "out.bvh";
  r.options.contacts = ContactsMode::kOff;
  const Outcome off = retarget::Run(r);
  EXPECT_EQ(off.bvh, source.text);
  r.options.contacts = ContactsMode::kKeep;
  const Outcome kept = retarget::Run(r);
  const bvh::Clip got = bvh::Parse(kept.bvh, "out.bvh");
  const skeleton::Skeleton sk(source, skeleton::DetectPositionPolicy(source));
  const double height = testing::RestHeight(source, 1);
  skeleton::Pose a, b;
  double worst = 0;
  for (int f = 0; f < source.num_frames; ++f) {
    skeleton::ComputePose(sk, source.Frame(f), &a);
    skeleton::ComputePose(sk, got.Frame(f), &b);
    for (std::size_t j = 0; j < a.p_world.size(); ++j) {
      worst = std::max(worst, (a.p_world[j] - b.p_world[j]).norm());
    }
  }
  EXPECT_LE(worst, 1e-6 * height) << kept.summary_line;
}

INSTANTIATE_TEST_SUITE_P(Rigs, OwnSkeleton,
                         ::testing::Values("cmu_05_20_dance_daz.bvh", "cmu_05_20_dance_mb.bvh",
                                           "mixamorig_test_freebvh.bvh",
                                           "bandai2_raise_up_right_hand_normal_001.bvh",
                                           "pybvh_test1_zup_mixed_orders.bvh"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string n = p.param.substr(0, p.param.size() - 4);
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

// --write-map then --map: the map decides what deciding did, and fits another clip of the rig.
TEST(RetargetMap, ReusedMapGivesTheSameOutput) {
  const bvh::Clip source = mwarp::testing::LoadMocap("cmu_02_01_walk.bvh");
  const bvh::Clip other = mwarp::testing::LoadMocap("cmu_06_14_basketball_dribble_shoot.bvh");
  const bvh::Clip rig = mwarp::testing::LoadMocap("cmu_05_20_dance_daz.bvh");
  const bvh::Clip target = testing::TargetOf(rig, "daz.bvh");
  Request r;
  r.source = &source;
  r.target = &target;
  r.source_name = "walk.bvh";
  r.target_name = "daz.bvh";
  r.output_name = "out.bvh";
  r.write_map = true;
  const Outcome decided = retarget::Run(r);
  ASSERT_FALSE(decided.map_json.empty());
  const Map map = ParseMap(decided.map_json, "map.json");
  EXPECT_EQ(MapToJson(map), decided.map_json);
  r.map = map;
  r.map_name = "map.json";
  const Outcome reused = retarget::Run(r);
  EXPECT_EQ(reused.bvh, decided.bvh);
  EXPECT_EQ(reused.map_json, decided.map_json);
  // Another clip of the same source rig, with the map: it fits, and runs.
  r.source = &other;
  const Outcome again = retarget::Run(r);
  EXPECT_EQ(bvh::Parse(again.bvh, "again.bvh").num_frames, other.num_frames);
  // A map that does not fit: its joint missing from the target names the file and the joint.
  Map bad = map;
  bad.target_roles.front().second = "NoSuchJoint";
  r.map = bad;
  try {
    retarget::Run(r);
    ADD_FAILURE() << "a map naming a missing joint was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("NoSuchJoint"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("daz.bvh"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mwarp::retarget
