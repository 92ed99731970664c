// The retarget's reports and its determinism. The CSV report (one row per written frame: the feet's
// contact, slide, height and penetration, each effector's error) against the independent FK of
// retarget_support.h on the written bytes, and against the JSON report of the same run (the same
// numbers, each written shortest, so equal exactly). A retarget run twice gives the same bytes,
// and a clip whose transfer breaks limits (mocapbank_test_crlf onto the Mixamo rig) leaves none
// broken in its output.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "figure/roles.h"
#include "retarget/retarget.h"
#include "retarget_support.h"
#include "skeleton/skeleton.h"
#include "support/clips.h"

namespace mwarp::retarget {
namespace {

using figure::Role;
using testing::Fk;

constexpr double kReportRel = 1e-3;  // report against this FK: rounding of the written numbers

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) out.push_back(cell);
  return out;
}

double Number(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  EXPECT_EQ(*end, '\0') << "not a number: '" << text << "'";
  return v;
}

Request OntoDaz(const bvh::Clip& source, const bvh::Clip& target, ReportFormat format) {
  Request r;
  r.source = &source;
  r.target = &target;
  r.source_name = "walk.bvh";
  r.target_name = "daz.bvh";
  r.output_name = "out.bvh";
  r.report = format;
  return r;
}

TEST(RetargetReport, CsvRowsAreTheWrittenFramesByIndependentFk) {
  const bvh::Clip whole = mwarp::testing::LoadMocap("cmu_02_01_walk.bvh");
  const bvh::Clip source = bvh::Parse(testing::Cut(whole, 240), "walk.bvh");
  const bvh::Clip rig = mwarp::testing::LoadMocap("cmu_05_20_dance_daz.bvh");
  const bvh::Clip target = testing::TargetOf(rig, "daz.bvh");
  const Outcome csv = retarget::Run(OntoDaz(source, target, ReportFormat::kCsv));
  const Outcome json = retarget::Run(OntoDaz(source, target, ReportFormat::kJson));
  ASSERT_EQ(csv.bvh, json.bvh);
  const nlohmann::json rep = nlohmann::json::parse(json.report);

  std::vector<std::vector<std::string>> rows;
  std::stringstream lines(csv.report);
  std::string line;
  while (std::getline(lines, line)) rows.push_back(Split(line));
  ASSERT_FALSE(rows.empty());
  std::vector<std::string> want = {"frame", "time"};
  for (const auto& f : rep["feet"]) {
    const std::string e = f["effector"].get<std::string>();
    for (const char* k : {"_contact", "_slide", "_height", "_penetration"}) want.push_back(e + k);
  }
  for (const auto& e : rep["effectors"])
    want.push_back(e["effector"].get<std::string>() + "_error");
  ASSERT_EQ(rows[0], want);
  ASSERT_EQ(rep["feet"].size(), 2u);
  ASSERT_EQ(rows.size(), 241u) << "a header and one row per written frame";

  const bvh::Clip got = bvh::Parse(csv.bvh, "out.bvh");
  const figure::RoleMap roles =
      figure::DetectRoles(skeleton::Skeleton(got, skeleton::DetectPositionPolicy(got)));
  const std::vector<Fk> fk = testing::AllFrames(got);
  const double height = testing::RestHeight(got, 1);
  const double ground = rep["ground"]["target"].get<double>();
  const double dt = got.frame_time;
  int contact_frames = 0;
  for (int f = 0; f < got.num_frames; ++f) {
    const std::vector<std::string>& row = rows[static_cast<std::size_t>(f) + 1];
    ASSERT_EQ(row.size(), want.size()) << "frame " << f;
    EXPECT_EQ(Number(row[0]), f);
    EXPECT_DOUBLE_EQ(Number(row[1]), f * dt);
    for (std::size_t side = 0; side < 2; ++side) {
      const nlohmann::json& foot = rep["feet"][side];
      const Role ankle = side == 0 ? Role::kLeftAnkle : Role::kRightAnkle;
      const std::size_t a = static_cast<std::size_t>(roles[ankle]);
      const std::size_t c = 2 + 4 * side;
      const auto fs = static_cast<std::size_t>(f);
      // Against the independent FK.
      const double h = testing::FootLow(fk[fs], testing::Below(got, roles[ankle]), 1) - ground;
      EXPECT_NEAR(Number(row[c + 2]), h, kReportRel * height) << "height, frame " << f;
      Vec3 move = f == 0 ? Vec3::Zero() : Vec3(fk[fs].joint[a] - fk[fs - 1].joint[a]);
      move.y() = 0;
      EXPECT_NEAR(Number(row[c + 1]), move.norm(), kReportRel * height) << "slide, frame " << f;
      EXPECT_EQ(Number(row[c + 3]), std::max(0.0, -Number(row[c + 2]))) << "frame " << f;
      // Against the JSON report of the same run: the same numbers.
      EXPECT_EQ(row[c], foot["contact"][fs].get<bool>() ? "1" : "0");
      EXPECT_EQ(Number(row[c + 1]), foot["slide"][fs].get<double>());
      EXPECT_EQ(Number(row[c + 2]), foot["height"][fs].get<double>());
      EXPECT_EQ(Number(row[c + 3]), foot["penetration"][fs].get<double>());
      contact_frames += row[c] == "1";
    }
    for (std::size_t e = 0; e < rep["effectors"].size(); ++e) {
      EXPECT_EQ(Number(row[10 + e]),
                rep["effectors"][e]["error"][static_cast<std::size_t>(f)].get<double>());
    }
  }
  EXPECT_GT(contact_frames, 0) << "a walk has foot contacts";
  // What a page of the retarget reads (retarget.h Report): both files' names and the counts.
  EXPECT_EQ(rep["source"], "walk.bvh");
  EXPECT_EQ(rep["target"], "daz.bvh");
  EXPECT_EQ(rep["frames"]["count"], 240);
}

// The clip of issue 23's determinism report: its transfer breaks limits on many frames, which the
// limits pass holds; two runs write the same bytes and report the same, and no limit is left
// broken.
TEST(RetargetReport, SameBytesEveryRunAndLimitsHeld) {
  const bvh::Clip source = mwarp::testing::LoadMocap("mocapbank_test_crlf.bvh");
  const bvh::Clip rig = mwarp::testing::LoadMocap("mixamorig_test_freebvh.bvh");
  const bvh::Clip target = testing::TargetOf(rig, "mixamo.bvh");
  Request r = OntoDaz(source, target, ReportFormat::kJson);
  r.source_name = "mocapbank.bvh";
  r.target_name = "mixamo.bvh";
  const Outcome a = retarget::Run(r);
  const Outcome b = retarget::Run(r);
  EXPECT_EQ(a.bvh, b.bvh);
  EXPECT_EQ(a.report, b.report);
  EXPECT_EQ(a.summary.limit_violations, 0) << a.summary_line;
}

}  // namespace
}  // namespace mwarp::retarget
