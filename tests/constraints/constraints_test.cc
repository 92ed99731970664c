// Constraint files v1: parsing, every validation rule's message, and the checks against a clip.
//
// Truth: the expected values are written by hand from the JSON texts below; the Euler conversion
// is checked against products of single-axis rotations (core AxisRotation), not against the code
// under test.
#include "constraints/constraints.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "core/error.h"
#include "core/euler.h"
#include "figure/roles.h"
#include "io/io.h"
#include "load/load.h"
#include "skeleton/skeleton.h"
#include "support/paths.h"

namespace mwarp::constraints {
namespace {

// The example of issue 2, verbatim.
constexpr const char* kExample = R"({ "version": 1,
  "skeleton": { "roles": { "right_wrist": "RightHand" } },
  "defaults": { "k": 20 },
  "constraints": [
    { "frame": 120, "effector": "right_hand", "position": [12.5, 140.0, 30.2], "k": 30 },
    { "frame": 200, "effector": "left_foot", "offset": [0, 10, 0], "k": 15 },
    { "frame": 300, "effector": "left_hand", "position": [1, 2, 3], "elbow": [0, 120, 10],
      "orientation": { "euler_deg": [10, 20, 30], "order": "ZXY" } },
    { "frame": 64, "effector": "head", "offset": [5, 0, 0], "orientation": { "quaternion": [1, 0, 0, 0] } },
    { "frame": 50, "effector": "root", "offset": [0, 5, 0] } ] })";

TEST(Constraints, ParsesTheIssueExample) {
  const ConstraintSet set = Parse(kExample, "edit.json");
  EXPECT_EQ(set.source, "edit.json");
  EXPECT_EQ(set.role_overrides, (figure::RoleOverrides{{"right_wrist", "RightHand"}}));
  EXPECT_EQ(set.default_k, 20);
  ASSERT_EQ(set.constraints.size(), 5u);

  const Constraint& c0 = set.constraints[0];
  EXPECT_EQ(c0.index, 0);
  EXPECT_EQ(c0.frame, 120);
  EXPECT_EQ(c0.effector, Effector::kRightHand);
  EXPECT_FALSE(c0.is_offset);
  EXPECT_EQ(c0.target, Vec3(12.5, 140.0, 30.2));  // exact: parsed doubles of the same literals
  EXPECT_EQ(c0.k, 30);
  EXPECT_FALSE(c0.orientation);
  EXPECT_FALSE(c0.elbow);

  const Constraint& c1 = set.constraints[1];
  EXPECT_EQ(c1.effector, Effector::kLeftFoot);
  EXPECT_TRUE(c1.is_offset);
  EXPECT_EQ(c1.target, Vec3(0, 10, 0));
  EXPECT_EQ(c1.k, 15);

  const Constraint& c2 = set.constraints[2];
  EXPECT_EQ(c2.effector, Effector::kLeftHand);
  ASSERT_TRUE(c2.elbow);
  EXPECT_EQ(*c2.elbow, Vec3(0, 120, 10));
  ASSERT_TRUE(c2.orientation);
  EXPECT_EQ(c2.k, 20);  // defaults.k
  // ZXY intrinsic: R = Rz(10 deg) * Rx(20 deg) * Ry(30 deg). 1e-12: a few roundings of unit-size
  // products.
  const Mat3 expected = AxisRotation(2, 10 * kDegToRad) * AxisRotation(0, 20 * kDegToRad) *
                        AxisRotation(1, 30 * kDegToRad);
  EXPECT_LT((c2.orientation->toRotationMatrix() - expected).norm(), 1e-12);
  EXPECT_NEAR(c2.orientation->norm(), 1.0, 1e-15);

  const Constraint& c3 = set.constraints[3];
  EXPECT_EQ(c3.effector, Effector::kHead);
  ASSERT_TRUE(c3.orientation);
  EXPECT_EQ(c3.orientation->w(), 1.0);
  EXPECT_EQ(c3.orientation->vec(), Vec3::Zero());

  EXPECT_EQ(set.constraints[4].effector, Effector::kRoot);
  EXPECT_EQ(set.constraints[4].index, 4);
}

