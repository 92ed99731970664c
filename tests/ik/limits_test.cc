// Joint limits: the data file equals the built-in defaults; the reader rejects bad files; the
// check and the widening on hand-worked angles; and the limits against the shared captures.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>

#include "core/error.h"
#include "ik/ik.h"
#include "io/io.h"
#include "support/human_clips.h"
#include "support/paths.h"

namespace mwarp::ik {
namespace {

const std::string kDataFile = testing::SourcePath("data/joint_limits.json").string();

std::vector<double> Numbers(const figure::JointLimits& l) {
  return {l.spine_flexion_max, l.spine_extension_max,    l.spine_lateral_max,
          l.spine_twist_max,   l.collar.swing_max,       l.collar.axis.x(),
          l.collar.axis.y(),   l.collar.axis.z(),        l.shoulder.swing_max,
          l.shoulder.axis.x(), l.shoulder.axis.y(),      l.shoulder.axis.z(),
          l.humeral_twist_min, l.humeral_twist_max,      l.elbow_interior_min,
          l.forearm_twist_min, l.forearm_twist_max,      l.wrist_swing_max,
          l.hip.swing_max,     l.hip.axis.x(),           l.hip.axis.y(),
          l.hip.axis.z(),      l.hip_twist_min,          l.hip_twist_max,
          l.knee_interior_min, l.ankle_dorsiflexion_max, l.ankle_plantarflexion_max,
          l.neck_bend_max,     l.head_swing_max,         l.head_twist_min,
          l.head_twist_max};
}

TEST(JointLimits, DataFileEqualsBuiltInDefaults) {
  const std::vector<double> file =
      Numbers(figure::ParseJointLimits(io::ReadWholeFile(kDataFile), kDataFile));
  const std::vector<double> def = Numbers(figure::DefaultJointLimits());
  ASSERT_EQ(file.size(), def.size());
  // Degrees -> radians of the same decimal numbers, and normalised axes: at most 1 ulp apart.
  for (std::size_t i = 0; i < file.size(); ++i) EXPECT_NEAR(file[i], def[i], 1e-15) << i;
  EXPECT_EQ(figure::DefaultJointLimits().Validate(), "");
}

TEST(JointLimits, APartialFileOverridesOnlyWhatItGives) {
  const figure::JointLimits l = figure::ParseJointLimits(
      R"({"version": 2, "elbow": {"interior_min_deg": 40, "note": "stiff"},
          "shoulder": {"cone_axis": [1, 0, 1]}})",
      "x.json");
  EXPECT_NEAR(l.elbow_interior_min, 40 * kDegToRad, 1e-15);
  EXPECT_NEAR(l.shoulder.axis.norm(), 1.0, 1e-15);  // normalised on reading
  EXPECT_EQ(l.knee_interior_min, figure::DefaultJointLimits().knee_interior_min);
}

void ExpectError(const std::string& text, const std::string& fragment) {
  try {
    figure::ParseJointLimits(text, "x.json");
    ADD_FAILURE() << "no error for " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), "x.json");
  }
}

TEST(JointLimits, RejectsBadFiles) {
  ExpectError(R"({"version": 2, "wrist": {"bogus": 1}})", "wrist.bogus: unknown key");
  ExpectError(R"({"version": 2, "elbows": {}})", "elbows: unknown key");
  ExpectError(R"({"version": 2, "wrist": {"swing_max_deg": 1, "swing_max_deg": 2}})", "x.json");
  ExpectError(R"({"version": 2, "wrist": {"swing_max_deg": "75"}})",
              "wrist.swing_max_deg: expected a number");
  ExpectError(R"({"version": 1})", "version: 1 is no longer read");
  ExpectError(R"({"version": 3})", "version: expected 2");
  ExpectError(R"({"wrist": {}})", "version: missing");
  ExpectError("{\"version\": 2,", "x.json:1:");  // broken JSON carries line:column
  ExpectError(R"({"version": 2, "collar": {"cone_axis": [0, 0, 0]}})", "4. cone axes");
  ExpectError(R"({"version": 2, "elbow": {"interior_min_deg": 190}})", "5. interior minima");
  ExpectError(R"({"version": 2, "hip": {"twist_min_deg": 10}})", "3. twist_min <= 0");
}

