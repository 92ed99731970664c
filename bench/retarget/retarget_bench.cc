// `mwarp retarget` of the largest shared clip (../shared/mocap/cmu_01_03_climb_swing.bvh, CMU
// skeleton, 3.4 MB) onto the Daz rig (cmu_05_20_dance_daz.bvh: its HIERARCHY and frame 0), against
// a plain `mwarp edit` of the same clip with one key per contact frame (the holds a retarget
// solves), in one run (the machine is shared: compare the ratios).
//
//   retarget_bench [--mwarp PATH] [--benchmark_filter=...]
//
// BM_Retarget:      in process: parse the source, retarget::Run (figures, plan, transfer, limits,
//                   contacts, edit::Run of the holds, written bytes, measures, JSON report).
// BM_EditHolds:     in process: parse the source, edit::Run of a "hold" key on each foot's ankle at
//                   every frame of its contacts (contacts::Find's, as the retarget finds them), the
//                   written bytes and JSON report: the same number of keys on the same clip.
// BM_Process/<K>:   the command as a process (K = 0 `mwarp retarget SOURCE --to TARGET -o OUT
//                   --report R.json`, 1 `mwarp edit SOURCE HOLDS.json -o OUT --report R.json`):
//                   wall time and the peak RSS (wait4) as counters.
// BM_Library:       `mwarp batch --clips LIB --to TARGET --out OUT --jobs 2 -q` over the 25
//                   shared human clips (symbolic links in $TMPDIR/mwarp-retarget-bench/lib):
//                   wall time, peak RSS, clips per second.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "contacts/contacts.h"
#include "edit/edit.h"
#include "figure/figure.h"
#include "io/io.h"
#include "retarget/retarget.h"
#include "support/spawn.h"

extern char** environ;

namespace {

using namespace mwarp;
namespace fs = std::filesystem;

std::string g_mwarp = MWARP_BINARY;
const std::string kMocap = MWARP_SHARED_MOCAP_DIR;
const std::string kSource = kMocap + "/cmu_01_03_climb_swing.bvh";
const std::string kRig = kMocap + "/cmu_05_20_dance_daz.bvh";

[[noreturn]] void Die(const std::string& m) {
  std::fprintf(stderr, "retarget_bench: %s\n", m.c_str());
  std::exit(1);
}

const std::string& SourceText() {
  static const std::string text = [] {
    try {
      return io::ReadWholeFile(kSource);
    } catch (const std::exception& e) {
      Die(e.what());
    }
  }();
  return text;
}

// The target: the rig's text up to its second frame line (HIERARCHY and frame 0).
const std::string& TargetText() {
  static const std::string text = [] {
    try {
      const bvh::Clip rig = bvh::Parse(io::ReadWholeFile(kRig), "daz.bvh");
      std::string t = rig.text.substr(0, rig.frame_lines[1].begin);
      const std::size_t at = t.find("Frames:");
      const std::size_t eol = t.find('\n', at);
      return t.substr(0, at) + "Frames: 1" + (t[eol - 1] == '\r' ? "\r" : "") + t.substr(eol);
    } catch (const std::exception& e) {
      Die(e.what());
    }
  }();
  return text;
}

// A folder of its own for the process benchmarks, with the target and the holds' constraints.
fs::path Work() {
  static const fs::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    const fs::path d = fs::path(tmp ? tmp : "/tmp") / "mwarp-retarget-bench";
    fs::create_directories(d);
    std::ofstream(d / "daz.bvh", std::ios::binary) << TargetText();
    return d;
  }();
  return dir;
}

// The hold keys of the source's foot contacts (one per foot per contact frame).
std::vector<constraints::Constraint> Holds(const bvh::Clip& clip) {
  const figure::Figure fig(clip, figure::Spec{});
  const contacts::Result found = contacts::Find(fig, {});
  std::vector<constraints::Constraint> out;
  for (const contacts::Contact& c : found.contacts) {
    if (c.part != contacts::Part::kLeftFoot && c.part != contacts::Part::kRightFoot) continue;
    for (int f = c.start; f <= c.end; ++f) {
      constraints::Constraint k;
      k.index = k.entry = static_cast<int>(out.size());
      k.frame = f;
      k.hold = true;
      k.effector = c.part == contacts::Part::kLeftFoot ? constraints::Effector::kLeftFoot
                                                       : constraints::Effector::kRightFoot;
      k.k = 24;  // 0.2 s at 120 fps: the retarget's hold radius
      k.k_given = true;
      out.push_back(k);
    }
  }
  return out;
}

