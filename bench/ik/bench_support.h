// Shared pieces of the ik benchmarks.
#pragma once

#include <benchmark/benchmark.h>

#include <cstddef>
#include <vector>

namespace mwarp::ik::bench {

// One solve per iteration on prepared frames, goal k on frame k, round robin; `on_result` sees
// each result (counters). Items processed = solves.
template <typename Result, typename Solver, typename Frame, typename Goal, typename OnResult>
void SolveRoundRobin(benchmark::State& state, const Solver& solver,
                     const std::vector<Frame>& frames, const std::vector<Goal>& goals,
                     OnResult on_result) {
  Result r;
  std::size_t k = 0;
  for (auto _ : state) {
    solver.Solve(frames[k], goals[k], &r);
    on_result(r);
    benchmark::DoNotOptimize(r.rotations.begin());
    if (++k == frames.size()) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

template <typename Result, typename Solver, typename Frame, typename Goal>
void SolveRoundRobin(benchmark::State& state, const Solver& solver,
                     const std::vector<Frame>& frames, const std::vector<Goal>& goals) {
  SolveRoundRobin<Result>(state, solver, frames, goals, [](const Result&) {});
}

}  // namespace mwarp::ik::bench