// The exact messages: the wording every JSON input file shares (json/json.h), as the constraint
// file's tests pin it.
void ExpectMessage(const std::string& text, const std::string& what) {
  try {
    figure::ParseJointLimits(text, "x.json");
    ADD_FAILURE() << "no error for " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), what);
  }
}

TEST(JointLimits, MessagesNameTheJsonPath) {
  const std::string v2 = R"({"version": 2, )";
  ExpectMessage("[]",
                "x.json: error: expected a JSON object at the top level, found an array of 0");
  ExpectMessage(R"({"version": 3})", "x.json: error: version: expected 2, found 3");
  ExpectMessage("{}", "x.json: error: version: missing; expected 2");
  ExpectMessage(v2 + R"("wrist": {"bogus": 1}})",
                "x.json: error: wrist.bogus: unknown key; expected one of swing_max_deg, "
                "definition, figure, source, note");
  ExpectMessage(v2 + R"("wrist": {"swing_max_deg": 1, "swing_max_deg": 1}})",
                "x.json: error: wrist.swing_max_deg: duplicate key");
  ExpectMessage(v2 + R"("collar": {"cone_axis": [1, 0]}})",
                "x.json: error: collar.cone_axis: expected 3 numbers, found 2");
  ExpectMessage(v2 + R"("collar": {"cone_axis": [1e300, 0, 0]}})",  // its length would overflow
                "x.json: error: collar.cone_axis[0]: expected a number of magnitude at most 1e12, "
                "found 1e+300");
  ExpectMessage(v2 + R"("shoulder": {"swing_max_deg": "130"}})",
                "x.json: error: shoulder.swing_max_deg: expected a number, found string \"130\"");
  ExpectMessage(v2 + R"("ankle": [60, 160]})",
                "x.json: error: ankle: expected an object, found an array of 2");
  ExpectMessage(v2 + R"("knee": {"interior_min_deg": 20, "note": 5}})",
                "x.json: error: knee.note: expected a string, found 5");
  ExpectMessage(v2 + R"("elbow": {"interior_min_deg": 190}})",
                "x.json: error: limits: 5. interior minima must lie in [0, 180) degrees");
  ExpectMessage(R"({"version": 2}x)",
                "x.json:1:15: error: invalid JSON: syntax error while parsing value - invalid "
                "literal; last read: 'x'; expected end of input");
}

// Hand-worked: the spine ellipse, a twist range and a cone, each widened by its original.
// Hand-worked twists past a half turn: a forearm captured at 100 degrees of supination (limit
// [-120, 115]) warped to 190 reads -170 in [-180, 180]: it is 75 beyond the maximum it crossed,
// not 50 beyond the minimum; a solve at -100 (within the range as read) breaks nothing.
TEST(JointLimits, TwistsPastAHalfTurnAreBeyondTheEndTheyCrossed) {
  const figure::JointLimits l = figure::DefaultJointLimits();  // forearm twist [-120, 115]
  const double lo = l.forearm_twist_min, hi = l.forearm_twist_max;
  EXPECT_NEAR(figure::TwistNear(-170 * kDegToRad, 100 * kDegToRad), 190 * kDegToRad, 1e-12);
  EXPECT_EQ(figure::TwistNear(-70 * kDegToRad, 100 * kDegToRad), -70 * kDegToRad);
  EXPECT_NEAR(figure::TwistReading(-170 * kDegToRad, 100 * kDegToRad, lo, hi), 190 * kDegToRad,
              1e-12);
  EXPECT_EQ(figure::TwistReading(-100 * kDegToRad, 100 * kDegToRad, lo, hi), -100 * kDegToRad);
  figure::LimitAngles original;
  original.arm[0].present = true;
  original.arm[0].forearm_twist = 100 * kDegToRad;
  figure::LimitAngles edited = original;
  edited.arm[0].forearm_twist = -170 * kDegToRad;
  const std::vector<figure::LimitViolation> v =
      figure::CheckLimits(l, original, edited, 0.5 * kDegToRad);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].angle, "forearm_twist");
  EXPECT_NEAR(v[0].excess * kRadToDeg, 75.0, 1e-9);
  edited.arm[0].forearm_twist = -100 * kDegToRad;
  EXPECT_TRUE(figure::CheckLimits(l, original, edited, 0.5 * kDegToRad).empty());
}

