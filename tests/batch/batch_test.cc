// Unit tests of src/batch (batch.h): manifests (JSON Lines, CSV), folder jobs, shards, results
// lines and fingerprints. The binary's behaviour (bytes equal to `mwarp edit`, kills, resume,
// shards, Slurm) is tested end to end by the scripts beside this file and in tests/infra.
#include "batch/batch.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"

namespace mwarp::batch {
namespace {

namespace fs = std::filesystem;

std::string ErrorOf(const std::string& text, const std::string& source = "m.jsonl") {
  try {
    ParseManifest(text, source, "lib", load::EditFiles{});
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A job names its files as the manifest writes them (normalised) and opens them from the
// manifest's folder (EditFiles::base, At): how the manifest's own path is spelt changes no name.
TEST(BatchManifest, JsonLinesNamesPathsAsWrittenAndOpensThemFromTheManifestFolder) {
  load::EditFiles defaults;
  defaults.options.k = 12;
  defaults.options.swivel = ik::SwivelMode::kTable;
  const std::vector<Job> jobs = ParseManifest(
      "{\"clip\": \"a.bvh\", \"constraints\": \"/abs/c.json\", \"output\": \"out/./a.bvh\", "
      "\"report\": \"out/a.report.json\"}\n"
      "\n"
      "{\"clip\": \"../b.bvh\", \"constraints\": \"c.json\", \"output\": \"out/b.bvh\", \"k\": 3, "
      "\"swivel\": \"relative\", \"soft_reach\": 0.25, \"strict\": true, \"roles\": \"r.json\", "
      "\"position_channels\": \"replace\"}\r\n",
      "lib/m.jsonl", "lib", defaults);
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].line, 1);
  EXPECT_EQ(jobs[0].key, "out/a.bvh");  // lexically normal, as the manifest writes it
  EXPECT_EQ(jobs[0].edit.base, "lib");
  EXPECT_EQ(jobs[0].edit.clip, "a.bvh");
  EXPECT_EQ(jobs[0].edit.At(jobs[0].edit.clip), "lib/a.bvh");
  EXPECT_EQ(jobs[0].edit.constraints, "/abs/c.json");
  EXPECT_EQ(jobs[0].edit.At(jobs[0].edit.constraints), "/abs/c.json");
  EXPECT_EQ(jobs[0].edit.output, "out/a.bvh");
  EXPECT_EQ(jobs[0].edit.At(jobs[0].edit.output), "lib/out/a.bvh");
  EXPECT_EQ(jobs[0].edit.report, "out/a.report.json");
  EXPECT_EQ(jobs[0].edit.options.k, 12);  // the batch's defaults where the line says nothing
  EXPECT_EQ(jobs[0].edit.options.swivel, ik::SwivelMode::kTable);
  EXPECT_EQ(jobs[1].line, 3);  // the blank line counts
  EXPECT_EQ(jobs[1].edit.clip, "../b.bvh");
  EXPECT_EQ(jobs[1].edit.At(jobs[1].edit.clip), "b.bvh");
  EXPECT_EQ(jobs[1].edit.options.k, 3);
  EXPECT_EQ(jobs[1].edit.options.swivel, ik::SwivelMode::kRelative);
  EXPECT_EQ(jobs[1].edit.options.soft_reach, 0.25);
  EXPECT_TRUE(jobs[1].edit.options.strict);
  EXPECT_EQ(jobs[1].edit.roles, "r.json");
  EXPECT_EQ(jobs[1].edit.options.position_channels, skeleton::PositionMode::kReplace);
  EXPECT_TRUE(jobs[1].edit.report.empty());
}

TEST(BatchManifest, CsvReadsQuotesCrlfAndEmptyCellsAsTheJsonForm) {
  const std::vector<Job> jobs = ParseManifest(
      "output,clip,constraints,k,strict\r\n"
      "\"out/a, \"\"x\"\".bvh\",a.bvh,c.json,,\r\n"
      "out/b.bvh,\"b,b.bvh\",c.json,4,true\r\n",
      "m.CSV", "", load::EditFiles{});
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].key, "out/a, \"x\".bvh");
  EXPECT_FALSE(jobs[0].edit.options.k.has_value());
  EXPECT_FALSE(jobs[0].edit.options.strict);
  EXPECT_EQ(jobs[1].line, 3);
  EXPECT_EQ(jobs[1].edit.clip, "b,b.bvh");
  EXPECT_EQ(jobs[1].edit.options.k, 4);
  EXPECT_TRUE(jobs[1].edit.options.strict);
}

