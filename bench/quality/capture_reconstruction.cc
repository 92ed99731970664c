// Capture reconstruction of the arms (issue 20): key the hand at frame f where the capture has it
// at f + h (capture_samples.h: h = 1/12 s, 0.25, 0.5, 1 s, the body of f + h carried onto f's
// hips), solve, and compare the solved elbow with the capture's at f + h. Prints a table,
// asserts nothing; README "Swivel model" quotes it.
//
//   capture_reconstruction [--all]   (default: held-out subjects only; --all: every subject)
//
// Each rule is the real solver (ik::ArmSolver, limits and reach adjustment included) on the
// goal, its rotations written into the frame and measured by this build's FK (skeleton.h):
//   keep, relative, table, learned   --swivel, the goal giving the wrist position and the
//                                    captured hand orientation of f + h;
//   keep, learned (position only)    the goal giving the wrist position alone;
//   two-bone, captured pole          a plain two-bone solve (shoulder of f fixed, no collar,
//                                    chest or limits) with its pole target at the captured
//                                    elbow of frame f, as an animation package's IK with a pole
//                                    target set from the capture;
//   two-bone, future pole (bound)    the same with the pole at the captured elbow of f + h:
//                                    what a perfect swivel gives with this shoulder.
// Figures per horizon: the elbow error |E_solved - E_captured(f + h)| / (upper + lower arm),
// median / p90 in %, and the median swivel error, the angle about the solved shoulder-wrist axis
// between the solved and the captured elbow (over samples whose both elbows are at least 5 % of
// the arm off that axis), in degrees.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ik/chain.h"
#include "quality/capture_samples.h"
#include "skeleton/skeleton.h"

