// Tests of the multilevel B-spline fit (MultilevelBSpline) against independent truth.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "warp/warp.h"
#include "warp_test_util.h"

namespace mwarp::warp {
namespace {

using testing::CentredCubicBSpline;
using testing::kFitTolerance;
using testing::kSameCurve;
using testing::MaxAbs;
using testing::MaxSecondDifference;

// Random points at distinct integer frames of [0, frames), d uniform in [-scale, scale].
std::vector<DisplacementPoint> RandomIntegerPoints(std::mt19937_64& rng, int frames, int count,
                                                   double scale) {
  std::vector<int> all(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) all[static_cast<std::size_t>(f)] = f;
  std::shuffle(all.begin(), all.end(), rng);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<DisplacementPoint> pts;
  for (int i = 0; i < count; ++i)
    pts.push_back({static_cast<double>(all[static_cast<std::size_t>(i)]), u(rng)});
  return pts;
}

TEST(MultilevelBSpline, ReproducesRandomIntegerPointsExactly) {
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    std::mt19937_64 rng(seed);
    const int frames = 2 + static_cast<int>(rng() % 400);
    const int count = 1 + static_cast<int>(rng() % static_cast<std::uint64_t>(frames));
    // Scales from 1e-3 to 1e4 exercise both the absolute and the relative branch of the tolerance.
    const double scale = std::pow(10.0, -3.0 + 7.0 * static_cast<double>(rng() % 1000) / 999.0);
    const auto pts = RandomIntegerPoints(rng, frames, count, scale);
    const MultilevelBSpline curve = MultilevelBSpline::Fit(0.0, frames - 1.0, pts);
    double dmax = 0.0;
    for (const auto& p : pts) dmax = std::max(dmax, std::abs(p.d));
    const double tol = kFitTolerance * std::max(1.0, dmax);
    ASSERT_TRUE(curve.stats().tolerance_met) << "max residual " << curve.stats().max_residual;
    std::vector<double> all(static_cast<std::size_t>(frames));
    curve.EvaluateFrames(0, all);
    double worst = 0.0;
    for (const auto& p : pts) {
      worst = std::max(worst, std::abs(curve.Evaluate(p.t) - p.d));
      worst = std::max(worst, std::abs(all[static_cast<std::size_t>(p.t)] - p.d));
    }
    EXPECT_LE(worst, tol);
    // The reported residual is the true one, up to the two evaluation paths' rounding.
    EXPECT_NEAR(curve.stats().max_residual, worst, kSameCurve * std::max(1.0, dmax) * 10.0);
    EXPECT_EQ(curve.stats().points, count);
  }
}

TEST(MultilevelBSpline, ReproducesNonIntegerPoints) {
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> ut(0.0, 100.0);
    std::uniform_real_distribution<double> ud(-1.0, 1.0);
    std::vector<DisplacementPoint> pts;
    for (int i = 0; i < 30; ++i) pts.push_back({ut(rng), ud(rng)});
    const MultilevelBSpline curve = MultilevelBSpline::Fit(0.0, 100.0, pts);
    // Distinct real t are separated by > 0 frames, so some level separates every neighbourhood;
    // the default cap of 24 levels reaches spacing 20 / 2^23 ~ 2.4e-6 frames.
    ASSERT_TRUE(curve.stats().tolerance_met) << "max residual " << curve.stats().max_residual;
    for (const auto& p : pts) EXPECT_NEAR(curve.Evaluate(p.t), p.d, kFitTolerance);
  }
}

TEST(MultilevelBSpline, EvaluateFramesMatchesEvaluate) {
  std::mt19937_64 rng(7);
  const auto pts = RandomIntegerPoints(rng, 300, 40, 5.0);
  const MultilevelBSpline curve = MultilevelBSpline::Fit(0.0, 299.0, pts);
  std::vector<double> buf(260);
  curve.EvaluateFrames(20, buf);  // frames 20 .. 279, a sub-range
  for (std::size_t i = 0; i < buf.size(); ++i) {
    EXPECT_NEAR(buf[i], curve.Evaluate(20.0 + static_cast<double>(i)), kSameCurve * 5.0)
        << "frame " << 20 + i;
  }
}

// Dense B-spline design matrix of the lattice with origin `origin`, spacing s and n intervals:
// A(i, j + 1) = B((t_i - origin) / s - j) for controls j = -1 .. n + 1.
Eigen::MatrixXd DesignMatrix(const std::vector<double>& t, double origin, double s, int n) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(t.size()), n + 3);
  for (std::size_t i = 0; i < t.size(); ++i) {
    for (int j = -1; j <= n + 1; ++j) {
      a(static_cast<Eigen::Index>(i), j + 1) = CentredCubicBSpline((t[i] - origin) / s - j);
    }
  }
  return a;
}

double EvalDense(const Eigen::VectorXd& b, double origin, double s, int n, double t) {
  double sum = 0.0;
  for (int j = -1; j <= n + 1; ++j) sum += b(j + 1) * CentredCubicBSpline((t - origin) / s - j);
  return sum;
}

