// What an edit costs against copying the file (issue 11): `mwarp edit` as a process on big clips,
// side by side with `cp` + `sync` in one run (the machine is shared: compare ratios).
//
//   cost_bench [--mwarp PATH] [--benchmark_filter=...]
//
// Clips (made once in $TMPDIR/mwarp-cost/ from ../shared/mocap/cmu_01_03_climb_swing.bvh, its
// frames repeated, 96 channels): 100 MB and 400 MB, and the 3.4 MB clip itself.
//   BM_CpSync/<MB>:      cp CLIP OUT && sync.
//   BM_Identity/<MB>:    mwarp edit CLIP (no constraints) -o OUT, then sync.
//   BM_Edit100/<MB>:     100 hand and root constraints (k = 30) spread over the clip, then sync.
//   BM_HandGoalsK0/<N>:  N hand goals with k = 0 on the 3.4 MB clip; the counter us_per_goal is
//                        (time - time of BM_HandGoalsK0/0) / N from the same run.
// Counters: peak_rss_mb (the child's peak resident set, wait4) and rss_per_clip (that / the
// clip's size). Every edit writes to $TMPDIR/mwarp-cost/out.bvh (no report: a report is what the
// user asks for, measured by BM_Edit100's report variant BM_Edit100Report).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "support/spawn.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;

std::string g_mwarp = MWARP_BINARY;
const fs::path kSource = fs::path(MWARP_SHARED_MOCAP_DIR) / "cmu_01_03_climb_swing.bvh";

fs::path Dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / "mwarp-cost";
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The source clip with its frame lines repeated up to `mb` megabytes ("Frames:" updated), written
// piece by piece: the bench's own resident set stays small, since a child's peak RSS (wait4)
// starts from its parent's at the fork.
fs::path BigClip(int mb) {
  const fs::path out = Dir() / ("climb_" + std::to_string(mb) + "mb.bvh");
  if (fs::exists(out)) return out;
  const std::string text = Read(kSource);
  const std::size_t frames_at = text.find("Frames:");
  const std::size_t time_at = text.find("Frame Time:", frames_at);
  const std::size_t body = text.find('\n', time_at) + 1;
  const std::string_view frames = std::string_view(text).substr(body);
  const auto lines = static_cast<std::size_t>(std::count(frames.begin(), frames.end(), '\n'));
  const std::size_t copies =
      (static_cast<std::size_t>(mb) * 1000000 + frames.size() - 1) / frames.size();
  const fs::path part = Dir() / ("climb_" + std::to_string(mb) + "mb.part");
  {
    std::ofstream o(part, std::ios::binary);
    o << text.substr(0, frames_at) << "Frames: " << copies * lines << "\n"
      << text.substr(time_at, body - time_at);
    for (std::size_t i = 0; i < copies; ++i) o << frames;
  }
  fs::rename(part, out);
  return out;
}

