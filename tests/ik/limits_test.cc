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

}  // namespace
}  // namespace mwarp::ik
