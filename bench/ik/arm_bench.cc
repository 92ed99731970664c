// Arm IK throughput on one core: analytic solves on a prepared frame (goals in reach, and goals
// beyond reach that need the collar/chest adjustment), Prepare + Solve from raw channel values,
// and the numerical 12-DOF reference (Levenberg-Marquardt) on the same in-reach goals; then both
// on edit-sized goals (another frame's hand pose carried onto this frame's chest).
// Clip: cmu_02_01_walk.bvh from ../shared/mocap (right arm).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_support.h"
#include "bvh/bvh.h"
#include "figure/figure.h"
#include "figure/roles.h"
#include "ik/ik.h"
#include "load/load.h"
#include "numerical_reference.h"
#include "skeleton/skeleton.h"

namespace mwarp::ik {
namespace {

struct Fixture {
  bvh::Clip clip;
  std::unique_ptr<skeleton::Skeleton> s;
  figure::RoleMap roles;
  std::unique_ptr<const figure::Figure> figure;
  std::unique_ptr<ArmSolver> solver;
  std::vector<ArmFrame> frames;     // prepared frames, one per goal
  std::vector<int> frame_index;     // the clip frame of each
  std::vector<ArmGoal> near_goals;  // reachable without adjustment
  std::vector<ArmGoal> far_goals;   // 5% beyond the straight arm: collar / chest adjustment
  // Edit-sized goals: the hand pose (position and orientation) of another random frame, carried
  // onto this frame's chest, as the round-trip tests ask; only those reached without adjustment.
  std::vector<ArmFrame> edit_frames;
  std::vector<ArmGoal> edit_goals;
};

const Fixture& Get() {
  static Fixture* f = [] {
    auto* x = new Fixture;
    const std::string path = std::string(MWARP_SHARED_MOCAP_DIR) + "/cmu_02_01_walk.bvh";
    x->clip = load::ReadClip(path);
    x->s = std::make_unique<skeleton::Skeleton>(x->clip, skeleton::DetectPositionPolicy(x->clip));
    x->roles = figure::DetectRoles(*x->s);
    x->figure = std::make_unique<const figure::Figure>(x->clip, *x->s, x->roles);
    x->solver = std::make_unique<ArmSolver>(*x->figure, figure::Side::kRight);
    std::mt19937 rng(1);
    std::uniform_int_distribution<int> pick(0, x->clip.num_frames - 1);
    std::uniform_real_distribution<double> jitter(-0.1, 0.1);
    const int w = x->solver->chain()[4];
    const int sh = x->solver->chain()[2];
    skeleton::Pose pose;
    for (int n = 0; n < 256; ++n) {
      const int i = pick(rng);
      ArmFrame af;
      x->solver->Prepare(x->clip.Frame(i), &af);
      skeleton::ComputePose(*x->s, x->clip.Frame(i), &pose);
      const double len = af.prev_p_joint[3].norm() + af.prev_p_joint[4].norm();
      const Vec3 wrist = pose.p_world[static_cast<std::size_t>(w)];
      const Vec3 shoulder = pose.p_world[static_cast<std::size_t>(sh)];
      ArmGoal near;
      near.p_world_wrist = wrist + len * Vec3(jitter(rng), jitter(rng), jitter(rng));
      near.world_R_wrist = Quat(pose.world_R_joint[static_cast<std::size_t>(w)]);
      ChainResult probe;
      x->solver->Solve(af, near, &probe);
      if (probe.status != SolveStatus::kReached) continue;
      ArmGoal far;
      far.p_world_wrist = shoulder + 1.05 * len * (wrist - shoulder).normalized();
      x->frames.push_back(std::move(af));
      x->frame_index.push_back(i);
      x->near_goals.push_back(near);
      x->far_goals.push_back(far);
    }
    const int ch = x->solver->chain()[0];
    skeleton::Pose other;
    for (int n = 0; n < 512 && x->edit_goals.size() < 256; ++n) {
      const int i = pick(rng);
      const int j = pick(rng);
      skeleton::ComputePose(*x->s, x->clip.Frame(i), &pose);
      skeleton::ComputePose(*x->s, x->clip.Frame(j), &other);
      const auto u = [](int k) { return static_cast<std::size_t>(k); };
      const Mat3 carry = pose.world_R_joint[u(ch)] * other.world_R_joint[u(ch)].transpose();
      ArmGoal g;
      g.p_world_wrist = pose.p_world[u(ch)] + carry * (other.p_world[u(w)] - other.p_world[u(ch)]);
      g.world_R_wrist = Quat(carry * other.world_R_joint[u(w)]);
      ArmFrame af;
      x->solver->Prepare(x->clip.Frame(i), &af);
      ChainResult probe;
      x->solver->Solve(af, g, &probe);
      if (probe.status != SolveStatus::kReached) continue;
      x->edit_frames.push_back(std::move(af));
      x->edit_goals.push_back(g);
    }
    if (x->frames.empty() || x->edit_frames.empty()) {
      std::fprintf(stderr, "no reachable goals built\n");
      std::abort();
    }
    return x;
  }();
  return *f;
}

void BM_ArmSolve(benchmark::State& state) {
  const Fixture& f = Get();
  bench::SolveRoundRobin<ChainResult>(state, *f.solver, f.frames, f.near_goals);
}
BENCHMARK(BM_ArmSolve);

void BM_ArmSolveWithAdjustment(benchmark::State& state) {
  const Fixture& f = Get();
  int adjusted = 0;
  bench::SolveRoundRobin<ChainResult>(
      state, *f.solver, f.frames, f.far_goals,
      [&](const ChainResult& r) { adjusted += r.collar_moved || r.chest_moved; });
  state.counters["adjusted_fraction"] =
      static_cast<double>(adjusted) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ArmSolveWithAdjustment);

void BM_ArmPrepareAndSolve(benchmark::State& state) {
  const Fixture& f = Get();
  ArmFrame af;
  ChainResult r;
  std::size_t k = 0;
  for (auto _ : state) {
    f.solver->Prepare(f.clip.Frame(f.frame_index[k]), &af);
    f.solver->Solve(af, f.near_goals[k], &r);
    benchmark::DoNotOptimize(r.rotations.begin());
    if (++k == f.frames.size()) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ArmPrepareAndSolve);

// Levenberg-Marquardt on the same 12 DOF from the captured pose, on the given goals.
void NumericalOn(benchmark::State& state, const std::vector<ArmFrame>& frames,
                 const std::vector<ArmGoal>& goals) {
  std::size_t k = 0;
  int converged = 0;
  for (auto _ : state) {
    const test::NumericalArm arm(frames[k]);
    const test::NumericalResult r =
        arm.Solve(goals[k].p_world_wrist, goals[k].world_R_wrist->toRotationMatrix());
    converged += r.converged;
    benchmark::DoNotOptimize(r);
    if (++k == frames.size()) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["converged_fraction"] =
      static_cast<double>(converged) / static_cast<double>(state.iterations());
}

void BM_NumericalReference(benchmark::State& state) {
  NumericalOn(state, Get().frames, Get().near_goals);
}
BENCHMARK(BM_NumericalReference);

// The analytic solver and the reference on edit-sized goals (another frame's hand pose).
void BM_ArmSolveEditGoals(benchmark::State& state) {
  const Fixture& f = Get();
  bench::SolveRoundRobin<ChainResult>(state, *f.solver, f.edit_frames, f.edit_goals);
}
BENCHMARK(BM_ArmSolveEditGoals);

void BM_NumericalReferenceEditGoals(benchmark::State& state) {
  NumericalOn(state, Get().edit_frames, Get().edit_goals);
}
BENCHMARK(BM_NumericalReferenceEditGoals);

}  // namespace
}  // namespace mwarp::ik

BENCHMARK_MAIN();