TEST(Constraints, DefaultKIs20WithoutDefaults) {
  const ConstraintSet set = Parse(
      R"({"version": 1, "constraints": [{"frame": 0, "effector": "head", "offset": [0,0,1]}]})",
      "a.json");
  EXPECT_EQ(set.default_k, 20);
  EXPECT_EQ(set.constraints.at(0).k, 20);
  const ConstraintSet zero = Parse(
      R"({"version": 1, "defaults": {"k": 0}, "constraints": [{"frame": 3, "effector": "head", "offset": [0,0,1]}]})",
      "a.json");
  EXPECT_EQ(zero.constraints.at(0).k, 0);
}

TEST(Constraints, QuaternionIsNormalisedAndInWxyzOrder) {
  const ConstraintSet set = Parse(
      R"({"version": 1, "constraints": [{"frame": 0, "effector": "right_hand",
          "position": [0, 0, 0], "orientation": {"quaternion": [0, 0, 0, 2]}}]})",
      "q.json");
  const Quat q = *set.constraints.at(0).orientation;
  // [w, x, y, z] = [0, 0, 0, 2] normalises to a half turn about Z.
  EXPECT_EQ(q.w(), 0.0);
  EXPECT_EQ(q.z(), 1.0);
  EXPECT_EQ(q.x(), 0.0);
  EXPECT_EQ(q.y(), 0.0);
}

// An orientation alone keeps the position: an offset of zero (issue 12).
TEST(Constraints, OrientationOnlyGoalKeepsThePosition) {
  const ConstraintSet set = Parse(
      R"({"version": 1, "constraints": [{"frame": 3, "effector": "head",
          "orientation": {"euler_deg": [0, 30, 0], "order": "ZXY"}}]})",
      "o.json");
  const Constraint& c = set.constraints.at(0);
  EXPECT_TRUE(c.is_offset);
  EXPECT_EQ(c.target, Vec3::Zero());
  ASSERT_TRUE(c.orientation.has_value());
}

TEST(Constraints, RelativeOrientations) {
  const ConstraintSet set = Parse(
      R"({"version": 1, "constraints": [
          {"frame": 3, "effector": "head", "orientation": "keep", "offset": [0, 1, 0]},
          {"frame": 4, "effector": "right_hand", "orientation": {"rotate_deg": [0, 30, 0]}},
          {"frame": 5, "effector": "left_foot",
           "orientation": {"rotate_deg": [10, 0, 0], "frame": "parent"}}]})",
      "r.json");
  const auto& c = set.constraints;
  ASSERT_TRUE(c[0].relative && c[1].relative && c[2].relative);
  EXPECT_FALSE(c[0].orientation || c[1].orientation || c[2].orientation);
  EXPECT_EQ(c[0].relative->rotation, Vec3::Zero());
  EXPECT_NEAR(c[1].relative->rotation.y(), 30 * kDegToRad, 1e-15);
  EXPECT_FALSE(c[1].relative->parent_frame);
  EXPECT_TRUE(c[2].relative->parent_frame);
  EXPECT_TRUE(c[1].is_offset);  // orientation alone: the position is kept
}

TEST(Constraints, EveryEffectorNameRoundTrips) {
  const std::vector<std::pair<std::string, Effector>> all = {
      {"left_hand", Effector::kLeftHand}, {"right_hand", Effector::kRightHand},
      {"left_foot", Effector::kLeftFoot}, {"right_foot", Effector::kRightFoot},
      {"head", Effector::kHead},          {"root", Effector::kRoot}};
  for (const auto& [name, e] : all) {
    EXPECT_EQ(EffectorName(e), name);
    const ConstraintSet set = Parse(R"({"version": 1, "constraints": [{"frame": 1, "effector": ")" +
                                        name + R"(", "offset": [1, 2, 3]}]})",
                                    "e.json");
    EXPECT_EQ(set.constraints.at(0).effector, e);
  }
}

struct BadCase {
  const char* json;
  const char* message;  // what() without the "bad.json: error: " prefix
};

