// The cost of one io::AtomicOutputs::Commit of a BVH and its report (100 kB + 25 kB, the size of
// data/walk.bvh's edit): two temporaries written and fsync()ed, the locks, the commit record,
// the renames, the folder fsync; in an empty folder, and in one holding 10,000 other files (the
// stale-temporary scan lists the folder). fsync() dominates and depends on the disk: compare the
// two cases on one machine, not figures across machines.
//
//   io_bench --benchmark_min_time=2
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "io/io.h"

namespace {

namespace fs = std::filesystem;

void BM_CommitPair(benchmark::State& state) {
  const fs::path dir = fs::temp_directory_path() / ("mwarp_io_bench_" + std::to_string(::getpid()) +
                                                    "_" + std::to_string(state.range(0)));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (int64_t i = 0; i < state.range(0); ++i) {
    std::ofstream(dir / ("other_" + std::to_string(i) + ".bvh")) << "x";
  }
  const std::string bvh(100 << 10, 'b'), report(25 << 10, 'r');
  for (auto _ : state) {
    mwarp::io::AtomicOutputs out;
    out.Add((dir / "edited.bvh").string(), bvh);
    out.Add((dir / "edited.report.json").string(), report);
    out.Commit();
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_CommitPair)->Arg(0)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
