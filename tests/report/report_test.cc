// report: the JSON form parses back to the same numbers, the CSV form has both tables and quotes
// fields that need it.
#include "report/report.h"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

namespace mwarp::report {
namespace {

Report Sample() {
  Report r;
  r.clip = "in.bvh";
  r.constraints = "c.json";
  ConstraintRecord c;
  c.index = 0;
  c.frame = 7;
  c.k = 5;
  c.window_first = 2;
  c.window_last = 12;
  c.effector = "right_hand";
  c.joint = "Right,Hand";  // BVH joint names may hold any character but white space
  c.target = Vec3(1.0, 0.1, -2.5);
  c.achieved = Vec3(1.0, 0.1 + 1e-17, -2.5);
  c.error = 1e-17;
  c.status = "reached_with_collar";
  c.met = true;
  c.adjustments = {"collar"};
  c.clamped = {"Right,Hand", "RightArm"};
  c.phi_deg = 42.0;
  r.constraint_records.push_back(c);
  for (int f = 0; f < 3; ++f) {
    FrameRecord fr;
    fr.frame = f;
    fr.changed = f == 1;
    fr.channels_changed = f == 1 ? 3 : 0;
    fr.max_angle_change_deg = f == 1 ? 0.1 + 0.2 : 0.0;
    fr.root_displacement = Vec3(0, f == 1 ? -0.0 : 0.0, 1e-300);
    r.frame_records.push_back(fr);
  }
  r.met = 1;
  r.frames_changed = 1;
  return r;
}

TEST(Report, JsonRoundTripsEveryNumberExactly) {
  const Report r = Sample();
  const nlohmann::json j = nlohmann::json::parse(ToJson(r));
  EXPECT_EQ(j["summary"]["met"], 1);
  EXPECT_EQ(j["summary"]["limited"], 0);
  EXPECT_EQ(j["summary"]["unreachable"], 0);
  EXPECT_EQ(j["constraints"][0]["met"], true);
  EXPECT_EQ(j["constraints"][0]["k"], 5);
  EXPECT_EQ(j["constraints"][0]["window"], nlohmann::json::array({2, 12}));
  EXPECT_EQ(j["constraints"][0]["joint"], "Right,Hand");
  EXPECT_EQ(j["constraints"][0]["achieved"][1].get<double>(), 0.1 + 1e-17);
  EXPECT_TRUE(j["constraints"][0]["beta_deg"].is_null());
  EXPECT_EQ(j["constraints"][0]["phi_deg"].get<double>(), 42.0);
  ASSERT_EQ(j["frames"].size(), 3u);
  EXPECT_EQ(j["frames"][1]["max_angle_change_deg"].get<double>(), 0.1 + 0.2);  // shortest form
  EXPECT_EQ(j["frames"][2]["root_displacement"][2].get<double>(), 1e-300);
  EXPECT_EQ(j["frames"][1]["changed"], true);
  // The compact frame lines are valid JSON numbers: integral doubles keep their ".0".
  EXPECT_NE(ToJson(r).find("\"max_angle_change_deg\": 0.0,"), std::string::npos);
}

// The run's settings in their fixed order, nulls for what was not given.
TEST(Report, OptionsAreWrittenInOrder) {
  Report r;
  r.options.k = 12;
  r.options.position_others = "replace";
  const std::string json = ToJson(r);
  const std::size_t at = json.find("\"options\"");
  ASSERT_NE(at, std::string::npos);
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(json)["options"];
  EXPECT_EQ(
      j.dump(),
      R"({"swivel":"keep","soft_reach":0.0,"limits":"built-in","roles":null,"k":12,)"
      R"("strict":false,"position_channels":{"root":"add","others":"replace"},"numbers":"input"})");
}

TEST(Report, JsonWithoutFramesIsValid) {
  Report r;
  const nlohmann::json j = nlohmann::json::parse(ToJson(r));
  EXPECT_TRUE(j["frames"].is_array());
  EXPECT_TRUE(j["frames"].empty());
}

// Every line of the CSV has the header's number of fields (quoted commas not counted).
std::size_t Fields(const std::string& line) {
  std::size_t n = 1;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) ++n;
  }
  return n;
}

TEST(Report, CsvIsOneTableWithQuotes) {
  const std::string csv = ToCsv(Sample());
  EXPECT_EQ(csv.find("\n\n"), std::string::npos);
  std::vector<std::string> lines;
  for (std::size_t at = 0; at < csv.size();) {
    const std::size_t end = csv.find('\n', at);
    lines.push_back(csv.substr(at, end - at));
    at = end + 1;
  }
  ASSERT_EQ(lines.size(), 1u + 1u + 3u);  // header, one constraint, three frames
  EXPECT_EQ(lines[0],
            "record,constraint,frame,k,window_first,window_last,effector,joint,target_x,target_y,"
            "target_z,achieved_x,achieved_y,achieved_z,error,orientation_error_deg,status,met,"
            "adjustments,clamped,phi_deg,beta_deg,warnings,changed,channels_changed,"
            "max_angle_change_deg,root_dx,root_dy,root_dz,limit_corrections,output_path,"
            "output_sha256");
  for (const std::string& line : lines) EXPECT_EQ(Fields(line), 32u) << line;
  EXPECT_TRUE(lines[1].starts_with("constraint,0,7,5,2,12,right_hand,\"Right,Hand\",1,0.1,-2.5,1,"))
      << lines[1];
  EXPECT_TRUE(
      lines[1].ends_with(",reached_with_collar,1,collar,\"Right,Hand;RightArm\",42,,,,,,,,,,,"))
      << lines[1];
  EXPECT_EQ(lines[2], "frame,,0,,,,,,,,,,,,,,,,,,,,,0,0,0,0,0,1e-300,,,");
  EXPECT_EQ(lines[3], "frame,,1,,,,,,,,,,,,,,,,,,,,,1,3,0.30000000000000004,0,-0,1e-300,,,");
  EXPECT_EQ(lines[4], "frame,,2,,,,,,,,,,,,,,,,,,,,,0,0,0,0,0,1e-300,,,");
}

// The report names its BVH: top-level "output" right after "constraints_file" in JSON, the
// row "output" in CSV; left out of both when unset (Sample() leaves it unset, as above).
TEST(Report, OutputNamesTheBvhByPathAndHash) {
  Report r = Sample();
  const std::string hash = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
  EXPECT_EQ(ToJson(r).find("\"output\""), std::string::npos);
  r.output = OutputRecord{"../out/walk,1.bvh", hash};
  const std::string json = ToJson(r);
  const nlohmann::json j = nlohmann::json::parse(json);
  EXPECT_EQ(j["output"]["path"], "../out/walk,1.bvh");
  EXPECT_EQ(j["output"]["sha256"], hash);
  EXPECT_LT(json.find("\"constraints_file\""), json.find("\"output\""));
  EXPECT_LT(json.find("\"output\""), json.find("\"options\""));
  const std::string csv = ToCsv(r);
  const std::string tail =
      "\noutput" + std::string(30, ',') + "\"../out/walk,1.bvh\"," + hash + "\n";
  ASSERT_GE(csv.size(), tail.size());
  EXPECT_EQ(csv.substr(csv.size() - tail.size()), tail);
}

}  // namespace
}  // namespace mwarp::report
