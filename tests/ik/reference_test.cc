// The analytic solver reaches every goal the numerical 12-DOF reference reaches.
#include <gtest/gtest.h>

#include <random>

#include "arm_support.h"
#include "numerical_reference.h"
#include "support/human_clips.h"

namespace mwarp::ik {
namespace {

TEST(NumericalReference, AnalyticReachesEveryGoalTheNumericalOneReaches) {
  int numerical_reached = 0;
  int both = 0;
  int analytic_only = 0;
  for (const auto& c : testing::HumanClips()) {
    const skeleton::Skeleton& s = *c.skeleton;
    const figure::Figure open(c.clip, s, c.roles, test::OpenLimits());
    for (figure::Side side : {figure::Side::kLeft, figure::Side::kRight}) {
      const ArmSolver solver(open, side);
      std::mt19937 rng(5);
      std::uniform_int_distribution<int> pick(0, c.clip.num_frames - 1);
      std::uniform_real_distribution<double> jitter(-0.15, 0.15);
      for (int n = 0; n < 24; ++n) {
        const int i = pick(rng);
        const int j = pick(rng);
        ArmFrame f;
        solver.Prepare(c.clip.Frame(i), &f);
        const test::ChainFk pi = test::Fk(s, solver, c.clip.Frame(i));
        const test::ChainFk pj = test::Fk(s, solver, c.clip.Frame(j));
        const double len = f.prev_p_joint[3].norm() + f.prev_p_joint[4].norm();
        const Mat3 carry = pi.r[0] * pj.r[0].transpose();
        ArmGoal goal;
        // Frame j's hand on frame i's chest, pushed up to 15% of the arm length (some goals
        // thereby leave the reach of the captured shoulder).
        goal.p_world_wrist = pi.p[0] + carry * (pj.p[4] - pj.p[0]) +
                             len * Vec3(jitter(rng), jitter(rng), jitter(rng));
        const Mat3 goal_r = carry * pj.r[4];
        goal.world_R_wrist = Quat(goal_r);
        const test::NumericalResult num = test::NumericalArm(f).Solve(goal.p_world_wrist, goal_r);
        ChainResult r;
        solver.Solve(f, goal, &r);
        const bool analytic = test::IsReached(r.status);
        if (num.converged) {
          ++numerical_reached;
          if (analytic) ++both;
          EXPECT_TRUE(analytic) << c.name << " " << figure::SideName(side) << " i " << i << " j "
                                << j << " analytic " << StatusName(r.status) << " err "
                                << r.position_error;
        } else if (analytic) {
          ++analytic_only;
        }
      }
    }
  }
  std::printf("  numerical reached %d; analytic reached %d of those; analytic only: %d\n",
              numerical_reached, both, analytic_only);
  EXPECT_GT(numerical_reached, 0);
}

}  // namespace
}  // namespace mwarp::ik
