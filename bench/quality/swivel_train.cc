// Trains the reach potential of the learned elbow swivel (src/ik/swivel_model.h) and prints its
// figures; `--write PATH` writes the coefficients as src/ik/swivel_model_coefficients.h.
//
//   swivel_train [--write src/ik/swivel_model_coefficients.h]
//
// Samples: capture_samples.h (the hand keyed where the capture has it 1/12 s to 1 s later, the
// body carried onto the keyed frame's hips). For each sample the target is the captured elbow's
// swivel change from kKeep's on the new shoulder-wrist axis (captured chest and collar, no reach
// adjustment), and a predicted change delta is scored by the elbow error it gives on the ideal
// two-bone circle (% of the arm): |E(delta) - E_captured|, E(delta) the elbow at swivel
// phi_keep + delta on the circle the bones allow around the new axis.
//
// Fit: the 9 coefficients of the reach potential (swivel_model.h), on position-only goals (the
// hand's captured orientation kept, which is what the reach term serves), by ridge regression
// (lambda 1e-3) weighted by r q (the elbow circle's radius times the captured elbow's distance
// from the axis, both / arm: a swivel is worth little where either is small), then three rounds
// of reweighting by 1 / max(|residual|, 0.02) (a robust, L1-like fit: the swivel's large jumps
// would otherwise dominate). The built-in coefficients are fitted on the training subjects only;
// the "leave one subject out" figures fit on every other subject for each held-out one. The hand
// term has no fitted coefficients (two constants in swivel_model.h, picked in an exploration over
// all the shared clips, where neither mattered much).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "ik/swivel.h"
#include "ik/swivel_model.h"
#include "quality/capture_samples.h"