TEST(BatchManifest, ErrorsNameTheLineAndWhatWasExpected) {
  const std::string ok = R"("clip": "a.bvh", "constraints": "c.json")";
  EXPECT_EQ(ErrorOf("[1]"),
            "m.jsonl:1: error: expected a JSON object at the top level, found an array of 1");
  EXPECT_EQ(ErrorOf("{" + ok + ", \"output\": \"\"}"),
            "m.jsonl:1: error: output: expected a path, found an empty string");
  EXPECT_EQ(ErrorOf("{" + ok + ", \"output\": \"o.bvh\", \"k\": 1.5}"),
            "m.jsonl:1: error: k: expected an integer >= 0, found 1.5");
  // One job's output and report in one place is that job's error when it runs (CheckPaths).
  EXPECT_EQ(ErrorOf("{" + ok + ", \"output\": \"o.bvh\", \"report\": \"o.bvh\"}\n"), "(no error)");
  EXPECT_EQ(ErrorOf("{" + ok + ", \"output\": \"o.bvh\"}\n{" + ok +
                    ", \"output\": \"p.bvh\", "
                    "\"report\": \"o.bvh\"}"),
            "m.jsonl:2: error: 'lib/o.bvh' is written by two jobs (also by line 1)");
  EXPECT_EQ(ErrorOf("clip,output,clip\n", "m.csv"),
            "m.csv:1: error: column 3 'clip': the column appears twice");
  EXPECT_EQ(ErrorOf("clip,constraints,output\n\"a.bvh,c,o\n", "m.csv"),
            "m.csv:2: error: a quoted field is not closed");
  EXPECT_EQ(ErrorOf("clip,constraints,output\na\"b,c,o\n", "m.csv"),
            "m.csv:2:2: error: a quote inside an unquoted field (quote the whole field and write "
            "\"\" for a quote)");
  EXPECT_EQ(ErrorOf("clip,constraints\na.bvh,c.json\n", "m.csv"),
            "m.csv:2: error: output: missing; expected a string");
  // Control characters in paths (a NUL cut a path short, so two jobs wrote one file), bytes that
  // are not UTF-8, and outputs outside the manifest's folder (the default of --contain).
  EXPECT_EQ(ErrorOf("{" + ok + ", \"output\": \"o.bvh\\u0000x\"}"),
            "m.jsonl:1: error: output: a control character (U+0000) in the path "
            "\"o.bvh\\u0000x\": paths in a manifest hold none");
  EXPECT_NE(ErrorOf("clip,constraints,output\na.bvh,c.json,\"o\n.bvh\"\n", "m.csv")
                .find("m.csv:2: error: output: a control character (U+000A)"),
            std::string::npos);
  EXPECT_EQ(ErrorOf("clip,constraints,output\na.bvh,c.json,caf\xE9.bvh\n", "m.csv"),
            "m.csv:2:17: error: byte 0xE9 is not UTF-8 (a manifest is UTF-8 text)");
  EXPECT_NE(ErrorOf("{" + ok + ", \"output\": \"../o.bvh\"}")
                .find("m.jsonl:1: error: output '../o.bvh' lies outside "),
            std::string::npos);
  // A lone CR ends a row (it used to stay in the last cell: the output's name).
  const std::vector<Job> cr =
      ParseManifest("clip,constraints,output\ra.bvh,c.json,o.bvh\r", "m.csv", "", {});
  ASSERT_EQ(cr.size(), 1u);
  EXPECT_EQ(cr[0].edit.output, "o.bvh");
}

// The batch id: the same for any spelling of the manifest's path (the jobs name their files as
// the manifest writes them), another for another job list.
TEST(BatchManifest, BatchIdDependsOnTheJobsNotOnTheManifestsPath) {
  const std::string text =
      "{\"clip\": \"a.bvh\", \"constraints\": \"c.json\", \"output\": \"o.bvh\"}\n";
  const std::string here = fs::current_path().string();
  const std::string id = BatchId(ParseManifest(text, "m.jsonl", "", {}));
  EXPECT_EQ(id.size(), 64u);
  EXPECT_EQ(BatchId(ParseManifest(text, here + "/m.jsonl", here, {})), id);
  EXPECT_NE(BatchId(ParseManifest(text + "{\"clip\": \"a.bvh\", \"constraints\": \"c.json\", "
                                         "\"output\": \"p.bvh\"}\n",
                                  "m.jsonl", "", {})),
            id);
}