// One case per rule of constraints.h (and per branch of each rule).
const BadCase kBadCases[] = {
    {R"([])", "expected a JSON object at the top level, found an array of 0"},
    {R"({"constraints": []})", "version: missing; expected 1"},
    {R"({"version": 2, "constraints": []})", "version: expected 1, found 2"},
    {R"({"version": "1", "constraints": []})", "version: expected 1, found string \"1\""},
    {R"({"version": 1.0, "constraints": []})", "version: expected 1, found 1.0"},
    {R"({"version": 1, "constraints": [], "extra": 1})",
     "extra: unknown key; expected one of version, units, axes, skeleton, defaults, constraints"},
    {R"({"version": 1, "units": "cm", "constraints": []})",
     "units: expected one of file, height, found string \"cm\""},
    {R"({"version": 1, "defaults": {"k": 2, "k_seconds": 1}, "constraints": []})",
     "defaults: expected exactly one of k and k_seconds, found both"},
    {R"({"version": 1, "defaults": {"k_seconds": -1}, "constraints": []})",
     "defaults.k_seconds: expected a number of seconds >= 0, found -1.0"},
    {R"({"version": 1, "constraints": [{"frame": 1, "time": 1, "effector": "head", "offset": [0,0,0]}]})",
     "constraints[0]: expected exactly one of frame and time, found both"},
    {R"({"version": 1, "constraints": [{"time": -0.5, "effector": "head", "offset": [0,0,0]}]})",
     "constraints[0].time: expected a number of seconds >= 0, found -0.5"},
    {R"({"version": 1, "constraints": [{"time": 1e10, "effector": "head", "offset": [0,0,0]}]})",
     "constraints[0].time: expected a number of magnitude at most 1e9, found 10000000000.0"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0], "k": 1, "k_seconds": 1}]})",
     "constraints[0]: expected exactly one of k and k_seconds, found both"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0], "relative_to": "chest"}]})",
     "constraints[0].relative_to: only allowed with position"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "root", "position": [0,0,0], "relative_to": "chest"}]})",
     "constraints[0].relative_to: only allowed on left_hand, right_hand, left_foot, right_foot and "
     "head, found effector root"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "position": [0,0,0], "relative_to": "Hips"}]})",
     "constraints[0].relative_to: expected an effector or a role: left_hand, right_hand, "
     "left_foot, right_foot, head, root, hips, chest, neck, left_collar, left_shoulder, "
     "left_elbow, left_wrist, right_collar, right_shoulder, right_elbow, right_wrist, left_hip, "
     "left_knee, left_ankle, right_hip, right_knee or right_ankle, found string \"Hips\""},
    {R"({"version": 1})", "constraints: missing; expected an array"},
    {R"({"version": 1, "constraints": {}})", "constraints: expected an array, found an object"},
    {R"({"version": 1, "skeleton": [], "constraints": []})",
     "skeleton: expected an object, found an array of 0"},
    {R"({"version": 1, "skeleton": {"bones": {}}, "constraints": []})",
     "skeleton.bones: unknown key; expected one of roles"},
    {R"({"version": 1, "skeleton": {"roles": {"right_hand": "X"}}, "constraints": []})",
     "skeleton.roles.right_hand: unknown role"},
    {R"({"version": 1, "skeleton": {"roles": {"right_wrist": 5}}, "constraints": []})",
     "skeleton.roles.right_wrist: expected a joint name (string), found 5"},
    {R"({"version": 1, "defaults": {"k": -1}, "constraints": []})",
     "defaults.k: expected an integer >= 0, found -1"},
    {R"({"version": 1, "defaults": {"k": 2.5}, "constraints": []})",
     "defaults.k: expected an integer >= 0, found 2.5"},
    {R"({"version": 1, "defaults": {"radius": 3}, "constraints": []})",
     "defaults.radius: unknown key; expected one of k, k_seconds"},
    {R"({"version": 1, "constraints": [3]})", "constraints[0]: expected an object, found 3"},
    {R"({"version": 1, "constraints": [{"effector": "head", "offset": [0,0,0]}]})",
     "constraints[0]: expected exactly one of frame and time, found neither"},
    {R"({"version": 1, "constraints": [{"frame": 1.5, "effector": "head", "offset": [0,0,0]}]})",
     "constraints[0].frame: expected an integer >= 0, found 1.5"},
    {R"({"version": 1, "constraints": [{"frame": -3, "effector": "head", "offset": [0,0,0]}]})",
     "constraints[0].frame: expected an integer >= 0, found -3"},
    {R"({"version": 1, "constraints": [{"frame": "7", "effector": "head", "offset": [0,0,0]}]})",
     "constraints[0].frame: expected an integer >= 0, found string \"7\""},
    {R"({"version": 1, "constraints": [{"frame": 1, "offset": [0,0,0]}]})",
     "constraints[0].effector: missing; expected one of left_hand, right_hand, left_foot, "
     "right_foot, head, root"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "left_arm", "offset": [0,0,0]}]})",
     "constraints[0].effector: expected one of left_hand, right_hand, left_foot, right_foot, head, "
     "root, found string \"left_arm\""},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "orientation": "hold"}]})",
     "constraints[0].orientation: expected \"keep\" or an object, found string \"hold\""},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head",
        "orientation": {"rotate_deg": [0, 1, 0], "quaternion": [1, 0, 0, 0]}}]})",
     "constraints[0].orientation.quaternion: not allowed with rotate_deg"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head",
        "orientation": {"rotate_deg": [0, 1, 0], "frame": "local"}}]})",
     "constraints[0].orientation.frame: expected one of world, parent, found string \"local\""},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head",
        "orientation": {"euler_deg": [0, 1, 0], "order": "ZXY", "frame": "world"}}]})",
     "constraints[0].orientation.frame: only allowed with rotate_deg"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head"}]})",
     "constraints[0]: expected one of position, offset and hold (or an orientation alone), "
     "found none"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "position": [0,0,0],
        "offset": [0,0,0]}]})",
     "constraints[0]: expected exactly one of position and offset, found both"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "position": [1, 2]}]})",
     "constraints[0].position: expected 3 numbers, found 2"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": "up"}]})",
     "constraints[0].offset: expected 3 numbers, found string \"up\""},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [1, null, 2]}]})",
     "constraints[0].offset[1]: expected a number, found null"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0], "K": 3}]})",
     "constraints[0].K: unknown key; expected one of frame, time, effector, position, offset, "
     "hold, relative_to, orientation, elbow, k, k_seconds"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0], "k": -2}]})",
     "constraints[0].k: expected an integer >= 0, found -2"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0], "k": 1.5}]})",
     "constraints[0].k: expected an integer >= 0, found 1.5"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "elbow": [0, 1, 0]}]})",
     "constraints[0].elbow: only allowed on left_hand and right_hand, found effector head"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "right_hand", "offset": [0,0,0],
        "elbow": [0, 1]}]})",
     "constraints[0].elbow: expected 3 numbers, found 2"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "root", "offset": [0,0,0],
        "orientation": {"quaternion": [1, 0, 0, 0]}}]})",
     "constraints[0].orientation: only allowed on left_hand, right_hand, left_foot, right_foot "
     "and head, found effector root"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": [1, 0, 0, 0]}]})",
     "constraints[0].orientation: expected \"keep\" or an object, found an array of 4"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {}}]})",
     "constraints[0].orientation: expected one of quaternion, euler_deg and rotate_deg (or "
     "\"keep\"), found none"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {"quaternion": [1, 0, 0, 0], "euler_deg": [0, 0, 0]}}]})",
     "constraints[0].orientation: expected exactly one of quaternion and euler_deg, found both"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {"quaternion": [0, 0, 0, 0]}}]})",
     "constraints[0].orientation.quaternion: expected a non-zero quaternion [w, x, y, z], found "
     "norm 0.0"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {"quaternion": [1, 0, 0]}}]})",
     "constraints[0].orientation.quaternion: expected 4 numbers, found 3"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {"quaternion": [1, 0, 0, 0], "order": "ZXY"}}]})",
     "constraints[0].orientation.order: only allowed with euler_deg"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {"euler_deg": [1, 2, 3]}}]})",
     "constraints[0].orientation.order: missing; expected e.g. \"ZXY\""},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {"euler_deg": [1, 2, 3], "order": "ZXX"}}]})",
     "constraints[0].orientation.order: expected three distinct letters of X, Y, Z such as "
     "\"ZXY\", found string \"ZXX\""},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {"euler_deg": [1, 2, 3], "order": "zxy"}}]})",
     "constraints[0].orientation.order: expected three distinct letters of X, Y, Z such as "
     "\"ZXY\", found string \"zxy\""},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {"euler_deg": [1, 2, 3], "order": "ZXY", "degrees": true}}]})",
     "constraints[0].orientation.degrees: unknown key; expected one of quaternion, euler_deg, "
     "order, rotate_deg, frame"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {"euler_deg": [1, 2, true], "order": "ZXY"}}]})",
     "constraints[0].orientation.euler_deg[2]: expected a number, found true"},
    {R"({"version": 1, "constraints": [
        {"frame": 1, "effector": "head", "offset": [0,0,0]},
        {"frame": 2, "effector": "head", "offset": [0,0,0], "frame": 3}]})",
     "constraints[1].frame: duplicate key"},
    // The role table is read by figure::ReadOverrides, in the roles file's words.
    {R"({"version": 1, "skeleton": {"roles": ["chest"]}, "constraints": []})",
     "skeleton.roles: expected an object of role: joint name, found an array of 1"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "offset": [0,0,0],
        "orientation": {"euler_deg": [1, 2, 3], "order": 5}}]})",
     "constraints[0].orientation.order: expected three distinct letters of X, Y, Z such as "
     "\"ZXY\", found 5"},
    // Checks run in declaration order (constraints.h): version before constraints, frame before
    // effector, types before the rules between keys.
    {R"({"version": 2})", "version: expected 1, found 2"},
    {R"({"version": 1, "constraints": [{"effector": "hand", "frame": -1}]})",
     "constraints[0].frame: expected an integer >= 0, found -1"},
    {R"({"version": 1, "constraints": [{"frame": 1, "effector": "head", "position": [1],
        "offset": [0,0,0]}]})",
     "constraints[0].position: expected 3 numbers, found 1"},
};

