// `mwarp terrain` in process on the largest shared walk
// (../shared/mocap/cmu_131_01_walk_3dsmax.bvh, 994 frames at 120 fps) against plain `mwarp edit`s
// of the same clip (the yardstick).
//
//   terrain_bench --benchmark_min_time=1
//
// BM_Terrain/T:   parse, terrain::Run (contacts, plan, edit::Run of the plan's keys,
//                 per-contact report), the written bytes: T = 0 a 10-degree slope, 1 steps of 9 %
//                 of the figure's height, 2 flat at the clip's own ground (identity: no edit).
// BM_EditKeys/N:  parse, edit::Run of N root keys (offset 0.5 up, k 24) spread over the clip,
//                 the written bytes: a plain edit with few keys (N = 5) and with a key on every
//                 frame (N = 994; the terrain asks for three per frame, root and both feet: the
//                 `keys` counter of BM_Terrain).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bvh/bvh.h"
#include "edit/edit.h"
#include "io/io.h"
#include "terrain/terrain.h"

namespace {

using namespace mwarp;

const std::string& Text() {
  static const std::string text = [] {
    try {
      return io::ReadWholeFile(std::string(MWARP_SHARED_MOCAP_DIR) + "/cmu_131_01_walk_3dsmax.bvh");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "terrain_bench: %s\n", e.what());
      std::exit(1);
    }
  }();
  return text;
}

ground::Terrain Ground(int kind, const bvh::Clip& clip) {
  const figure::Figure fig(clip, figure::Spec{});
  const contacts::Result found = contacts::Find(fig, {});
  ground::Terrain t;
  t.height = found.ground.height;
  t.direction[0] = 0;
  t.direction[1] = -1;  // the walk goes towards -Z
  if (kind == 0) {
    t.form = ground::Form::kSlope;
    t.slope = std::tan(10 * kDegToRad);
  } else if (kind == 1) {
    t.form = ground::Form::kSteps;
    t.rise = 0.09 * found.figure_height;
    t.run = 0.35 * found.figure_height;
    t.count = 1000;
  } else {
    t.form = ground::Form::kBox;
    t.top = t.height;
  }
  return t;
}

void BM_Terrain(benchmark::State& state) {
  const bvh::Clip first = bvh::Parse(Text(), "walk.bvh");
  const ground::Terrain ground = Ground(static_cast<int>(state.range(0)), first);
  std::size_t keys = 0, bytes = 0;
  for (auto _ : state) {
    const bvh::Clip clip = bvh::Parse(Text(), "walk.bvh");
    terrain::Request r;
    r.clip = &clip;
    r.ground = ground;
    const terrain::Outcome o = terrain::Run(r);
    keys = o.edit.record.constraint_records.size();
    bytes = o.bvh.size();
    benchmark::DoNotOptimize(o.report.data());
  }
  state.counters["keys"] = static_cast<double>(keys);
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_Terrain)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_EditKeys(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const bvh::Clip clip = bvh::Parse(Text(), "walk.bvh");
    edit::Request r;
    r.clip_name = "walk.bvh";
    r.clip = &clip;
    r.constraints.source = "bench";
    for (int i = 0; i < n; ++i) {
      constraints::Constraint c;
      c.index = c.entry = i;
      c.frame =
          static_cast<int>(static_cast<long long>(i) * (clip.num_frames - 1) / std::max(1, n - 1));
      c.effector = constraints::Effector::kRoot;
      c.is_offset = true;
      c.target = Vec3(0, 0.5, 0);
      c.k = 24;
      c.k_given = true;
      r.constraints.constraints.push_back(c);
    }
    const edit::Outcome o = edit::Run(r);
    benchmark::DoNotOptimize(o.bvh.size());
  }
}
BENCHMARK(BM_EditKeys)->Arg(5)->Arg(994)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