TEST(BatchShard, IsSha256OfTheKeyModN) {
  // Digests by sha256sum: "out/a.bvh" -> 8472d1c6bd94a6e4..., "cmu/walk.bvh" -> 114722de843f3feb...
  EXPECT_EQ(ShardOf("out/a.bvh", 4), static_cast<int>(0x8472d1c6bd94a6e4ULL % 4));
  EXPECT_EQ(ShardOf("out/a.bvh", 7), 2);
  EXPECT_EQ(ShardOf("cmu/walk.bvh", 4), 3);
  EXPECT_EQ(ShardOf("cmu/walk.bvh", 1000), 227);
  EXPECT_EQ(ShardOf("anything", 1), 0);
}

TEST(BatchShard, ParsesZeroBasedIOfN) {
  EXPECT_EQ(ParseShard("0/1").count, 1);
  EXPECT_EQ(ParseShard("3/4").index, 3);
  for (const char* bad : {"4/4", "1/0", "-1/4", "1", "a/4", "1/4x", "/4", "1/", " 1/4"}) {
    EXPECT_THROW(ParseShard(bad), UsageError) << bad;
  }
}

JobResult Sample() {
  JobResult r;
  r.index = 2;
  r.of = 9;
  r.key = "out/\"q\".bvh";
  r.shard = {1, 3};
  r.job.clip = "a.bvh";
  r.job.constraints = "c.json";
  r.job.output = "lib/out/\"q\".bvh";
  r.job.report = "lib/out/q.report.csv";
  r.job.options.k = 5;
  r.job.options.swivel = ik::SwivelMode::kTable;
  r.job.options.soft_reach = 0.125;
  r.job.options.position_channels = skeleton::PositionMode::kAdd;
  r.inputs = {"aa", "bb", "", "cc"};
  r.fingerprint = "ff";
  r.exit = ExitCode::kUnreachable;
  r.constraints = 3;
  r.met = 2;
  r.unmet = {1};
  r.limited = 1;
  r.worst_error = 0.1 + 0.2;  // not a short decimal: must round-trip exactly
  r.frames = 100;
  r.frames_changed = 41;
  r.output_sha256 = "11";
  r.report_sha256 = "22";
  r.warnings = {"w"};
  r.summary = "2 of 3";
  r.unmet_messages = {"m"};
  r.seconds = 0.5;
  r.version = "9.9.9";
  return r;
}

TEST(BatchResults, LinesRoundTrip) {
  const JobResult r = Sample();
  const std::string line = r.ToJson();
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const std::optional<JobResult> back = JobResult::FromJson(line);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->ToJson(), line);
  EXPECT_EQ(back->worst_error, 0.1 + 0.2);
  EXPECT_EQ(back->status(), JobStatus::kUnmet);
  // A line cut short by a kill, or anything else, is not a result.
  EXPECT_FALSE(JobResult::FromJson(line.substr(0, line.size() - 1)).has_value());
  EXPECT_FALSE(JobResult::FromJson("{}").has_value());
}

TEST(BatchResults, FingerprintChangesWithEveryInputAndOption) {
  const load::EditFiles base = Sample().job;
  const load::InputHashes h = Sample().inputs;
  const std::string f = Fingerprint(base, h);
  EXPECT_EQ(f.size(), 64u);
  EXPECT_EQ(Fingerprint(base, h), f);
  std::vector<std::string> seen = {f};
  auto differs = [&](const load::EditFiles& j, const load::InputHashes& i) {
    const std::string g = Fingerprint(j, i);
    for (const std::string& s : seen) EXPECT_NE(g, s);
    seen.push_back(g);
  };
  load::EditFiles j = base;
  j.options.k = 6;
  differs(j, h);
  j = base;
  j.options.k.reset();
  differs(j, h);
  j = base;
  j.options.swivel = ik::SwivelMode::kKeep;
  differs(j, h);
  j = base;
  j.options.soft_reach = 0.25;
  differs(j, h);
  j = base;
  j.options.strict = true;
  differs(j, h);
  j = base;
  j.options.position_channels.reset();
  differs(j, h);
  j = base;
  j.output = "x.bvh";
  differs(j, h);
  j = base;
  j.report = "";
  differs(j, h);
  load::InputHashes i = h;
  i.clip = "ab";
  differs(base, i);
  i = h;
  i.constraints = "bc";
  differs(base, i);
}