TEST(Constraints, EveryRuleHasItsMessage) {
  for (const BadCase& c : kBadCases) {
    SCOPED_TRACE(c.json);
    try {
      Parse(c.json, "bad.json");
      ADD_FAILURE() << "accepted; expected: " << c.message;
    } catch (const InputError& e) {
      EXPECT_EQ(e.message(), c.message);
      EXPECT_EQ(std::string(e.what()), std::string("bad.json: error: ") + c.message);
      EXPECT_EQ(e.line(), 0);
    }
  }
}

struct SyntaxCase {
  const char* json;
  int line;
  int column;
};

TEST(Constraints, BrokenJsonGivesLineAndColumn) {
  // Positions counted by hand: the byte where the parser notices the problem.
  const SyntaxCase cases[] = {
      {"{\"version\": 1,\n \"constraints\": [],\n}", 3, 1},      // trailing comma before '}'
      {"{\"version\": 1, // v1\n \"constraints\": []}", 1, 16},  // comment
      {"{\"version\": 1,\r\n  \"constraints\": [}", 2, 19},      // CRLF; ']' expected, '}' found
      {"{\"version\": 1, \"constraints\": [", 1, 32},            // truncated: end of input
      {"{\"version\": tru}", 1, 16},                             // bad literal
      {"", 1, 1},                                                // empty file
  };
  for (const SyntaxCase& c : cases) {
    SCOPED_TRACE(c.json);
    try {
      Parse(c.json, "s.json");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "s.json");
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.column(), c.column) << e.what();
      EXPECT_EQ(e.message().rfind("invalid JSON: ", 0), 0u) << e.what();
      // nlohmann's own "[json.exception...] ... at line L, column C:" prefix is not repeated.
      EXPECT_EQ(e.message().find("json.exception"), std::string::npos) << e.what();
    }
  }
}

