// ComputePose per frame on the largest shared clip (CMU 01_03, 4511 frames x 31 joints), cycling
// through its frames with one reused Pose (the IK and editor hot path: no allocation).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bvh/bvh.h"
#include "load/load.h"
#include "skeleton/skeleton.h"

namespace {

const mwarp::bvh::Clip& Clip() {
  static const mwarp::bvh::Clip clip = [] {
    const std::string path = std::string(MWARP_SHARED_MOCAP_DIR) + "/cmu_01_03_climb_swing.bvh";
    try {
      return mwarp::load::ReadClip(path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "cannot read %s: %s\n", path.c_str(), e.what());
      std::exit(1);
    }
  }();
  return clip;
}

void BM_ComputePose(benchmark::State& state) {
  const mwarp::bvh::Clip& clip = Clip();
  const mwarp::skeleton::Skeleton s(clip, mwarp::skeleton::DetectPositionPolicy(clip));
  mwarp::skeleton::Pose pose;
  int f = 0;
  for (auto _ : state) {
    mwarp::skeleton::ComputePose(s, clip.Frame(f), &pose);
    benchmark::DoNotOptimize(pose.p_world.data());
    benchmark::ClobberMemory();
    if (++f == clip.num_frames) f = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["joints"] = s.size();
  state.counters["joints/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * s.size(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ComputePose);

}  // namespace

BENCHMARK_MAIN();