namespace mwarp::reconstruction {
namespace {

using capture::ArmSample;
using capture::kNumHorizons;
using capture::Quantile;

enum Rule {
  kKeep,
  kRelative,
  kTable,
  kLearned,
  kKeepPosition,
  kLearnedPosition,
  kTwoBone,
  kTwoBoneFuture,
  kNumRules
};
const char* kRuleNames[kNumRules] = {"keep",
                                     "relative",
                                     "table",
                                     "learned",
                                     "keep, position only",
                                     "learned, position only",
                                     "two-bone, captured pole",
                                     "two-bone, future pole (bound)"};

struct Errors {
  std::vector<double> elbow[kNumHorizons];
  std::vector<double> swivel[kNumHorizons];
};

// The plain two-bone elbow: shoulder S, goal W, bones lu, ll, in the plane of the pole target P.
Vec3 TwoBoneElbow(const Vec3& S, const Vec3& W, const Vec3& P, double lu, double ll) {
  const Vec3 g = W - S;
  const double d = std::clamp(g.norm(), std::abs(lu - ll), lu + ll);
  const Vec3 a = g.normalized();
  Vec3 p = (P - S) - (P - S).dot(a) * a;
  p = p.norm() > 0.0 ? Vec3(p.normalized()) : Vec3(a.unitOrthogonal());
  const double c = std::clamp((lu * lu + d * d - ll * ll) / (2.0 * d), -lu, lu);
  return S + c * a + std::sqrt(std::max(0.0, lu * lu - c * c)) * p;
}

void Record(const ArmSample& a, const Vec3& S, const Vec3& W, const Vec3& E, Errors* out) {
  out->elbow[a.horizon].push_back(100.0 * (E - a.truth_elbow).norm() / a.arm);
  const Vec3 axis = (W - S).normalized();
  auto perp = [&](const Vec3& v) { return Vec3(v - v.dot(axis) * axis); };
  const Vec3 e = perp(E - S), t = perp(a.truth_elbow - S);
  if (e.norm() < 0.05 * a.arm || t.norm() < 0.05 * a.arm) return;
  out->swivel[a.horizon].push_back(std::atan2(e.cross(t).norm(), e.dot(t)) * kRadToDeg);
}

int Main(int argc, char** argv) {
  bool all = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--all") == 0) {
      all = true;
    } else {
      std::fprintf(stderr, "usage: capture_reconstruction [--all]\n");
      return 2;
    }
  }
  Errors errors[kNumRules];
  std::size_t n[kNumHorizons] = {};
  std::vector<double> frame;
  skeleton::Pose pose;
  for (int ci = 0; ci < capture::kNumClips; ++ci) {
    if (!all && capture::kClips[ci].train) continue;
    capture::ForEachArmSample(ci, [&](const figure::Figure& fig, const ik::ArmSolver& solver,
                                      const bvh::Clip& clip, const ArmSample& a) {
      ++n[a.horizon];
      const auto& ch = solver.chain();
      const skeleton::Skeleton& sk = fig.skeleton();
      const std::span<const double> captured = clip.Frame(a.frame);
      for (int rule = kKeep; rule <= kLearnedPosition; ++rule) {
        ik::ArmGoal goal;
        goal.p_world_wrist = a.goal_wrist;
        if (rule <= kLearned) goal.world_R_wrist = Quat(a.goal_hand);
        goal.swivel = rule == kRelative                              ? ik::SwivelMode::kRelative
                      : rule == kTable                               ? ik::SwivelMode::kTable
                      : rule == kLearned || rule == kLearnedPosition ? ik::SwivelMode::kLearned
                                                                     : ik::SwivelMode::kKeep;
        ik::ChainResult r;
        solver.Solve(a.af, goal, &r);
        frame.assign(captured.begin(), captured.end());
        ik::ApplyRotations(sk, r, captured, frame);
        skeleton::ComputePose(sk, frame, &pose);
        Record(a, pose.p_world[U(ch[2])], pose.p_world[U(ch[4])], pose.p_world[U(ch[3])],
               &errors[rule]);
      }
      const Vec3& S = a.af.p_world_joint[2];
      const double lu = a.af.prev_p_joint[3].norm(), ll = a.af.prev_p_joint[4].norm();
      const Vec3 W =
          S + std::min((a.goal_wrist - S).norm(), lu + ll) * (a.goal_wrist - S).normalized();
      Record(a, S, W, TwoBoneElbow(S, a.goal_wrist, a.af.p_world_joint[3], lu, ll),
             &errors[kTwoBone]);
      Record(a, S, W, TwoBoneElbow(S, a.goal_wrist, a.truth_elbow, lu, ll),
             &errors[kTwoBoneFuture]);
    });
  }
  std::printf("%s subjects; keys per horizon:", all ? "every" : "held-out");
  for (int h = 0; h < kNumHorizons; ++h) std::printf(" %zu", n[h]);
  std::printf("\nelbow error, %% of arm, median / p90 (swivel error, median, deg)\n\n");
  std::printf("| rule |");
  for (int h = 0; h < kNumHorizons; ++h) std::printf(" %s |", capture::kHorizonNames[h]);
  std::printf("\n| --- | --- | --- | --- | --- |\n");
  for (int rule = 0; rule < kNumRules; ++rule) {
    std::printf("| %s |", kRuleNames[rule]);
    for (int h = 0; h < kNumHorizons; ++h)
      std::printf(" %.2f / %.2f (%.1f) |", Quantile(errors[rule].elbow[h], 0.5),
                  Quantile(errors[rule].elbow[h], 0.9), Quantile(errors[rule].swivel[h], 0.5));
    std::printf("\n");
  }
  const double keep = Quantile(errors[kKeep].elbow[3], 0.5);
  const double learned = Quantile(errors[kLearned].elbow[3], 0.5);
  std::printf("\nat 1 s: learned's median elbow error is %.1f %% below keep's\n",
              100.0 * (keep - learned) / keep);
  return 0;
}

}  // namespace
}  // namespace mwarp::reconstruction

int main(int argc, char** argv) { return mwarp::reconstruction::Main(argc, argv); }