int FrameCount(const fs::path& clip) {
  std::ifstream in(clip, std::ios::binary);
  std::string head(1 << 16, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  const std::size_t at = head.find("Frames:");
  return std::stoi(head.substr(at + 7));
}

fs::path Constraints(const std::string& name, const nlohmann::json& list) {
  const fs::path p = Dir() / (name + ".json");
  std::ofstream(p) << nlohmann::json{{"version", 1}, {"constraints", list}}.dump() << '\n';
  return p;
}

// `count` constraints spread over `frames` frames: hands (offsets of a few units) and, every fifth,
// the root; radius k.
nlohmann::json Spread(int count, int frames, int k) {
  nlohmann::json list = nlohmann::json::array();
  for (int i = 0; i < count; ++i) {
    const int f = (i + 1) * (frames - 1) / (count + 1);
    const char* e = i % 5 == 4 ? "root" : (i % 2 ? "left_hand" : "right_hand");
    list.push_back({{"frame", f}, {"effector", e}, {"offset", {0.5, 1.0, 0.5}}, {"k", k}});
  }
  return list;
}

using mwarp::bench::Run;
using mwarp::bench::Spawn;

void Sync() { Spawn({"/bin/sync"}); }

// One timed process run (+ sync) per iteration; counters from the last.
template <class F>
void Measure(benchmark::State& state, const fs::path& clip, F run) {
  Run last;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    last = run();
    Sync();
    state.SetIterationTime(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const double mb = static_cast<double>(fs::file_size(clip)) / 1e6;
  state.counters["clip_mb"] = mb;
  state.counters["peak_rss_mb"] = last.peak_rss_mb;
  state.counters["rss_per_clip"] = last.peak_rss_mb * 1.048576 / mb;
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(fs::file_size(clip)));
}

fs::path ClipFor(int mb) { return mb == 0 ? kSource : BigClip(mb); }

void BM_CpSync(benchmark::State& state) {
  const fs::path clip = ClipFor(static_cast<int>(state.range(0)));
  Measure(state, clip, [&] {
    return Spawn({"/bin/cp", clip.string(), (Dir() / "out.bvh").string()});
  });
}

void EditBench(benchmark::State& state, const nlohmann::json& list, bool report) {
  const fs::path clip = ClipFor(static_cast<int>(state.range(0)));
  const fs::path c = Constraints("c" + std::to_string(list.size()), list);
  std::vector<std::string> args = {
      g_mwarp, "edit", clip.string(), c.string(), "-o", (Dir() / "out.bvh").string(), "-q"};
  if (report) args.insert(args.end(), {"--report", (Dir() / "out.json").string()});
  Measure(state, clip, [&] { return Spawn(args); });
}

void BM_Identity(benchmark::State& state) { EditBench(state, nlohmann::json::array(), false); }

void BM_Edit100(benchmark::State& state) {
  const int frames = FrameCount(ClipFor(static_cast<int>(state.range(0))));
  EditBench(state, Spread(100, frames, 30), false);
}

void BM_Edit100Report(benchmark::State& state) {
  const int frames = FrameCount(ClipFor(static_cast<int>(state.range(0))));
  EditBench(state, Spread(100, frames, 30), true);
}

std::map<int, double> g_goal_seconds;  // goals -> mean seconds, for us_per_goal

void BM_HandGoalsK0(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  nlohmann::json list = nlohmann::json::array();
  for (int i = 0; i < n; ++i) {
    list.push_back(
        {{"frame", 2 * i + 1}, {"effector", "right_hand"}, {"offset", {0.0, 0.2, 0.1}}, {"k", 0}});
  }
  const fs::path c = Constraints("k0_" + std::to_string(n), list);
  const std::vector<std::string> args = {
      g_mwarp, "edit", kSource.string(), c.string(), "-o", (Dir() / "out.bvh").string(), "-q"};
  double total = 0;
  Run last;
  for (auto _ : state) {
    last = Spawn(args);
    total += last.seconds;
    state.SetIterationTime(last.seconds);
  }
  g_goal_seconds[n] = total / static_cast<double>(state.iterations());
  if (n > 0 && g_goal_seconds.contains(0)) {
    state.counters["us_per_goal"] = (g_goal_seconds[n] - g_goal_seconds[0]) / n * 1e6;
  }
  state.counters["peak_rss_mb"] = last.peak_rss_mb;
}

BENCHMARK(BM_CpSync)
    ->Arg(0)
    ->Arg(100)
    ->Arg(400)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK(BM_Identity)
    ->Arg(0)
    ->Arg(100)
    ->Arg(400)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK(BM_Edit100)
    ->Arg(100)
    ->Arg(400)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK(BM_Edit100Report)
    ->Arg(100)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK(BM_HandGoalsK0)
    ->Arg(0)
    ->Arg(1000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--mwarp" && i + 1 < argc) {
      g_mwarp = argv[++i];
    } else {
      rest.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  std::fprintf(stderr, "cost_bench: mwarp = %s\n", g_mwarp.c_str());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
