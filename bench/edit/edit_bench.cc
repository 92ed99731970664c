// `mwarp edit` end to end, in process, on the largest shared clip
// (../shared/mocap/cmu_01_03_climb_swing.bvh, 3.4 MB, 4511 frames), against a plain parse + write
// of the same file (the yardstick: an edit should cost about twice that).
//
//   edit_bench --benchmark_min_time=1
//
// BM_ParseWrite:  bvh::Parse + bvh::Write of the unchanged values.
// BM_Edit/N/S:    Parse, skeleton + roles, constraints::CheckAgainstClip, edit::Edit with N hand
//                 and root constraints (k = 30), bvh::WriteRows of the changes and the JSON report;
//                 S = 0: numbers in the input's style (the default), 1: shortest (edit.h
//                 NumberFormat), so their ratio is the cost of rounding to the lines' decimals.
//                 Hand goals are the same hand's position 5 frames later (reachable), so the run
//                 measures the normal path, not the unreachable one.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "edit/edit.h"
#include "io/io.h"
#include "report/report.h"

namespace {

using namespace mwarp;

const std::string& Text() {
  static const std::string text = [] {
    try {
      return io::ReadWholeFile(std::string(MWARP_SHARED_MOCAP_DIR) + "/cmu_01_03_climb_swing.bvh");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "edit_bench: %s\n", e.what());
      std::exit(1);
    }
  }();
  return text;
}

constraints::ConstraintSet MakeConstraints(const bvh::Clip& clip, int n) {
  const skeleton::Skeleton skel(clip, skeleton::DetectPositionPolicy(clip));
  const figure::RoleMap map = figure::DetectRoles(skel);
  constraints::ConstraintSet set;
  skeleton::Pose pose;
  for (int i = 0; i < n; ++i) {
    constraints::Constraint c;
    c.index = i;
    c.frame = (i + 1) * clip.num_frames / (n + 1);
    c.k = 30;
    if (i % 5 == 4) {
      c.effector = constraints::Effector::kRoot;
      c.is_offset = true;
      c.target = Vec3(0, 0.5, 0);
    } else {
      c.effector = i % 2 ? constraints::Effector::kLeftHand : constraints::Effector::kRightHand;
      skeleton::ComputePose(skel, clip.Frame(std::min(clip.num_frames - 1, c.frame + 5)), &pose);
      const figure::Role wrist = i % 2 ? figure::Role::kLeftWrist : figure::Role::kRightWrist;
      c.target = pose.p_world[static_cast<std::size_t>(map[wrist])];
    }
    set.constraints.push_back(c);
  }
  return set;
}

void BM_ParseWrite(benchmark::State& state) {
  for (auto _ : state) {
    const bvh::Clip clip = bvh::Parse(Text(), "climb");
    std::string out = bvh::Write(clip, clip.values);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(Text().size()));
}
BENCHMARK(BM_ParseWrite)->Unit(benchmark::kMillisecond);

void BM_Edit(benchmark::State& state) {
  const constraints::ConstraintSet set =
      MakeConstraints(bvh::Parse(Text(), "climb"), static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const bvh::Clip clip = bvh::Parse(Text(), "climb");
    const figure::Figure fig(clip, figure::Spec{});
    constraints::CheckAgainstClip(set, clip.num_frames, fig.roles(), fig.skeleton());
    edit::EditOptions options;
    options.numbers =
        state.range(1) == 0 ? edit::NumberFormat::kInput : edit::NumberFormat::kShortest;
    options.full_values = false;
    const edit::EditResult result = edit::Edit(fig, set, options);
    std::string out = bvh::WriteRows(clip, result.changes).str();
    std::string report = report::ToJson(result.report);
    benchmark::DoNotOptimize(out.data());
    benchmark::DoNotOptimize(report.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(Text().size()));
}
BENCHMARK(BM_Edit)->Args({10, 0})->Args({10, 1})->Args({100, 0})->Args({100, 1})->Unit(
    benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