TEST(BatchExit, IsZeroFourOrEight) {
  Totals t;
  EXPECT_EQ(BatchExit(t), ExitCode::kOk);
  t.unmet = 1;
  EXPECT_EQ(BatchExit(t), ExitCode::kUnreachable);
  t.failed = 1;
  EXPECT_EQ(static_cast<int>(BatchExit(t)), 8);
  t.failed = 0;
  t.missing = 1;
  EXPECT_EQ(BatchExit(t), ExitCode::kJobsFailed);
}

TEST(BatchFolder, RecursesSortsAndKeepsRelativePaths) {
  const fs::path dir =
      fs::temp_directory_path() / ("mwarp_batch_folder_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  for (const char* f : {"b/z.bvh", "a.BVH", "b/a/y.bvh", "notes.txt", "c.bvh.txt"}) {
    fs::create_directories((dir / f).parent_path());
    std::ofstream(dir / f) << "x";
  }
  const std::string clips = (dir).string();
  const std::vector<Job> jobs = FolderJobs(clips, "c.json", "out", "rep", load::EditFiles{});
  ASSERT_EQ(jobs.size(), 3u);
  EXPECT_EQ(jobs[0].key, "a.BVH");
  EXPECT_EQ(jobs[1].key, "b/a/y.bvh");
  EXPECT_EQ(jobs[2].key, "b/z.bvh");
  EXPECT_EQ(jobs[1].edit.clip, clips + "/b/a/y.bvh");
  EXPECT_EQ(jobs[1].edit.output, "out/b/a/y.bvh");
  EXPECT_EQ(jobs[1].edit.report, "rep/b/a/y.report.json");
  EXPECT_EQ(jobs[0].edit.report, "rep/a.report.json");
  EXPECT_EQ(jobs[0].edit.constraints, "c.json");
  EXPECT_TRUE(FolderJobs(clips, "c.json", "out", "", load::EditFiles{})[0].edit.report.empty());
  // Outputs of an earlier run inside the clips' folder are not clips.
  EXPECT_EQ(FolderJobs(clips, "c.json", (dir / "b").string(), "", load::EditFiles{}).size(), 1u);
  EXPECT_EQ(
      FolderJobs(clips, "c.json", "out", (dir / "b" / "a").string(), load::EditFiles{}).size(), 2u);
  fs::remove_all(dir / "b");
  fs::remove(dir / "a.BVH");
  EXPECT_THROW(FolderJobs(clips, "c.json", "out", "", load::EditFiles{}), InputError);
  EXPECT_THROW(FolderJobs((dir / "none").string(), "c.json", "out", "", load::EditFiles{}),
               IoError);
  fs::remove_all(dir);
}

// The runner in one process with 8 threads (also under ThreadSanitizer, scripts/test.sh): every
// example edit of data/walk.bvh, each job twice under two outputs, gives the golden bytes
// (written by `mwarp edit`, scripts/update-golden.sh), and a resumed run carries every job.
TEST(BatchRun, EightThreadsGiveTheBytesOfSingleEdits) {
  const fs::path dir = fs::temp_directory_path() / ("mwarp_batch_run_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path source = MWARP_SOURCE_DIR;
  std::vector<Job> jobs;
  std::map<std::string, fs::path> golden;  // key -> the single edit's bytes
  for (const auto& entry : fs::directory_iterator(source / "examples/constraints")) {
    const std::string name = entry.path().stem().string();
    for (int copy = 0; copy < 2; ++copy) {
      Job j;
      j.key = name + "." + std::to_string(copy);
      j.edit.clip = (source / "data/walk.bvh").string();
      j.edit.constraints = entry.path().string();
      j.edit.output = (dir / (j.key + ".bvh")).string();
      j.edit.report = (dir / (j.key + ".report.json")).string();
      golden[j.key] = source / "tests/golden" / ("walk_" + name + ".bvh");
      jobs.push_back(j);
    }
  }
  std::sort(jobs.begin(), jobs.end(), [](const Job& a, const Job& b) { return a.key < b.key; });
  ASSERT_GE(jobs.size(), 16u);
  BatchOptions options;
  options.threads = 8;
  options.results_path = (dir / "results.jsonl").string();
  const std::vector<JobResult> results = RunPlan(MakePlan(jobs, options), options, nullptr);
  ASSERT_EQ(results.size(), jobs.size());
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
  };
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    EXPECT_NE(results[i].status(), JobStatus::kFailed) << jobs[i].key << results[i].error;
    EXPECT_EQ(bytes(jobs[i].edit.output), bytes(golden[jobs[i].key])) << jobs[i].key;
  }
  options.resume = true;
  EXPECT_EQ(MakePlan(jobs, options).to_run(), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mwarp::batch
