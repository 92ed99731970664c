// Reading and validating JSON input files: MB/s of constraints::Parse on a generated 50 MB
// constraint file (523,000 constraints, tests/json/generated_json.h), beside the MB/s of merely
// touching the same bytes in the same run, and the worst case for the old reader: 100k,
// 200k and 400k empty objects in the constraints array (rejected after parsing).
//
//   json_bench --benchmark_min_time=1
//
// BM_CopyBytes:           std::string copy of the 50 MB text (memcpy).
// BM_MemchrLines:         counts the text's lines with memchr (a scan that reads every byte).
// BM_ParseJsonText:       json_text::ParseJsonText alone (syntax, duplicate keys, the DOM).
// BM_ConstraintsParse:    constraints::Parse: ParseJsonText + the schema checks of every
//                         constraint (what `mwarp check` does before it looks at the clip).
// BM_EmptyObjects/N:      constraints::Parse of {"version": 1, "constraints": [{}, {}, ...]}
//                         with N objects, to its error ("constraints[0].frame: missing; ...").
// The MB_per_s counter is 10^6 bytes of input per second.
//
// Figures on this project's 2-core machine (Release, medians of 3; before: the same program built
// at 847630a, nlohmann's callback parser, one run each):
//                          before              after
//   BM_CopyBytes           1.6 GB/s            1.6 GB/s
//   BM_MemchrLines         3.9 GB/s            4.3 GB/s
//   BM_ParseJsonText       101 s  (0.53 MB/s)  212 ms (235 MB/s)
//   BM_ConstraintsParse    122 s  (0.50 MB/s)  383 ms (130 MB/s)
//   BM_EmptyObjects/100k   1.9 s               0.69 ms
//   BM_EmptyObjects/200k   12.8 s              1.43 ms
//   BM_EmptyObjects/400k   62 s                2.88 ms
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "constraints/constraints.h"
#include "core/error.h"
#include "json/generated_json.h"
#include "json/json.h"

namespace {

using namespace mwarp;

constexpr int kConstraints = 523'000;  // the 50 MB file

const std::string& Text() {
  static const std::string text = testdata::GenerateConstraintFile(kConstraints);
  return text;
}

void SetRate(benchmark::State& state, std::size_t bytes) {
  const double total = static_cast<double>(bytes) * static_cast<double>(state.iterations());
  state.SetBytesProcessed(static_cast<int64_t>(total));
  state.counters["MB_per_s"] = benchmark::Counter(total / 1e6, benchmark::Counter::kIsRate);
}

void BM_CopyBytes(benchmark::State& state) {
  for (auto _ : state) {
    std::string copy = Text();
    benchmark::DoNotOptimize(copy.data());
    benchmark::ClobberMemory();
  }
  SetRate(state, Text().size());
}
BENCHMARK(BM_CopyBytes)->Unit(benchmark::kMillisecond);

void BM_MemchrLines(benchmark::State& state) {
  const std::string& text = Text();
  for (auto _ : state) {
    std::size_t lines = 0;
    const char* p = text.data();
    const char* end = p + text.size();
    while (const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(end - p))) {
      ++lines;
      p = static_cast<const char*>(nl) + 1;
    }
    benchmark::DoNotOptimize(lines);
  }
  SetRate(state, Text().size());
}
BENCHMARK(BM_MemchrLines)->Unit(benchmark::kMillisecond);

void BM_ParseJsonText(benchmark::State& state) {
  for (auto _ : state) {
    json_text::Document doc = json_text::ParseJsonText(Text(), "generated.json");
    benchmark::DoNotOptimize(&doc);
  }
  SetRate(state, Text().size());
}
BENCHMARK(BM_ParseJsonText)->Unit(benchmark::kMillisecond);

void BM_ConstraintsParse(benchmark::State& state) {
  std::size_t n = 0;
  for (auto _ : state) {
    const constraints::ConstraintSet set = constraints::Parse(Text(), "generated.json");
    n = set.constraints.size();
    benchmark::DoNotOptimize(set.constraints.data());
  }
  if (n != static_cast<std::size_t>(kConstraints)) {
    std::fprintf(stderr, "json_bench: parsed %zu constraints, expected %d\n", n, kConstraints);
    std::exit(1);
  }
  SetRate(state, Text().size());
}
BENCHMARK(BM_ConstraintsParse)->Unit(benchmark::kMillisecond);

void BM_EmptyObjects(benchmark::State& state) {
  const std::string text = testdata::GenerateEmptyObjects(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    try {
      constraints::Parse(text, "empty_objects.json");
      std::fprintf(stderr, "json_bench: empty objects accepted\n");
      std::exit(1);
    } catch (const InputError& e) {
      benchmark::DoNotOptimize(e.what());
    }
  }
  SetRate(state, text.size());
}
BENCHMARK(BM_EmptyObjects)->Arg(100'000)->Arg(200'000)->Arg(400'000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