TEST(Constraints, NumberBeyondDoubleRangeIsLocated) {
  // JSON has no NaN or Inf; the only way to a non-finite number is overflow, which the JSON
  // reader rejects with the number's position (line 2, column 18, counted by hand).
  try {
    Parse("{\"version\": 1,\n \"constraints\": [1e999]}", "big.json");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "big.json:2:18: error: invalid JSON: number overflow parsing '1e999' (beyond the "
              "range of a double)");
  }
}

TEST(Constraints, ReadFileReadsAndNamesTheFile) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / "mwarp_constraints_test_read.json";
  std::ofstream(p, std::ios::binary) << kExample;
  const ConstraintSet set = load::ReadConstraints(p.string());
  std::filesystem::remove(p);
  EXPECT_EQ(set.source, p.string());
  EXPECT_EQ(set.constraints.size(), 5u);
  EXPECT_THROW(load::ReadConstraints("/nonexistent/dir/c.json"), IoError);
}

TEST(Constraints, TheEffectorTableNamesRolesChainsAndFields) {
  using figure::Role;
  auto roles_of = [](Effector e) {
    const std::span<const Role> r = Info(e).roles;
    return std::vector<Role>(r.begin(), r.end());
  };
  EXPECT_EQ(roles_of(Effector::kRightHand),
            (std::vector<Role>{Role::kChest, Role::kRightCollar, Role::kRightShoulder,
                               Role::kRightElbow, Role::kRightWrist}));
  EXPECT_EQ(roles_of(Effector::kLeftHand),
            (std::vector<Role>{Role::kChest, Role::kLeftCollar, Role::kLeftShoulder,
                               Role::kLeftElbow, Role::kLeftWrist}));
  EXPECT_EQ(roles_of(Effector::kLeftFoot),
            (std::vector<Role>{Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle}));
  EXPECT_EQ(roles_of(Effector::kRightFoot),
            (std::vector<Role>{Role::kRightHip, Role::kRightKnee, Role::kRightAnkle}));
  EXPECT_EQ(roles_of(Effector::kHead), (std::vector<Role>{Role::kChest, Role::kNeck, Role::kHead}));
  EXPECT_TRUE(roles_of(Effector::kRoot).empty());
  EXPECT_EQ(EffectorRole(Effector::kLeftFoot), Role::kLeftAnkle);
  EXPECT_EQ(EffectorRole(Effector::kRoot), std::nullopt);
  // In Effector order, each row its own effector; sides and chains as the solvers take them.
  ASSERT_EQ(Effectors().size(), 6u);
  for (std::size_t i = 0; i < Effectors().size(); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(Effectors()[i].effector), i);
  }
  EXPECT_EQ(Info(Effector::kLeftHand).chain, Chain::kArm);
  EXPECT_EQ(Info(Effector::kLeftHand).side, 0);
  EXPECT_EQ(Info(Effector::kRightFoot).chain, Chain::kLeg);
  EXPECT_EQ(Info(Effector::kRightFoot).side, 1);
  EXPECT_EQ(Info(Effector::kHead).chain, Chain::kHead);
  EXPECT_EQ(Info(Effector::kRoot).chain, Chain::kRoot);
  EXPECT_EQ(EffectorNames([](const EffectorInfo& e) { return e.elbow; }),
            "left_hand and right_hand");
}

