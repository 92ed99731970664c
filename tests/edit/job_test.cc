// edit::Run, the job of `mwarp edit`: the same bytes as the command line's, the
// options it reports, and 8 jobs at once in one process (also run under ThreadSanitizer by
// scripts/test.sh), each committing its outputs through io::AtomicOutputs, some onto one shared
// destination.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "constraints/constraints.h"
#include "edit/edit.h"
#include "hash/sha256.h"
#include "io/io.h"
#include "support/clips.h"
#include "support/paths.h"

namespace mwarp::edit {
namespace {

namespace fs = std::filesystem;

const std::string kWalk = testing::SourcePath("data/walk.bvh").string();
const std::string kExamples = testing::SourcePath("examples/constraints/").string();
const std::string kGolden = testing::SourcePath("tests/golden/").string();

Request Example(const std::string& name) {
  Request r;
  r.clip = &testing::ClipAt(kWalk);
  r.clip_name = "data/walk.bvh";
  const std::string path = "examples/constraints/" + name + ".json";
  r.constraints = constraints::Parse(io::ReadWholeFile(kExamples + name + ".json"), path);
  r.report = ReportFormat::kJson;
  r.output_name = "walk_" + name + ".bvh";
  return r;
}

// The goldens were written by the binary (scripts/update-golden.sh) with these names: the job
// gives the same bytes.
TEST(Job, GivesTheGoldenBytes) {
  for (const char* name : {"reach_and_wave", "several_effectors", "step_on_box"}) {
    Request r = Example(name);
    r.output_name = "walk_" + std::string(name) + ".bvh";
    const Outcome o = edit::Run(r);
    EXPECT_EQ(o.exit, ExitCode::kOk) << name;
    EXPECT_EQ(o.bvh.str(), io::ReadWholeFile(kGolden + "walk_" + name + ".bvh")) << name;
    EXPECT_EQ(o.report, io::ReadWholeFile(kGolden + "walk_" + name + ".report.json")) << name;
    EXPECT_TRUE(o.unmet.empty());
  }
}

// The request's options reach the report; --k is applied to constraints without their own k;
// strict leaves nothing to write when a constraint is unmet.
TEST(Job, OptionsStrictAndTheDefaultRadius) {
  Request r = Example("reach_and_wave");
  r.options.k = 3;
  r.options.swivel = ik::SwivelMode::kTable;
  r.options.soft_reach = 0.05;
  r.options.position_channels = skeleton::PositionMode::kAdd;
  Outcome o = edit::Run(r);
  const nlohmann::json j = nlohmann::json::parse(o.report);
  EXPECT_EQ(j["options"]["k"], 3);
  EXPECT_EQ(j["options"]["swivel"], "table");
  EXPECT_EQ(j["options"]["soft_reach"], 0.05);
  // reach_and_wave: defaults.k is 12, constraints 0 and 4 set k = 20, the others take --k.
  EXPECT_EQ(j["constraints"][0]["k"], 20);
  EXPECT_EQ(j["constraints"][1]["k"], 3);
  EXPECT_EQ(j["output"]["sha256"], hash::Sha256Hex(o.bvh.str()));

  Request far = Example("reach_and_wave");
  far.constraints.constraints[1].target = Vec3(0, 1e4, 0);  // an offset far out of reach
  far.options.strict = true;
  o = edit::Run(far);
  EXPECT_EQ(o.exit, ExitCode::kUnreachable);
  EXPECT_EQ(o.bvh.size(), 0u);
  EXPECT_TRUE(o.report.empty());
  ASSERT_EQ(o.unmet, std::vector<int>{1});
  ASSERT_EQ(UnmetMessages(o).size(), 1u);
  EXPECT_EQ(
      UnmetMessages(o)[0].rfind("constraints[1] (right_hand at frame 52) not met: unreachable", 0),
      0u)
      << UnmetMessages(o)[0];
  EXPECT_NE(Summary(o).find("4 of 5 constraints met, 1 unreachable"), std::string::npos);
}

// Eight jobs at once, each writing its pair; four of them onto one shared destination. Every
// job's bytes equal the same job run alone, and the shared pair belongs together (the report
// names the BVH beside it by its hash).
TEST(Job, EightJobsRunAndCommitAtOnce) {
  const fs::path dir = fs::temp_directory_path() / ("mwarp_job_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::vector<std::string> names = {"reach_and_wave",     "raise_hand_gesture", "kick_higher",
                                          "look_behind",        "several_effectors",  "step_on_box",
                                          "out_of_reach_chest", "root_step_up"};
  std::vector<Outcome> alone;
  for (const std::string& n : names) alone.push_back(edit::Run(Example(n)));
  std::vector<Outcome> together(names.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < names.size(); ++i) {
    threads.emplace_back([&, i] {
      Request r = Example(names[i]);
      const bool shared = i % 2 == 0;
      const std::string base = shared ? "shared" : names[i];
      r.output_name = base + ".bvh";
      together[i] = edit::Run(r);
      io::AtomicOutputs out;
      out.Add((dir / (base + ".bvh")).string(), together[i].bvh.str());
      out.Add((dir / (base + ".json")).string(), together[i].report);
      out.Commit();
    });
  }
  for (std::thread& t : threads) t.join();
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(together[i].bvh.str(), alone[i].bvh.str()) << names[i];
    if (i % 2 == 1) {
      EXPECT_EQ(io::ReadWholeFile((dir / (names[i] + ".bvh")).string()), alone[i].bvh.str());
    }
  }
  const std::string bvh = io::ReadWholeFile((dir / "shared.bvh").string());
  const nlohmann::json report =
      nlohmann::json::parse(io::ReadWholeFile((dir / "shared.json").string()));
  EXPECT_EQ(report["output"]["sha256"], hash::Sha256Hex(bvh));
  // Nothing but the outputs is left: no temporary, no commit record, no lock file (io.h: lock
  // files live only during a commit).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    EXPECT_TRUE(f[0] != '.' && (f.ends_with(".bvh") || f.ends_with(".json"))) << f;
    ++files;
  }
  EXPECT_EQ(files, 2 + 2 * 4);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mwarp::edit
