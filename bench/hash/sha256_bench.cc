// SHA-256 throughput (bytes/s) of hash::Sha256Hex (OpenSSL's libcrypto underneath), on messages
// the size of a report line (64 B), a page (4 KiB), a large clip (1 MiB) and a batch input
// (100 MiB):
//
//   hash_bench --benchmark_min_time=0.5 --benchmark_repetitions=5
//              --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>

#include "hash/sha256.h"

namespace {

void BM_Sha256Hex(benchmark::State& state) {
  const std::string message(static_cast<std::size_t>(state.range(0)), 'm');
  for (auto _ : state) {
    benchmark::DoNotOptimize(mwarp::hash::Sha256Hex(message));
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}
BENCHMARK(BM_Sha256Hex)->Arg(64)->Arg(4 << 10)->Arg(1 << 20)->Arg(100 << 20);

}  // namespace

BENCHMARK_MAIN();
