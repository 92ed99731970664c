// Parse and Write throughput (MB/s of BVH text) on the largest shared clip,
// ../shared/mocap/cmu_01_03_climb_swing.bvh (3.4 MB, 4511 frames x 96 channels).
//
//   bvh_bench --benchmark_min_time=1
//
// BM_Parse times bvh::Parse alone (the per-iteration copy of the text it takes by value is
// outside the timed region); BM_WriteUnchanged writes the parsed values back (every frame line is
// copied); BM_WriteAllChanged changes every value, so every number is formatted by std::to_chars.
#include <benchmark/benchmark.h>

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
