// Fit + evaluation of one channel's displacement over a 4,500-frame clip (the size of the largest
// shared clips), with 10 and with 100 constraints of radius 30 spread evenly (10: separate
// windows, one run each; 100: windows 45 frames apart overlap into one 4,500-frame run), plus a
// seeded random layout. Reports ns per FitChannelDisplacement call (one channel).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include "warp/warp.h"

namespace {

constexpr std::int64_t kFrames = 4500;

std::vector<mwarp::warp::WindowedPoint> Even(int count, std::int64_t radius) {
  std::vector<mwarp::warp::WindowedPoint> cs;
  const std::int64_t step = kFrames / count;
  for (int i = 0; i < count; ++i) {
    cs.push_back({step / 2 + i * step, 0.5 + 0.1 * (i % 7), radius});
  }
  return cs;
}

std::vector<mwarp::warp::WindowedPoint> Random(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ud(-5.0, 5.0);
  std::vector<mwarp::warp::WindowedPoint> cs;
  for (int i = 0; i < count; ++i) {
    cs.push_back({static_cast<std::int64_t>(rng() % kFrames), ud(rng),
                  static_cast<std::int64_t>(5 + rng() % 56)});
  }
  return cs;
}

// Fit + evaluation of one channel with the constraints `cs`; counter "levels" = levels used.
void FitChannel(benchmark::State& state, const std::vector<mwarp::warp::WindowedPoint>& cs) {
  int levels = 0;
  for (auto _ : state) {
    auto r = mwarp::warp::FitChannelDisplacement(cs, kFrames);
    levels = r.max_levels;
    benchmark::DoNotOptimize(r.per_frame.data());
  }
  state.counters["levels"] = levels;
}

void BM_FitChannelEven(benchmark::State& state) {
  FitChannel(state, Even(static_cast<int>(state.range(0)), 30));
}
BENCHMARK(BM_FitChannelEven)->Arg(10)->Arg(100)->Unit(benchmark::kMicrosecond);

void BM_FitChannelRandom(benchmark::State& state) {
  FitChannel(state, Random(static_cast<int>(state.range(0)), 12345));
}
BENCHMARK(BM_FitChannelRandom)->Arg(10)->Arg(100)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
