// mwarp batch against what users do without it (issue 13), in one run (the machine is shared:
// compare the ratios, which BM_Ratios prints).
//
//   batch_bench [--mwarp PATH] [--benchmark_filter=...]
//
// The library: tests/batch/make_library.py, the shared human clips x 3 constraint sets (75
// jobs, each with a JSON report), made once in $TMPDIR/mwarp-batch-bench/.
//   BM_ShellLoop:     /bin/sh running one `mwarp edit ... -q` line per job (the shell loop of a
//                     user without mwarp batch), the outputs and options of the manifest.
//   BM_Batch/<N>:     mwarp batch MANIFEST --jobs N -q.
//   BM_Ratios:        jobs2_over_jobs1 = jobs/s at --jobs 2 / jobs/s at --jobs 1, and
//                     jobs1_over_loop = --jobs 1 / the shell loop, from the runs above.
//   BM_PeakRss/<N>:   a 1,050-job batch (the library 14 times over, no reports) at --jobs N: its
//                     peak RSS (wait4) against bound_mb = N x the largest clip's single-edit peak
//                     (mwarp edit of cmu_01_03_climb_swing.bvh, 3.4 MB, with each of its three
//                     constraint sets, the highest) + 20 MB; within = 1 when it holds.
// Every run writes fresh outputs (the folders are removed before each run) and pays the fsync of
// every commit, as a user's run does.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/spawn.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;

std::string g_mwarp = MWARP_BINARY;

using mwarp::bench::Run;
using mwarp::bench::Spawn;

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct Library {
  fs::path dir;  // manifest.jsonl, loop.sh, constraints/
  int jobs = 0;
};

// The library in $TMPDIR/mwarp-batch-bench/<name> (made once), with `repeat` copies of the jobs.
const Library& Make(const std::string& name, int repeat) {
  static std::map<std::string, Library> made;
  auto it = made.find(name);
  if (it != made.end()) return it->second;
  Library lib;
  lib.dir = fs::temp_directory_path() / "mwarp-batch-bench" / name;
  fs::remove_all(lib.dir);
  fs::create_directories(lib.dir);
  Spawn({"/usr/bin/env", "python3", std::string(MWARP_SOURCE_DIR) + "/tests/batch/make_library.py",
         g_mwarp, MWARP_SHARED_MOCAP_DIR, lib.dir.string(), "--repeat", std::to_string(repeat)});
  std::ifstream in(lib.dir / "manifest.jsonl");
  std::ofstream loop(lib.dir / "loop.sh");
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    std::string cmd = Quote(g_mwarp) + " edit " + Quote(j["clip"]) + " " + Quote(j["constraints"]) +
                      " -o " + Quote(j["output"]);
    if (j.contains("report")) cmd += " --report " + Quote(j["report"]);
    if (j.contains("k")) cmd += " --k " + std::to_string(j["k"].get<int>());
    if (j.contains("swivel")) cmd += " --swivel " + j["swivel"].get<std::string>();
    loop << "mkdir -p " << Quote(fs::path(j["output"].get<std::string>()).parent_path().string())
         << " && " << cmd << " -q\n";
    ++lib.jobs;
  }
  return made.emplace(name, std::move(lib)).first->second;
}

std::map<std::string, double> g_jobs_per_s;  // by benchmark, for BM_Ratios

void Report(benchmark::State& state, const std::string& name, const Library& lib, double seconds,
            double peak_mb) {
  state.counters["jobs"] = lib.jobs;
  state.counters["jobs_per_s"] = lib.jobs / seconds;
  state.counters["peak_rss_mb"] = peak_mb;
  g_jobs_per_s[name] = lib.jobs / seconds;
}

template <class F>
void Timed(benchmark::State& state, const std::string& name, const Library& lib, F run) {
  double total = 0, peak = 0;
  int n = 0;
  for (auto _ : state) {
    fs::remove_all(lib.dir / "out");
    const Run r = run();
    state.SetIterationTime(r.seconds);
    total += r.seconds;
    peak = std::max(peak, r.peak_rss_mb);
    ++n;
  }
  Report(state, name, lib, total / n, peak);
}

void BM_ShellLoop(benchmark::State& state) {
  const Library& lib = Make("lib", 1);
  Timed(state, "loop", lib, [&] { return Spawn({"/bin/sh", "loop.sh"}, lib.dir); });
}

void BM_Batch(benchmark::State& state) {
  const Library& lib = Make("lib", 1);
  const std::string n = std::to_string(state.range(0));
  Timed(state, "jobs" + n, lib, [&] {
    return Spawn({g_mwarp, "batch", "manifest.jsonl", "--jobs", n, "-q"}, lib.dir);
  });
}

void BM_Ratios(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(g_jobs_per_s.size());
  if (g_jobs_per_s.count("jobs1") && g_jobs_per_s.count("jobs2")) {
    state.counters["jobs2_over_jobs1"] = g_jobs_per_s["jobs2"] / g_jobs_per_s["jobs1"];
  }
  if (g_jobs_per_s.count("jobs1") && g_jobs_per_s.count("loop")) {
    state.counters["jobs1_over_loop"] = g_jobs_per_s["jobs1"] / g_jobs_per_s["loop"];
  }
}

// The largest clip's single-edit peak RSS: the highest of its three constraint sets.
double SingleEditPeakMb(const Library& lib) {
  double peak = 0;
  for (const char* set : {"hand", "feet", "root"}) {
    const fs::path c =
        lib.dir / "constraints" / (std::string("cmu_01_03_climb_swing.") + set + ".json");
    peak = std::max(peak, Spawn({g_mwarp, "edit",
                                 std::string(MWARP_SHARED_MOCAP_DIR) + "/cmu_01_03_climb_swing.bvh",
                                 c.string(), "-o", (lib.dir / "single.bvh").string(), "-q"})
                              .peak_rss_mb);
  }
  return peak;
}

void BM_PeakRss(benchmark::State& state) {
  const Library& lib = Make("lib1000", 14);
  const int threads = static_cast<int>(state.range(0));
  const double single = SingleEditPeakMb(lib);
  double peak = 0, seconds = 0;
  for (auto _ : state) {
    fs::remove_all(lib.dir / "out");
    const Run r = Spawn(
        {g_mwarp, "batch", "manifest.jsonl", "--jobs", std::to_string(threads), "-q"}, lib.dir);
    state.SetIterationTime(r.seconds);
    peak = std::max(peak, r.peak_rss_mb);
    seconds = r.seconds;
  }
  fs::remove_all(lib.dir / "out");
  const double bound = threads * single + 20.0;
  state.counters["jobs"] = lib.jobs;
  state.counters["jobs_per_s"] = lib.jobs / seconds;
  state.counters["peak_rss_mb"] = peak;
  state.counters["single_edit_mb"] = single;
  state.counters["bound_mb"] = bound;
  state.counters["within"] = peak <= bound ? 1 : 0;
}

}  // namespace

BENCHMARK(BM_ShellLoop)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Batch)->Arg(1)->Arg(2)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Ratios)->Iterations(1);
BENCHMARK(BM_PeakRss)
    ->Arg(1)
    ->Arg(2)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

int main(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--mwarp") {
      g_mwarp = fs::absolute(argv[i + 1]).string();
      for (int j = i; j + 2 < argc; ++j) argv[j] = argv[j + 2];
      argc -= 2;
      break;
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