TEST(JointLimits, CheckMeasuresTheExcessBeyondTheLimitWidenedByTheOriginal) {
  const figure::JointLimits l =
      figure::DefaultJointLimits();  // flexion 80, extension 60, lateral 40
  EXPECT_NEAR(figure::SpineSwingRatio(l, 40 * kDegToRad, 0), 0.5, 1e-15);
  EXPECT_NEAR(figure::SpineSwingRatio(l, -60 * kDegToRad, 0), 1.0, 1e-15);
  EXPECT_NEAR(figure::SpineSwingRatio(l, 40 * kDegToRad, 20 * kDegToRad), std::sqrt(0.5), 1e-15);
  figure::LimitAngles original;
  original.arm[1].present = true;
  original.arm[1].humeral_twist = 130 * kDegToRad;  // captured beyond the 120 maximum
  original.arm[1].wrist_swing = 10 * kDegToRad;
  original.spine.present = true;
  figure::LimitAngles edited = original;
  edited.arm[1].humeral_twist = 131 * kDegToRad;  // 1 degree beyond the widened limit
  edited.arm[1].wrist_swing = 76 * kDegToRad;     // 1 degree beyond 75
  edited.spine.flexion = 90 * kDegToRad;          // ratio 9/8 along pure flexion
  const std::vector<figure::LimitViolation> v =
      figure::CheckLimits(l, original, edited, 0.5 * kDegToRad);
  std::map<std::string, double> got;
  for (const figure::LimitViolation& x : v) got[std::string(x.angle)] = x.excess * kRadToDeg;
  ASSERT_EQ(got.size(), 3u);
  EXPECT_NEAR(got["humeral_twist"], 1.0, 1e-9);
  EXPECT_NEAR(got["wrist"], 1.0, 1e-9);
  EXPECT_NEAR(got["spine_swing"], 10.0, 1e-9);
  // Within tolerance: nothing.
  edited.arm[1].humeral_twist = 130.4 * kDegToRad;
  edited.arm[1].wrist_swing = 75.4 * kDegToRad;
  edited.spine.flexion = 80.4 * kDegToRad;
  EXPECT_TRUE(figure::CheckLimits(l, original, edited, 0.5 * kDegToRad).empty());
  // Widening for a solve: the captured humeral twist becomes the limit.
  EXPECT_NEAR(figure::WidenedLimits(l, original, 1).humeral_twist_max, 130 * kDegToRad, 1e-15);
  EXPECT_NEAR(figure::WidenedLimits(l, original, 0).humeral_twist_max, l.humeral_twist_max, 0.0);
}

