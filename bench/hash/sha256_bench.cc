// SHA-256 throughput (bytes/s) of both implementations, on messages the size of a report line,
// a small clip and an edited 3.4 MB clip (the largest shared one).
//
//   hash_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <string>

#include "hash/sha256.h"

namespace {

void BM_Sha256(benchmark::State& state, mwarp::hash::Sha256Impl impl) {
  const std::string message(static_cast<std::size_t>(state.range(0)), 'm');
  if (mwarp::hash::Sha256(impl).impl() != impl && impl != mwarp::hash::Sha256Impl::kBest) {
    state.SkipWithError("this processor has no SHA extensions");
    return;
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(mwarp::hash::Sha256Hex(message, impl));
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

BENCHMARK_CAPTURE(BM_Sha256, portable, mwarp::hash::Sha256Impl::kPortable)
    ->Arg(64)
    ->Arg(100 << 10)
    ->Arg(3400 << 10);
BENCHMARK_CAPTURE(BM_Sha256, x86_sha_ni, mwarp::hash::Sha256Impl::kX86ShaNi)
    ->Arg(64)
    ->Arg(100 << 10)
    ->Arg(3400 << 10);

}  // namespace

BENCHMARK_MAIN();