// With fewer points than controls and every control in at most one point's neighbourhood, eq. 19
// is exactly the minimum-norm solution of the interpolation system A b = d (each row alone gives
// b = w d / |w|^2), so one MBA level must equal the dense pseudo-inverse solve, everywhere.
TEST(MultilevelBSpline, OneLevelEqualsDenseMinimumNormSolveWhenNeighbourhoodsAreDisjoint) {
  const double lo = 0.0;
  const double hi = 40.0;
  const double s = 2.0;  // 20 intervals, 23 controls; L is a multiple of s so the origin is lo
  const int n = 20;
  // Consecutive t at least 4 lattice units (8 frames) apart: disjoint 4-control neighbourhoods.
  const std::vector<double> t = {1.3, 9.7, 18.2, 27.9, 36.5};
  const std::vector<double> d = {0.8, -1.7, 2.5, 0.3, -0.9};
  std::vector<DisplacementPoint> pts;
  for (std::size_t i = 0; i < t.size(); ++i) pts.push_back({t[i], d[i]});
  FitOptions options;
  options.coarsest_spacing = s;
  options.max_levels = 1;
  const MultilevelBSpline curve = MultilevelBSpline::Fit(lo, hi, pts, options);
  ASSERT_EQ(curve.stats().levels, 1);

  const Eigen::MatrixXd a = DesignMatrix(t, lo, s, n);
  const Eigen::VectorXd rhs = Eigen::Map<const Eigen::VectorXd>(d.data(), 5);
  const Eigen::VectorXd b = a.completeOrthogonalDecomposition().solve(rhs);
  // A 5 x 23 system with orthogonal rows of norm ~0.7: both solutions are accurate to ~1e-15.
  for (int k = 0; k <= 400; ++k) {
    const double tk = lo + (hi - lo) * k / 400.0;
    EXPECT_NEAR(curve.Evaluate(tk), EvalDense(b, lo, s, n, tk), 1e-13) << "t " << tk;
  }
  EXPECT_TRUE(curve.stats().tolerance_met);
}

// With more points than controls no spline meets them all. Least squares minimises the residual's
// 2-norm over all control vectors, so one MBA level (a local, not a global, solution) can never
// beat the dense solve; and the multilevel fit, allowed finer levels, reaches the tolerance.
TEST(MultilevelBSpline, OneLevelResidualIsNoSmallerThanDenseLeastSquares) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    std::mt19937_64 rng(seed);
    const double s = 4.0;  // [0, 20]: 5 intervals, 8 controls, 21 points
    const int n = 5;
    std::vector<double> t;
    std::vector<DisplacementPoint> pts;
    std::uniform_real_distribution<double> ud(-1.0, 1.0);
    for (int f = 0; f <= 20; ++f) {
      t.push_back(f);
      pts.push_back({static_cast<double>(f), ud(rng)});
    }
    FitOptions one;
    one.coarsest_spacing = s;
    one.max_levels = 1;
    const MultilevelBSpline coarse = MultilevelBSpline::Fit(0.0, 20.0, pts, one);
    EXPECT_EQ(coarse.stats().levels, 1);
    EXPECT_FALSE(coarse.stats().tolerance_met);

    const Eigen::MatrixXd a = DesignMatrix(t, 0.0, s, n);
    Eigen::VectorXd rhs(21);
    for (int i = 0; i < 21; ++i) rhs(i) = pts[static_cast<std::size_t>(i)].d;
    const Eigen::VectorXd b = a.colPivHouseholderQr().solve(rhs);
    const double ls = (rhs - a * b).norm();
    double mba = 0.0;
    for (const auto& p : pts) mba += std::pow(p.d - coarse.Evaluate(p.t), 2);
    mba = std::sqrt(mba);
    EXPECT_GE(mba, ls * (1.0 - 1e-12));  // 1e-12: the QR's rounding on a conditioned 21 x 8 system
    // The reported max residual is the one-level fit's.
    double worst = 0.0;
    for (const auto& p : pts) worst = std::max(worst, std::abs(p.d - coarse.Evaluate(p.t)));
    EXPECT_NEAR(coarse.stats().max_residual, worst, 1e-15 * 21);

    FitOptions many = one;
    many.max_levels = 24;
    const MultilevelBSpline fine = MultilevelBSpline::Fit(0.0, 20.0, pts, many);
    EXPECT_TRUE(fine.stats().tolerance_met);
    EXPECT_LE(fine.stats().max_residual, kFitTolerance);
  }
}