// The README's list of effectors is the table's: every name with the joint it is on, and no other.
TEST(Constraints, TheReadmeListsTheEffectorTable) {
  const std::string readme = io::ReadWholeFile(testing::SourcePath("README.md").string());
  const std::string begin = "<!-- effectors: from src/constraints/constraints.cc kEffectors -->";
  const std::string end = "<!-- /effectors -->";
  const std::size_t a = readme.find(begin);
  const std::size_t b = readme.find(end);
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  std::string want =
      begin + "\n| effector | its target is on | also accepts |\n| --- | --- | --- |\n";
  for (const EffectorInfo& e : Effectors()) {
    std::string fields;
    if (e.orientation) fields += "`orientation`";
    if (e.elbow) fields += std::string(fields.empty() ? "" : ", ") + "`elbow`";
    want += "| `" + std::string(e.name) + "` | " + std::string(e.what) + " | " +
            (fields.empty() ? std::string("-") : fields) + " |\n";
  }
  EXPECT_EQ(readme.substr(a, b - a), want);
}

// A small clip: Hips (6 channels) -> Chest -> Neck -> Head, and one right arm. 10 frames.
bvh::Clip SmallClip(bool root_positions) {
  std::string text = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n";
  text += root_positions
              ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
              : "  CHANNELS 3 Zrotation Xrotation Yrotation\n";
  text += R"(  JOINT Chest
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Neck
    {
      OFFSET 0 10 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT Head
      {
        OFFSET 0 5 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        End Site
        {
          OFFSET 0 5 0
        }
      }
    }
    JOINT RightCollar
    {
      OFFSET -2 8 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT RightShoulder
      {
        OFFSET -3 0 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        JOINT RightElbow
        {
          OFFSET -6 0 0
          CHANNELS 3 Zrotation Xrotation Yrotation
          JOINT RightWrist
          {
            OFFSET -5 0 0
            CHANNELS 3 Zrotation Xrotation Yrotation
            End Site
            {
              OFFSET -2 0 0
            }
          }
        }
      }
    }
  }
}
MOTION
Frames: 10
Frame Time: 0.1
)";
  const int channels = (root_positions ? 6 : 3) + 7 * 3;
  for (int f = 0; f < 10; ++f) {
    std::string line;
    for (int c = 0; c < channels; ++c) line += c == 0 ? "0" : " 0";
    text += line + "\n";
  }
  return bvh::Parse(text, "small.bvh");
}

