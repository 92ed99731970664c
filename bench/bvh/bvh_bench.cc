// Parse and Write throughput (MB/s of BVH text) on the largest shared clip,
// ../shared/mocap/cmu_01_03_climb_swing.bvh (3.4 MB, 4511 frames x 96 channels).
//
//   bvh_bench --benchmark_min_time=1
//
// BM_Parse times bvh::Parse alone (the per-iteration copy of the text it takes by value is
// outside the timed region); BM_WriteUnchanged writes the parsed values back (every frame line is
// copied); BM_WriteAllChanged changes every value, so every number is formatted by std::to_chars.
// BM_BareFromChars is the yardstick of an eager parse (issue 25): the frame lines' numbers read
// with std::from_chars into a reserved vector, nothing checked (no hierarchy, no line structure,
// no error positions): BM_Parse's time over it is what the checks and the clip cost.
//
//   bvh_bench --benchmark_filter='Parse|BareFromChars' --benchmark_repetitions=5
//             --benchmark_enable_random_interleaving=true
#include <benchmark/benchmark.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "load/load.h"

namespace {

const mwarp::bvh::Clip& Largest() {
  static const mwarp::bvh::Clip clip = [] {
    const std::string path = std::string(MWARP_SHARED_MOCAP_DIR) + "/cmu_01_03_climb_swing.bvh";
    try {
      return mwarp::load::ReadClip(path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bvh_bench: %s\n", e.what());
      std::exit(1);
    }
  }();
  return clip;
}

void BM_Parse(benchmark::State& state) {
  const mwarp::bvh::Clip& clip = Largest();
  for (auto _ : state) {
    state.PauseTiming();
    std::string text = clip.text;
    state.ResumeTiming();
    mwarp::bvh::Clip parsed = mwarp::bvh::Parse(std::move(text), clip.source);
    benchmark::DoNotOptimize(parsed.values.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(clip.text.size()));
}
BENCHMARK(BM_Parse)->Unit(benchmark::kMillisecond);

void BM_BareFromChars(benchmark::State& state) {
  const mwarp::bvh::Clip& clip = Largest();
  const std::string& text = clip.text;
  const std::size_t motion = text.find("Frame Time:");
  const std::size_t body = text.find('\n', motion) + 1;
  for (auto _ : state) {
    std::vector<double> values;
    values.reserve(clip.values.size());
    const char* p = text.data() + body;
    const char* end = text.data() + text.size();
    while (true) {
      while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
      if (p == end) break;
      double v = 0;
      const auto r = std::from_chars(p, end, v);
      if (r.ec != std::errc()) break;
      values.push_back(v);
      p = r.ptr;
    }
    benchmark::DoNotOptimize(values.data());
    if (values.size() != clip.values.size()) state.SkipWithError("the bare reader lost numbers");
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(clip.text.size()));
}
BENCHMARK(BM_BareFromChars)->Unit(benchmark::kMillisecond);

void BM_WriteUnchanged(benchmark::State& state) {
  const mwarp::bvh::Clip& clip = Largest();
  for (auto _ : state) {
    std::string out = mwarp::bvh::Write(clip, clip.values);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(clip.text.size()));
}
BENCHMARK(BM_WriteUnchanged)->Unit(benchmark::kMillisecond);

void BM_WriteAllChanged(benchmark::State& state) {
  const mwarp::bvh::Clip& clip = Largest();
  std::vector<double> values = clip.values;
  for (double& v : values) v = v * 1.0001 + 0.001;  // a typical edit: every value moves a little
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::string out = mwarp::bvh::Write(clip, values);
    bytes = out.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(bytes));
  state.counters["out_MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_WriteAllChanged)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
