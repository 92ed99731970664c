// Joint limits: the data file equals the built-in defaults; the reader rejects bad files.
#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "ik/ik.h"
#include "io/io.h"

namespace mwarp::ik {
namespace {

const std::string kDataFile = std::string(MWARP_SOURCE_DIR) + "/data/joint_limits.json";

TEST(JointLimits, DataFileEqualsBuiltInDefaults) {
  const JointLimits file = ParseJointLimits(io::ReadWholeFile(kDataFile), kDataFile);
  const JointLimits def = DefaultJointLimits();
  // Degrees -> radians conversion of the same decimal numbers: at most 1 ulp apart.
  const double eps = 1e-15;
  EXPECT_NEAR(file.chest_swing_max, def.chest_swing_max, eps);
  EXPECT_NEAR(file.chest_twist_min, def.chest_twist_min, eps);
  EXPECT_NEAR(file.chest_twist_max, def.chest_twist_max, eps);
  EXPECT_NEAR((file.collar.axis - def.collar.axis).norm(), 0.0, eps);
  EXPECT_NEAR(file.collar.swing_max, def.collar.swing_max, eps);
  EXPECT_NEAR((file.shoulder.axis - def.shoulder.axis).norm(), 0.0, eps);
  EXPECT_NEAR(file.shoulder.swing_max, def.shoulder.swing_max, eps);
  EXPECT_NEAR(file.elbow_interior_min, 30.25 * kDegToRad, eps);
  EXPECT_NEAR(file.wrist_swing_max, def.wrist_swing_max, eps);
  EXPECT_EQ(def.Validate(), "");
}

std::string Minimal(const std::string& extra_wrist = "") {
  return R"({"version": 1,
    "chest": {"swing_max_deg": 30, "twist_min_deg": -30, "twist_max_deg": 30},
    "collar": {"cone_axis": [1, 0, 0], "swing_max_deg": 30},
    "shoulder": {"cone_axis": [1, 0, 1], "swing_max_deg": 130},
    "elbow": {"interior_min_deg": 40},
    "wrist": {"swing_max_deg": 75)" +
         extra_wrist + "}}";
}

TEST(JointLimits, ParsesAnOverride) {
  const JointLimits l = ParseJointLimits(Minimal(), "x.json");
  EXPECT_NEAR(l.elbow_interior_min, 40 * kDegToRad, 1e-15);
  EXPECT_NEAR(l.shoulder.axis.norm(), 1.0, 1e-15);  // normalised on reading
}

void ExpectError(const std::string& text, const std::string& fragment) {
  try {
    ParseJointLimits(text, "x.json");
    ADD_FAILURE() << "no error for " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), "x.json");
  }
}

TEST(JointLimits, RejectsBadFiles) {
  ExpectError(Minimal(", \"bogus\": 1"), "wrist.bogus: unknown key");
  ExpectError(Minimal(", \"swing_max_deg\": 1"), "x.json");  // duplicate key
  ExpectError("{\"version\": 2}", "version");
  ExpectError("{\"version\": 1}", "chest: missing");
  ExpectError("{\"version\": 1,", "x.json:1:");  // broken JSON carries line:column
  std::string bad_axis = Minimal();
  bad_axis.replace(bad_axis.find("[1, 0, 0]"), 9, "[0, 0, 0]");
  ExpectError(bad_axis, "4. cone axes");
  std::string bad_elbow = Minimal();
  bad_elbow.replace(bad_elbow.find("\"interior_min_deg\": 40"), 22, "\"interior_min_deg\": 190");
  ExpectError(bad_elbow, "5. elbow");
}

// The exact messages: the wording every JSON input file shares (json/json.h), as the constraint
// file's tests pin it.
void ExpectMessage(const std::string& text, const std::string& what) {
  try {
    ParseJointLimits(text, "x.json");
    ADD_FAILURE() << "no error for " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), what);
  }
}

TEST(JointLimits, MessagesNameTheJsonPath) {
  ExpectMessage("[]",
                "x.json: error: expected a JSON object at the top level, found an array of 0");
  ExpectMessage("{\"version\": 2}", "x.json: error: version: expected 1, found 2");
  ExpectMessage("{}", "x.json: error: version: missing; expected 1");
  ExpectMessage("{\"version\": 1}", "x.json: error: chest: missing; expected an object");
  ExpectMessage(Minimal(", \"bogus\": 1"),
                "x.json: error: wrist.bogus: unknown key; expected one of swing_max_deg, source, "
                "note");
  ExpectMessage(Minimal(", \"swing_max_deg\": 1"),
                "x.json: error: wrist.swing_max_deg: duplicate key");
  std::string text = Minimal();
  text.replace(text.find("\"twist_min_deg\": -30, "), 22, "");
  ExpectMessage(text, "x.json: error: chest.twist_min_deg: missing; expected a number");
  text = Minimal();
  text.replace(text.find("[1, 0, 0]"), 9, "[1, 0]");
  ExpectMessage(text, "x.json: error: collar.cone_axis: expected 3 numbers, found 2");
  text = Minimal();
  text.replace(text.find("[1, 0, 0]"), 9, "[1e300, 0, 0]");  // its length would overflow
  ExpectMessage(text,
                "x.json: error: collar.cone_axis[0]: expected a number of magnitude at most 1e12, "
                "found 1e+300");
  text = Minimal();
  text.replace(text.find("130"), 3, "\"130\"");
  ExpectMessage(text,
                "x.json: error: shoulder.swing_max_deg: expected a number, found string \"130\"");
  ExpectMessage(Minimal() + "x",
                "x.json:6:36: error: invalid JSON: syntax error while parsing value - invalid "
                "literal; last read: 'x'; expected end of input");
  // Optional sections are objects with their own keys too.
  text = Minimal();
  text.insert(text.size() - 1, ", \"knee\": {\"interior_min\": 45}");
  ExpectMessage(text,
                "x.json: error: knee.interior_min: unknown key; expected one of interior_min_deg, "
                "source, note");
  text = Minimal();
  text.insert(text.size() - 1, ", \"ankle\": [60, 160]");
  ExpectMessage(text, "x.json: error: ankle: expected an object, found an array of 2");
}

TEST(JointLimits, AbsentOptionalSectionsKeepTheBuiltInLimits) {
  const JointLimits l = ParseJointLimits(Minimal(), "x.json");
  const JointLimits def = DefaultJointLimits();
  EXPECT_EQ(l.knee_interior_min, def.knee_interior_min);
  EXPECT_EQ(l.ankle_min, def.ankle_min);
  EXPECT_EQ(l.head_twist_max, def.head_twist_max);
  EXPECT_EQ(l.hip_twist_min, def.hip_twist_min);
  // A present optional section sets its numbers; documentation keys are allowed anywhere.
  std::string text = Minimal();
  text.insert(text.size() - 1,
              ", \"knee\": {\"interior_min_deg\": 50, \"note\": [1, {}]}, \"description\": {}");
  EXPECT_NEAR(ParseJointLimits(text, "x.json").knee_interior_min, 50 * kDegToRad, 1e-15);
}

}  // namespace
}  // namespace mwarp::ik