// The groups a joint moves (Anatomy::GroupsMovedBy) against FK: turning any joint of a real clip
// by 10 degrees about each axis changes no angle of a group it is said not to move (beyond
// rounding, 1e-9 rad) and changes some angle of every group it is said to move. Measure of a
// group from FK of JointsMeasured alone equals Measure from full FK bit for bit.
TEST(Anatomy, GroupsMovedByAJointAgreeWithForwardKinematics) {
  const figure::JointLimits l = figure::DefaultJointLimits();
  auto groups_of = [](const figure::LimitAngles& a, const figure::LimitAngles& b) {
    auto d = [](double x, double y) { return std::abs(x - y) > 1e-9; };
    unsigned g = 0;
    const figure::SpineAngles &sa = a.spine, &sb = b.spine;
    if (d(sa.flexion, sb.flexion) || d(sa.lateral, sb.lateral) || d(sa.twist, sb.twist)) {
      g |= figure::Anatomy::kSpine;
    }
    const figure::HeadAngles &ha = a.head, &hb = b.head;
    if (d(ha.neck_bend, hb.neck_bend) || d(ha.head_swing, hb.head_swing) ||
        d(ha.head_twist, hb.head_twist)) {
      g |= figure::Anatomy::kHead;
    }
    for (int s = 0; s < 2; ++s) {
      const figure::ArmAngles &x = a.arm[s], &y = b.arm[s];
      if (d(x.collar_swing, y.collar_swing) || d(x.shoulder_swing, y.shoulder_swing) ||
          d(x.humeral_twist, y.humeral_twist) || d(x.elbow_interior, y.elbow_interior) ||
          d(x.forearm_twist, y.forearm_twist) || d(x.wrist_swing, y.wrist_swing)) {
        g |= s == 0 ? figure::Anatomy::kLeftArm : figure::Anatomy::kRightArm;
      }
      const figure::LegAngles &u = a.leg[s], &v = b.leg[s];
      if (d(u.hip_swing, v.hip_swing) || d(u.hip_twist, v.hip_twist) ||
          d(u.knee_interior, v.knee_interior) || d(u.ankle_dorsiflexion, v.ankle_dorsiflexion)) {
        g |= s == 0 ? figure::Anatomy::kLeftLeg : figure::Anatomy::kRightLeg;
      }
    }
    return g;
  };
  int checked = 0;
  for (const auto& c : testing::HumanClips()) {
    SCOPED_TRACE(c.name);
    const skeleton::Skeleton& s = *c.skeleton;
    const int f = c.clip.num_frames / 2;
    std::vector<double> frame(c.clip.Frame(f).begin(), c.clip.Frame(f).end());
    skeleton::Pose pose;
    skeleton::ComputePose(s, frame, &pose);
    const figure::LimitAngles base = c.anatomy->Measure(pose, l);
    for (unsigned bit = 1; bit < figure::Anatomy::kAllGroups; bit <<= 1) {
      skeleton::Pose part;
      skeleton::ComputePose(s, frame, c.anatomy->JointsMeasured(bit), &part);
      EXPECT_EQ(groups_of(c.anatomy->Measure(part, l, bit), c.anatomy->Measure(pose, l, bit)), 0u);
    }
    for (int j = 0; j < s.size(); ++j) {
      for (const auto& rc : s.joint(j).rotation_channels) {
        std::vector<double> turned = frame;
        turned[static_cast<std::size_t>(rc[1])] += 10.0;
        skeleton::ComputePose(s, turned, &pose);
        const unsigned moved = groups_of(base, c.anatomy->Measure(pose, l));
        EXPECT_EQ(moved & ~c.anatomy->GroupsMovedBy(j), 0u) << s.joint(j).name;
        EXPECT_EQ(c.anatomy->GroupsMovedBy(j) & ~moved, 0u) << s.joint(j).name << " " << rc[0];
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

// Every limit matches real data: on the shared human clips, at most 1% of the captured frames lie
// outside it (the limits widened by nothing). Prints each limit's share and the clips beyond it.
TEST(JointLimits, AtMostOnePercentOfCapturedFramesLieOutsideEachLimit) {
  const figure::JointLimits l = figure::DefaultJointLimits();
  const figure::LimitAngles neutral = [] {
    figure::LimitAngles n;
    n.spine.present = n.head.present = true;
    for (int s = 0; s < 2; ++s) {
      n.arm[s].present = n.leg[s].present = true;
    }
    return n;
  }();
  std::map<std::string, int> outside;
  std::map<std::string, std::map<std::string, int>> by_clip;
  int frames = 0;
  int any = 0;
  skeleton::Pose pose;
  for (const auto& c : testing::HumanClips()) {
    for (int f = 0; f < c.clip.num_frames; ++f) {
      skeleton::ComputePose(*c.skeleton, c.clip.Frame(f), &pose);
      const std::vector<figure::LimitViolation> v =
          figure::CheckLimits(l, neutral, c.anatomy->Measure(pose, l), 0.5 * kDegToRad);
      std::set<std::string> angles;
      for (const figure::LimitViolation& x : v) angles.insert(std::string(x.angle));
      for (const std::string& a : angles) {
        ++outside[a];
        ++by_clip[a][c.name];
      }
      ++frames;
      any += v.empty() ? 0 : 1;
    }
  }
  std::printf("  %d captured frames; %.2f%% outside one limit or more\n", frames,
              100.0 * any / frames);
  for (const auto& [angle, n] : outside) {
    std::string clips;
    for (const auto& [clip, k] : by_clip[angle]) clips += " " + clip + " " + std::to_string(k);
    std::printf("  %-14s %5.2f%% of frames outside:%s\n", angle.c_str(), 100.0 * n / frames,
                clips.c_str());
    EXPECT_LE(n, frames / 100) << angle;
  }
}

}  // namespace
}  // namespace mwarp::ik