namespace mwarp::train {
namespace {

using capture::ArmSample;
using capture::kNumHorizons;
using capture::Quantile;

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

struct Sample {
  int group = 0, horizon = 0;
  bool train = false;
  ik::SwivelModelArm arm;
  ik::SwivelModelPose captured, now_hand, now_position;
  double y = 0.0;                    // the captured swivel change over kKeep, radians
  double z = 0.0, r = 0.0, q = 0.0;  // elbow error geometry, / arm
  double beta_captured = 0.0, beta_goal = 0.0, phi_keep = 0.0;
};

// Elbow error (/ arm) of a swivel change delta: the elbow at height z (along the axis, from the
// circle's centre), radius r on the circle, q the captured elbow's distance from the axis.
double ElbowError(const Sample& s, double delta) {
  return std::sqrt(
      std::max(0.0, s.z * s.z + s.r * s.r + s.q * s.q - 2 * s.r * s.q * std::cos(delta - s.y)));
}

Sample MakeSample(const figure::Figure& fig, const ik::ArmSolver& solver, const ArmSample& a) {
  const ik::ArmFrame& f = a.af;
  Sample s;
  s.group = capture::GroupOf(a.clip);
  s.train = capture::kClips[a.clip].train;
  s.horizon = a.horizon;
  s.arm = {f.prev_p_joint[3].norm(), f.prev_p_joint[4].norm()};
  const Vec3& hand = fig.anatomy().hand_axis(a.side);
  const Mat3& collar = f.world_R_joint[1];
  const ik::SwivelBasis basis = solver.Basis(f.world_R_joint[0]);
  const Vec3 S = f.p_world_joint[2];
  s.captured = {collar * f.collar_axis, collar * f.collar_pole, (f.p_world_joint[4] - S).norm(),
                f.world_R_joint[4] * hand, basis};
  const Vec3 g = a.goal_wrist - S;
  const double d = g.norm();
  const Vec3 axis = g / d;
  const Vec3 keep = ik::CarryPole(s.captured.axis, axis, s.captured.pole);
  s.now_hand = {axis, keep, d, a.goal_hand * hand, basis};
  s.now_position = {axis, keep, d, f.world_R_joint[4] * hand, basis};
  const ik::SwivelFrame sf = ik::MakeSwivelFrame(axis, basis);
  s.phi_keep = ik::SwivelAngle(sf, keep);
  const Vec3 e = a.truth_elbow - S;
  const double along = e.dot(axis);
  const Vec3 inplane = e - along * axis;
  s.y = Wrap(ik::SwivelAngle(sf, inplane) - s.phi_keep);
  const double lu = s.arm.upper, ll = s.arm.lower, L = a.arm;
  const double dc = std::min(d, L);
  const double cos_a = std::clamp((lu * lu + dc * dc - ll * ll) / (2 * lu * dc), -1.0, 1.0);
  s.r = lu * std::sqrt(1 - cos_a * cos_a) / L;
  s.z = (along - lu * cos_a) / L;
  s.q = inplane.norm() / L;
  s.beta_captured = f.beta;
  s.beta_goal = solver.HandRollOf(a.goal_hand, f.world_R_joint[0]);
  return s;
}

ik::SwivelReachTerms Features(const Sample& s) {
  const ik::SwivelReachTerms t0 =
      ik::SwivelReachTermsOf(s.captured.axis, s.captured.reach, s.captured.basis, s.arm);
  const ik::SwivelReachTerms t1 = ik::SwivelReachTermsOf(s.now_position.axis, s.now_position.reach,
                                                         s.now_position.basis, s.arm);
  ik::SwivelReachTerms x;
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = t1[i] - t0[i];
  return x;
}

// The fit of the header comment on the samples `use` accepts.
template <typename Use>
ik::SwivelModelCoefficients Fit(const std::vector<Sample>& samples, Use&& use) {
  constexpr int k = ik::kSwivelReachTerms;
  using Vec = Eigen::Matrix<double, k, 1>;
  Vec c = Vec::Zero();
  for (int round = 0; round <= 3; ++round) {
    Eigen::Matrix<double, k, k> A = 1e-3 * Eigen::Matrix<double, k, k>::Identity();
    Vec b = Vec::Zero();
    for (const Sample& s : samples) {
      if (!use(s)) continue;
      const ik::SwivelReachTerms t = Features(s);
      const Vec x = Eigen::Map<const Vec>(t.data());
      double w = s.r * s.q;
      if (round > 0) w /= std::max(std::abs(s.y - x.dot(c)), 0.02);
      A += w * x * x.transpose();
      b += w * s.y * x;
    }
    c = A.ldlt().solve(b);
  }
  ik::SwivelModelCoefficients out;
  for (int i = 0; i < k; ++i) out.reach[U(i)] = c(i);
  return out;
}

// One table row: per horizon, median / p90 elbow error (% of arm) and the median swivel error
// (degrees, over samples whose circle and captured elbow are both >= 5 % of the arm off the axis).
template <typename Delta, typename Use>
void Row(const char* label, const std::vector<Sample>& samples, Use&& use, Delta&& delta) {
  std::printf("| %-34s |", label);
  for (int h = 0; h < kNumHorizons; ++h) {
    std::vector<double> e, sw;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const Sample& s = samples[i];
      if (s.horizon != h || !use(s)) continue;
      const double d = delta(i);
      e.push_back(100 * ElbowError(s, d));
      if (s.q > 0.05 && s.r > 0.05) sw.push_back(std::abs(Wrap(d - s.y)) * kRadToDeg);
    }
    std::printf(" %.2f / %.2f (%.1f) |", Quantile(e, 0.5), Quantile(e, 0.9), Quantile(sw, 0.5));
  }
  std::printf("\n");
}

void WriteHeader(const std::string& path, const ik::SwivelModelCoefficients& c) {
  std::ofstream out(path);
  out << "// Internal to src/ik: the learned coefficients of swivel_model.cc (written by\n"
         "// bench/quality/swivel_train --write; fitted on the training subjects of\n"
         "// bench/quality/capture_samples.h).\n"
         "#pragma once\n\n"
         "#include \"ik/swivel_model.h\"\n\n"
         "namespace mwarp::ik::internal {\n\n"
         "// Radians per term: p1, p2, p3, p1^2, p1 p2, p1 p3, p2^2, p2 p3, p3^2 "
         "(swivel_model.h).\n"
         "inline constexpr SwivelReachTerms kSwivelReachCoefficients = {\n";
  // One fixed-width value a line, so the file is as clang-format leaves it.
  const char* names[] = {"p1", "p2", "p3", "p1^2", "p1 p2", "p1 p3", "p2^2", "p2 p3", "p3^2"};
  char buf[96];
  for (std::size_t i = 0; i < c.reach.size(); ++i) {
    std::snprintf(buf, sizeof buf, "    %+.16e,  // %s\n", c.reach[i], names[i]);
    out << buf;
  }
  out << "};\n\n}  // namespace mwarp::ik::internal\n";
  if (!out) {
    std::fprintf(stderr, "swivel_train: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

int Main(int argc, char** argv) {
  std::string write;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--write") == 0 && i + 1 < argc) {
      write = argv[++i];
    } else {
      std::fprintf(stderr, "usage: swivel_train [--write PATH]\n");
      return 2;
    }
  }
  std::vector<Sample> samples;
  for (int ci = 0; ci < capture::kNumClips; ++ci)
    capture::ForEachArmSample(
        ci, [&](const figure::Figure& fig, const ik::ArmSolver& solver, const bvh::Clip&,
                const ArmSample& a) { samples.push_back(MakeSample(fig, solver, a)); });
  const std::vector<std::string> groups = capture::GroupNames();
  std::size_t held = 0;
  for (const Sample& s : samples) held += s.train ? 0 : 1;
  std::printf("%zu samples (%zu held out), %zu subjects\n", samples.size(), held, groups.size());

  const ik::SwivelModelCoefficients built_in =
      Fit(samples, [](const Sample& s) { return s.train; });
  std::printf("coefficients (training subjects):");
  for (double v : built_in.reach) std::printf(" %.4f", v);
  std::printf("\n");
  // Leave one subject out: each subject's samples predicted by a fit on all the others.
  std::vector<double> loso(samples.size(), 0.0);
  for (int g = 0; g < static_cast<int>(groups.size()); ++g) {
    const ik::SwivelModelCoefficients c =
        Fit(samples, [g](const Sample& s) { return s.group != g; });
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (samples[i].group == g)
        loso[i] = ik::ModelSwivelChange(samples[i].captured, samples[i].now_position, false,
                                        samples[i].arm, c);
  }
  auto held_out = [](const Sample& s) { return !s.train; };
  auto all = [](const Sample&) { return true; };
  auto zero = [](std::size_t) { return 0.0; };
  auto reach = [&](std::size_t i) {
    return ik::ModelSwivelChange(samples[i].captured, samples[i].now_position, false,
                                 samples[i].arm, built_in);
  };
  auto hand = [&](std::size_t i) {
    return ik::ModelSwivelChange(samples[i].captured, samples[i].now_hand, true, samples[i].arm,
                                 built_in);
  };
  auto relative = [&](std::size_t i) {
    return ik::TablePhi(samples[i].beta_goal) - ik::TablePhi(samples[i].beta_captured);
  };
  auto table = [&](std::size_t i) {
    return Wrap(ik::TablePhi(samples[i].beta_goal) - samples[i].phi_keep);
  };
  auto oracle = [&](std::size_t i) { return samples[i].y; };
  std::printf("\nIdeal circle, elbow error %% of arm median / p90 (swivel error median, deg)\n");
  std::printf("| goal: rule | 1/12 s | 0.25 s | 0.5 s | 1 s |\n| --- | --- | --- | --- | --- |\n");
  std::printf("held-out subjects, hand goals (position and orientation):\n");
  Row("keep", samples, held_out, zero);
  Row("relative", samples, held_out, relative);
  Row("table", samples, held_out, table);
  Row("learned (hand term)", samples, held_out, hand);
  Row("captured swivel (bound)", samples, held_out, oracle);
  std::printf("held-out subjects, position-only goals:\n");
  Row("keep", samples, held_out, zero);
  Row("learned (reach term, built-in)", samples, held_out, reach);
  std::printf("every subject, leave one subject out, position-only goals:\n");
  Row("keep", samples, all, zero);
  Row("learned (reach term, LOSO)", samples, all, [&](std::size_t i) { return loso[i]; });
  std::printf("every subject, hand goals:\n");
  Row("keep", samples, all, zero);
  Row("learned (hand term)", samples, all, hand);
  std::printf("\nper subject at 1 s, hand goals, median elbow error %% of arm:\n");
  for (int g = 0; g < static_cast<int>(groups.size()); ++g) {
    std::vector<double> k, m;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (samples[i].group != g || samples[i].horizon != 3) continue;
      k.push_back(100 * ElbowError(samples[i], 0.0));
      m.push_back(100 * ElbowError(samples[i], hand(i)));
    }
    std::printf("  %-11s n %4zu keep %5.2f learned %5.2f\n", groups[U(g)].c_str(), k.size(),
                Quantile(k, 0.5), Quantile(m, 0.5));
  }
  if (!write.empty()) {
    WriteHeader(write, built_in);
    std::printf("wrote %s\n", write.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace mwarp::train

int main(int argc, char** argv) { return mwarp::train::Main(argc, argv); }