void ExpectCheckError(const std::string& json, const bvh::Clip& clip, const std::string& message) {
  SCOPED_TRACE(json);
  const skeleton::Skeleton s(clip, skeleton::DetectPositionPolicy(clip));
  const figure::RoleMap map = figure::DetectRoles(s);
  const ConstraintSet set = Parse(json, "c.json");
  try {
    CheckAgainstClip(set, clip.num_frames, map, s);
    ADD_FAILURE() << "accepted; expected: " << message;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "c.json: error: " + message);
  }
}

TEST(CheckAgainstClip, AcceptsValidConstraints) {
  const bvh::Clip clip = SmallClip(true);
  const skeleton::Skeleton s(clip, skeleton::DetectPositionPolicy(clip));
  const figure::RoleMap map = figure::DetectRoles(s);
  const ConstraintSet set = Parse(R"({"version": 1, "constraints": [
      {"frame": 0, "effector": "right_hand", "position": [0, 0, 0]},
      {"frame": 9, "effector": "right_hand", "offset": [0, 1, 0]},
      {"frame": 9, "effector": "head", "offset": [0, 1, 0]},
      {"frame": 5, "effector": "root", "offset": [0, 1, 0]}]})",
                                  "c.json");
  EXPECT_NO_THROW(CheckAgainstClip(set, clip.num_frames, map, s));
}

TEST(CheckAgainstClip, FrameOutsideTheClip) {
  ExpectCheckError(R"({"version": 1, "constraints": [
      {"frame": 0, "effector": "head", "offset": [0, 1, 0]},
      {"frame": 10, "effector": "head", "offset": [0, 1, 0]}]})",
                   SmallClip(true),
                   "constraints[1].frame = 10 is outside [0, 9] (the clip has 10 frames)");
}

TEST(CheckAgainstClip, EffectorRolesMustBeMapped) {
  ExpectCheckError(R"({"version": 1, "constraints": [
      {"frame": 2, "effector": "left_hand", "position": [0, 1, 0]}]})",
                   SmallClip(true),
                   "constraints[0].effector: left_hand needs roles that are not mapped in this "
                   "clip: left_collar, left_shoulder, left_elbow, left_wrist (map them in "
                   "skeleton.roles or with --roles)");
  ExpectCheckError(R"({"version": 1, "constraints": [
      {"frame": 2, "effector": "right_foot", "position": [0, 1, 0]}]})",
                   SmallClip(true),
                   "constraints[0].effector: right_foot needs roles that are not mapped in this "
                   "clip: right_hip, right_knee, right_ankle (map them in skeleton.roles or with "
                   "--roles)");
}

TEST(CheckAgainstClip, RelativeToNeedsItsRoleMapped) {
  ExpectCheckError(R"({"version": 1, "constraints": [
      {"frame": 2, "effector": "right_hand", "position": [0, 1, 0], "relative_to": "left_knee"}]})",
                   SmallClip(true),
                   "constraints[0].relative_to: left_knee needs the role left_knee, which is not "
                   "mapped in this clip (map it in skeleton.roles or with --roles)");
}

TEST(CheckAgainstClip, RootNeedsPositionChannels) {
  ExpectCheckError(R"({"version": 1, "constraints": [
      {"frame": 2, "effector": "root", "offset": [0, 1, 0]}]})",
                   SmallClip(false),
                   "constraints[0].effector: root needs position channels on the root joint "
                   "\"Hips\", which has none");
}

TEST(CheckAgainstClip, TwoConstraintsOnOneEffectorAtOneFrame) {
  ExpectCheckError(R"({"version": 1, "constraints": [
      {"frame": 4, "effector": "right_hand", "position": [0, 1, 0]},
      {"frame": 4, "effector": "head", "offset": [0, 1, 0]},
      {"frame": 4, "effector": "right_hand", "offset": [0, 1, 0]}]})",
                   SmallClip(true),
                   "constraints[2].frame: constraints[0] and constraints[2] both constrain "
                   "right_hand at frame 4");
}

}  // namespace
}  // namespace mwarp::constraints
