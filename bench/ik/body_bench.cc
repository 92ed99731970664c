// Leg and head IK throughput on one core (issue 5): analytic solves on prepared frames with goals
// from other frames of the clip, and one full five-effector frame (two hands, two feet, head)
// through edit::Edit's per-frame work (root check, five solves, re-solves). cmu_02_01_walk.bvh.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_support.h"
#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "edit/edit.h"
#include "figure/figure.h"
#include "figure/roles.h"
#include "ik/ik.h"
#include "load/load.h"
#include "skeleton/skeleton.h"

namespace mwarp::ik {
namespace {

struct BodyFixture {
  bvh::Clip clip;
  std::unique_ptr<skeleton::Skeleton> s;
  figure::RoleMap roles;
  std::unique_ptr<const figure::Figure> figure;
  std::unique_ptr<LegSolver> leg;
  std::unique_ptr<HeadSolver> head;
  std::vector<LegFrame> leg_frames;
  std::vector<LegGoal> leg_goals;
  std::vector<HeadFrame> head_frames;
  std::vector<HeadGoal> head_goals;
};

const BodyFixture& Body() {
  static BodyFixture* f = [] {
    auto* x = new BodyFixture;
    x->clip = load::ReadClip(std::string(MWARP_SHARED_MOCAP_DIR) + "/cmu_02_01_walk.bvh");
    x->s = std::make_unique<skeleton::Skeleton>(x->clip, skeleton::DetectPositionPolicy(x->clip));
    x->roles = figure::DetectRoles(*x->s);
    x->figure = std::make_unique<const figure::Figure>(x->clip, *x->s, x->roles);
    x->leg = std::make_unique<LegSolver>(*x->figure, figure::Side::kRight);
    x->head = std::make_unique<HeadSolver>(*x->figure);
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> pick(0, x->clip.num_frames - 1);
    std::uniform_real_distribution<double> jitter(-0.03, 0.03);
    for (int n = 0; n < 256; ++n) {
      const int i = pick(rng);
      LegFrame lf;
      x->leg->Prepare(x->clip.Frame(i), &lf);
      const double len = lf.prev_p_joint[1].norm() + lf.prev_p_joint[2].norm();
      LegGoal g;  // the captured ankle lifted towards the hip and jittered: in reach
      g.p_world_ankle = lf.p_world_joint[2] + 0.05 * (lf.p_world_joint[0] - lf.p_world_joint[2]) +
                        len * Vec3(jitter(rng), jitter(rng), jitter(rng));
      x->leg_frames.push_back(lf);
      x->leg_goals.push_back(g);
      HeadFrame hf;
      x->head->Prepare(x->clip.Frame(i), &hf);
      HeadGoal h;
      h.p_world_head = hf.p_world_joint[0] + Eigen::AngleAxisd(0.1, Vec3::UnitX()) *
                                                 (hf.p_world_joint[2] - hf.p_world_joint[0]);
      x->head_frames.push_back(hf);
      x->head_goals.push_back(h);
    }
    return x;
  }();
  return *f;
}

void BM_LegSolve(benchmark::State& state) {
  const BodyFixture& f = Body();
  bench::SolveRoundRobin<ChainResult>(state, *f.leg, f.leg_frames, f.leg_goals);
}
BENCHMARK(BM_LegSolve);

void BM_HeadSolve(benchmark::State& state) {
  const BodyFixture& f = Body();
  bench::SolveRoundRobin<ChainResult>(state, *f.head, f.head_frames, f.head_goals);
}
BENCHMARK(BM_HeadSolve);

// One constrained frame with five effectors, through edit::Edit (k = 0: the warp touches frame m
// only, so this is the per-frame solve cost plus the pipeline's fixed work).
void BM_FiveEffectorFrame(benchmark::State& state) {
  const BodyFixture& f = Body();
  constraints::ConstraintSet set;
  using constraints::Effector;
  const Effector effs[] = {Effector::kRightHand, Effector::kLeftHand, Effector::kRightFoot,
                           Effector::kLeftFoot, Effector::kHead};
  for (int n = 0; n < 5; ++n) {
    constraints::Constraint c;
    c.index = n;
    c.frame = 100;
    c.effector = effs[n];
    c.is_offset = true;
    c.target = n < 2 ? Vec3(0, -0.3, 0) : Vec3::Zero();
    c.k = 0;
    set.constraints.push_back(c);
  }
  const edit::EditOptions options;
  for (auto _ : state) {
    const edit::EditResult r = edit::Edit(*f.figure, set, options);
    benchmark::DoNotOptimize(r.all_met);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FiveEffectorFrame);

}  // namespace
}  // namespace mwarp::ik