// On the finest lattice (spacing 1/4 frame) the dense minimum-norm solve interpolates integer-frame
// points too, but each point gets its own spike: sampled at frames, it is d at the points and 0
// elsewhere. MBA interpolates the same points with a smooth curve. Compared: both meet the points,
// and the MBA curve's largest second difference is far below the spike curve's.
TEST(MultilevelBSpline, InterpolatesWhereDenseFineSolveDoesButSmoothly) {
  std::vector<double> t;
  std::vector<DisplacementPoint> pts;
  for (int f : {10, 25, 40, 55}) {
    t.push_back(f);
    pts.push_back({static_cast<double>(f), 1.0});
  }
  t.insert(t.begin(), {0.0, 1.0});
  pts.insert(pts.begin(), {{0.0, 0.0}, {1.0, 0.0}});
  t.insert(t.end(), {63.0, 64.0});
  pts.insert(pts.end(), {{63.0, 0.0}, {64.0, 0.0}});
  const double s = 0.25;
  const int n = 256;
  const Eigen::MatrixXd a = DesignMatrix(t, 0.0, s, n);
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) rhs(static_cast<Eigen::Index>(i)) = pts[i].d;
  const Eigen::VectorXd b = a.completeOrthogonalDecomposition().solve(rhs);
  std::vector<double> dense(65);
  for (int f = 0; f <= 64; ++f) dense[static_cast<std::size_t>(f)] = EvalDense(b, 0.0, s, n, f);

  const MultilevelBSpline curve = MultilevelBSpline::Fit(0.0, 64.0, pts);
  std::vector<double> mba(65);
  curve.EvaluateFrames(0, mba);
  for (const auto& p : pts) {
    EXPECT_NEAR(dense[static_cast<std::size_t>(p.t)], p.d, 1e-12);  // rank-full 8 x 259 solve
    EXPECT_NEAR(mba[static_cast<std::size_t>(p.t)], p.d, kFitTolerance);
  }
  const double dense_d2 = MaxSecondDifference(dense);
  const double mba_d2 = MaxSecondDifference(mba);
  EXPECT_NEAR(dense_d2, 2.0, 1e-12);  // a lone spike of height 1: second difference -2
  // A plateau of height 1 between frames 10 and 55 reached within ~9 frames of zero anchors: a
  // smooth curve needs a second difference of order 4 / 9^2 ~ 0.05; 0.4 leaves room, 2 would not.
  EXPECT_LT(mba_d2, 0.4) << "dense " << dense_d2;
}

TEST(MultilevelBSpline, SameFramePointsMergeToTheirMean) {
  const std::vector<DisplacementPoint> pts = {{5.0, 1.0}, {12.0, 2.0}, {5.0, 3.0}, {5.0, 5.0}};
  const MultilevelBSpline curve = MultilevelBSpline::Fit(0.0, 20.0, pts);
  EXPECT_EQ(curve.stats().points, 2);
  EXPECT_EQ(curve.stats().merged_duplicates, 2);
  EXPECT_NEAR(curve.Evaluate(5.0), 3.0, kFitTolerance * 5.0);
  EXPECT_NEAR(curve.Evaluate(12.0), 2.0, kFitTolerance * 5.0);
}

TEST(MultilevelBSpline, NoPointsIsTheZeroCurve) {
  const MultilevelBSpline curve = MultilevelBSpline::Fit(0.0, 10.0, {});
  EXPECT_EQ(curve.stats().levels, 0);
  EXPECT_TRUE(curve.stats().tolerance_met);
  std::vector<double> buf(11, 7.0);
  curve.EvaluateFrames(0, buf);
  for (double v : buf) EXPECT_EQ(v, 0.0);
}

TEST(MultilevelBSpline, LevelCapIsReportedWhenItBinds) {
  // Two points one frame apart with opposite signs: spacing 8 cannot separate them in 2 levels.
  const std::vector<DisplacementPoint> pts = {{20.0, 1.0}, {21.0, -1.0}};
  FitOptions options;
  options.coarsest_spacing = 8.0;
  options.max_levels = 2;
  const MultilevelBSpline curve = MultilevelBSpline::Fit(0.0, 40.0, pts, options);
  EXPECT_EQ(curve.stats().levels, 2);
  EXPECT_FALSE(curve.stats().tolerance_met);
  const double worst =
      std::max(std::abs(curve.Evaluate(20.0) - 1.0), std::abs(curve.Evaluate(21.0) + 1.0));
  EXPECT_GT(worst, 0.1);
  EXPECT_NEAR(curve.stats().max_residual, worst, 1e-15);
}

TEST(MultilevelBSpline, LevelsAddedUntilSpacingSeparatesIntegerFrames) {
  // Spacing 16 down to 1/4: log2(16) + 3 = 7 levels at most for integer frames (see warp.h).
  std::mt19937_64 rng(3);
  const auto pts = RandomIntegerPoints(rng, 81, 81, 1.0);  // every frame of [0, 80]
  FitOptions options;
  options.coarsest_spacing = 16.0;
  const MultilevelBSpline curve = MultilevelBSpline::Fit(0.0, 80.0, pts, options);
  EXPECT_TRUE(curve.stats().tolerance_met);
  EXPECT_LE(curve.stats().levels, 7);
}

TEST(MultilevelBSpline, CoarsestSpacingIsAFifthOfTheDomain) {
  EXPECT_EQ(CoarsestSpacing(100.0), 20.0);
  EXPECT_EQ(CoarsestSpacing(0.0), 0.25);
  const std::vector<DisplacementPoint> pts = {{50.0, 1.0}};
  EXPECT_EQ(MultilevelBSpline::Fit(0.0, 100.0, pts).stats().coarsest_spacing, 20.0);
}

}  // namespace
}  // namespace mwarp::warp