void BM_Retarget(benchmark::State& state) {
  const bvh::Clip target = bvh::Parse(TargetText(), "daz.bvh");
  std::size_t keys = 0, frames = 0;
  for (auto _ : state) {
    const bvh::Clip source = bvh::Parse(SourceText(), "climb.bvh");
    retarget::Request r;
    r.source = &source;
    r.target = &target;
    r.source_name = "climb.bvh";
    r.target_name = "daz.bvh";
    r.output_name = "out.bvh";
    r.report = retarget::ReportFormat::kJson;
    const retarget::Outcome o = retarget::Run(r);
    keys = static_cast<std::size_t>(o.summary.keys);
    frames = static_cast<std::size_t>(o.summary.frames);
    benchmark::DoNotOptimize(o.report.data());
  }
  state.counters["keys"] = static_cast<double>(keys);
  state.counters["frames"] = static_cast<double>(frames);
}
BENCHMARK(BM_Retarget)->Unit(benchmark::kMillisecond);

void BM_EditHolds(benchmark::State& state) {
  const std::vector<constraints::Constraint> holds = Holds(bvh::Parse(SourceText(), "climb.bvh"));
  for (auto _ : state) {
    const bvh::Clip clip = bvh::Parse(SourceText(), "climb.bvh");
    edit::Request r;
    r.clip_name = "climb.bvh";
    r.clip = &clip;
    r.constraints.source = "holds";
    r.constraints.constraints = holds;
    r.report = edit::ReportFormat::kJson;
    const edit::Outcome o = edit::Run(r);
    benchmark::DoNotOptimize(o.report.data());
  }
  state.counters["keys"] = static_cast<double>(holds.size());
}
BENCHMARK(BM_EditHolds)->Unit(benchmark::kMillisecond);

// The holds as a constraint file, for `mwarp edit`.
std::string HoldsFile() {
  static const std::string path = [] {
    nlohmann::ordered_json j = {{"version", 1}, {"constraints", nlohmann::ordered_json::array()}};
    for (const constraints::Constraint& c : Holds(bvh::Parse(SourceText(), "climb.bvh"))) {
      j["constraints"].push_back(
          {{"frame", c.frame},
           {"effector",
            c.effector == constraints::Effector::kLeftFoot ? "left_foot" : "right_foot"},
           {"hold", true},
           {"k", c.k}});
    }
    const fs::path p = Work() / "holds.json";
    std::ofstream(p) << j.dump(1) << "\n";
    return p.string();
  }();
  return path;
}

void BM_Process(benchmark::State& state) {
  const fs::path w = Work();
  const std::vector<std::string> args =
      state.range(0) == 0
          ? std::vector<std::string>{g_mwarp,
                                     "retarget",
                                     kSource,
                                     "--to",
                                     (w / "daz.bvh").string(),
                                     "-o",
                                     (w / "out_retarget.bvh").string(),
                                     "--report",
                                     (w / "out_retarget.report.json").string(),
                                     "-q"}
          : std::vector<std::string>{g_mwarp,    "edit",
                                     kSource,    HoldsFile(),
                                     "-o",       (w / "out_edit.bvh").string(),
                                     "--report", (w / "out_edit.report.json").string(),
                                     "-q"};
  double rss = 0;
  for (auto _ : state) {
    const bench::Run r = bench::Spawn(args);
    state.SetIterationTime(r.seconds);
    rss = std::max(rss, r.peak_rss_mb);
  }
  state.counters["peak_rss_mb"] = rss;
}
BENCHMARK(BM_Process)->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_Library(benchmark::State& state) {
  const fs::path w = Work();
  const fs::path lib = w / "lib";
  fs::remove_all(lib);
  fs::create_directories(lib);
  int clips = 0;
  // The 25 human clips: every shared clip but the two synthetic pybvh fixtures
  // (pybvh_full_precision_frame_time, pybvh_rotation_first_root).
  for (const auto& e : fs::directory_iterator(kMocap)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".bvh" || name.starts_with("pybvh_full") ||
        name.starts_with("pybvh_rotation")) {
      continue;
    }
    fs::create_symlink(e.path(), lib / name);
    ++clips;
  }
  double rss = 0;
  for (auto _ : state) {
    fs::remove_all(w / "lib_out");
    const bench::Run r =
        bench::Spawn({g_mwarp, "batch", "--clips", lib.string(), "--to", (w / "daz.bvh").string(),
                      "--out", (w / "lib_out").string(), "--jobs", "2", "-q"});
    state.SetIterationTime(r.seconds);
    rss = std::max(rss, r.peak_rss_mb);
  }
  state.counters["clips"] = clips;
  state.counters["peak_rss_mb"] = rss;
}
BENCHMARK(BM_Library)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--mwarp" && i + 1 < argc) {
      g_mwarp = argv[++i];
    } else {
      rest.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
