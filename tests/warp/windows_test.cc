// Tests of FitChannelDisplacement: windows, anchors, exactness, smoothness, zeros outside.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "warp/warp.h"
#include "warp_test_util.h"

namespace mwarp::warp {
namespace {

using testing::At;
using testing::kFitTolerance;
using testing::MaxAbs;
using testing::MaxSecondDifference;

// Frames outside every window must hold exactly +0.0 (so original + b is the original's bits).
void ExpectExactZerosOutside(const std::vector<WindowedPoint>& cs, const ChannelDisplacement& r) {
  const auto n = static_cast<std::int64_t>(r.per_frame.size());
  for (std::int64_t f = 0; f < n; ++f) {
    bool inside = false;
    for (const auto& c : cs)
      inside = inside || (f >= c.frame - c.radius && f <= c.frame + c.radius);
    if (!inside) {
      const double v = r.per_frame[static_cast<std::size_t>(f)];
      ASSERT_TRUE(v == 0.0 && !std::signbit(v)) << "frame " << f << " = " << v;
    }
  }
}

TEST(FitChannelDisplacement, ZeroRadiusChangesOnlyThatFrameByExactlyD) {
  const std::vector<WindowedPoint> cs = {{40, 0.123456789, 0}};
  const ChannelDisplacement r = FitChannelDisplacement(cs, 100);
  EXPECT_EQ(r.per_frame[40], 0.123456789);
  ExpectExactZerosOutside(cs, r);
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].first, 40);
  EXPECT_EQ(r.groups[0].last, 40);
  EXPECT_TRUE(r.tolerance_met);
}

TEST(FitChannelDisplacement, NoConstraintsIsAllZero) {
  const ChannelDisplacement r = FitChannelDisplacement({}, 50);
  ASSERT_EQ(r.per_frame.size(), 50u);
  for (double v : r.per_frame) EXPECT_TRUE(v == 0.0 && !std::signbit(v));
  EXPECT_TRUE(r.groups.empty());
}

TEST(FitChannelDisplacement, SinglePointIsASymmetricBumpPeakingAtTheFrame) {
  for (std::int64_t k : {1, 2, 5, 10, 30, 77, 200}) {
    SCOPED_TRACE(::testing::Message() << "k " << k);
    const std::int64_t m = 500;
    const double d = -2.5;
    const std::vector<WindowedPoint> cs = {{m, d, k}};
    const ChannelDisplacement r = FitChannelDisplacement(cs, 1000);
    const auto& b = r.per_frame;
    EXPECT_NEAR(b[m], d, kFitTolerance * std::abs(d));
    for (std::int64_t j = 1; j <= k + 3; ++j) {
      // Mirror-image data on a lattice centred at m: equal up to the rounding of mirrored
      // arithmetic, a few ulps of |d| per level.
      EXPECT_NEAR(At(b, m - j), At(b, m + j), 1e-14 * std::abs(d)) << "j " << j;
      // The bump never leaves [d, 0]: no overshoot, no sign change.
      EXPECT_LE(At(b, m + j), 1e-14);
      EXPECT_GE(At(b, m + j), d * (1.0 + 1e-12));
    }
    ExpectExactZerosOutside(cs, r);
  }
}

// Smoothness of one bump. A cos^2 bump of height d and half-width k has a largest second
// difference of (pi^2 / 2) d / k^2 ~ 4.9 d / k^2; the fitted bump measures 4.6 .. 6.6 d / k^2 for
// k in 10 .. 500, so 8 d / k^2 is the bound. For k < 10 the discrete shape is dominated by the
// two anchor frames and the bound is only the trivial 2|d|.
TEST(FitChannelDisplacement, SingleBumpSecondDifferencesAreBoundedByDOverKSquared) {
  for (std::int64_t k : {10, 15, 20, 30, 45, 60, 120, 250, 500}) {
    SCOPED_TRACE(::testing::Message() << "k " << k);
    const std::vector<WindowedPoint> cs = {{1200, 3.0, k}};
    const ChannelDisplacement r = FitChannelDisplacement(cs, 2400);
    const double kk = static_cast<double>(k * k);
    EXPECT_LE(MaxSecondDifference(r.per_frame), 8.0 * 3.0 / kk);
    // The sub-frame levels (the final exact correction) corrected at most 1e-3 of d, so they add
    // at most 2e-3 d to any second difference (measured: <= 5e-5 d for k >= 10).
    EXPECT_LE(r.groups[0].stats.residual_before_subframe, 1e-3 * 3.0);
  }
  for (std::int64_t k : {1, 2, 3, 5, 7}) {
    const std::vector<WindowedPoint> cs = {{100, 1.0, k}};
    EXPECT_LE(MaxSecondDifference(FitChannelDisplacement(cs, 200).per_frame), 2.0);
  }
}

// Continuity at the window edge. Frames m-k-1 and m-k-2 are anchored at 0, so the curve and its
// first difference vanish there; at the last changed frame m-k the value and the step into the
// unchanged frames are what a C1 bump that flattens one frame later gives: about b''/2 ~ d / k^2.
// Measured for k in 10 .. 500: |b(m-k)| <= 1.2 d / k^2, |b(m-k) - b(m-k+1)| <= 3.2 d / k^2;
// bounds 2 and 4 d / k^2.
TEST(FitChannelDisplacement, ValueAndSlopeFadeToZeroAtTheWindowEdge) {
  for (std::int64_t k : {10, 15, 20, 30, 45, 60, 120, 250, 500}) {
    SCOPED_TRACE(::testing::Message() << "k " << k);
    const std::int64_t m = 1500;
    const double d = 1.75;
    const std::vector<WindowedPoint> cs = {{m, d, k}};
    const ChannelDisplacement r = FitChannelDisplacement(cs, 3000);
    const auto& b = r.per_frame;
    const double kk = static_cast<double>(k * k);
    for (std::int64_t edge : {m - k, m + k}) {
      const std::int64_t inward = edge < m ? edge + 1 : edge - 1;
      const std::int64_t outward = edge < m ? edge - 1 : edge + 1;
      EXPECT_EQ(At(b, outward), 0.0);
      EXPECT_LE(std::abs(At(b, edge)), 2.0 * d / kk) << "edge " << edge;
      EXPECT_LE(std::abs(At(b, edge) - At(b, inward)), 4.0 * d / kk) << "edge " << edge;
    }
    ExpectExactZerosOutside(cs, r);
  }
}

TEST(FitChannelDisplacement, OverlappingWindowsAreFittedTogetherAndBothMet) {
  const std::vector<WindowedPoint> cs = {{100, 2.0, 30}, {120, -1.0, 20}, {300, 0.5, 10}};
  const ChannelDisplacement r = FitChannelDisplacement(cs, 400);
  ASSERT_EQ(r.groups.size(), 2u);
  EXPECT_EQ(r.groups[0].first, 70);
  EXPECT_EQ(r.groups[0].last, 140);
  EXPECT_EQ(r.groups[0].constraints, 2);
  EXPECT_EQ(r.groups[1].first, 290);
  EXPECT_EQ(r.groups[1].last, 310);
  for (const auto& c : cs) {
    EXPECT_NEAR(r.per_frame[static_cast<std::size_t>(c.frame)], c.d, kFitTolerance * 2.0);
  }
  EXPECT_TRUE(r.tolerance_met);
  EXPECT_LE(r.max_residual, kFitTolerance * 2.0);
  ExpectExactZerosOutside(cs, r);
}

TEST(FitChannelDisplacement, TouchingWindowsFormOneRun) {
  // [40, 60] and [61, 81]: consecutive frames, one run, so no anchor lands inside a window.
  const std::vector<WindowedPoint> cs = {{50, 1.0, 10}, {71, 1.0, 10}};
  const ChannelDisplacement r = FitChannelDisplacement(cs, 200);
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].first, 40);
  EXPECT_EQ(r.groups[0].last, 81);
  EXPECT_NEAR(r.per_frame[50], 1.0, kFitTolerance);
  EXPECT_NEAR(r.per_frame[71], 1.0, kFitTolerance);
  // Between two equal constraints 21 frames apart the curve stays up (no dip to the anchors' 0).
  EXPECT_GT(r.per_frame[60], 0.5);
}

TEST(FitChannelDisplacement, SeparateRunsAreIndependent) {
  // The fit of a run depends only on its own constraints: each run equals its own solo fit,
  // bit for bit (same points, same domain, same arithmetic).
  const std::vector<WindowedPoint> a = {{100, 1.0, 20}};
  const std::vector<WindowedPoint> b = {{200, -3.0, 15}};
  std::vector<WindowedPoint> both = a;
  both.insert(both.end(), b.begin(), b.end());
  const auto ra = FitChannelDisplacement(a, 400);
  const auto rb = FitChannelDisplacement(b, 400);
  const auto rab = FitChannelDisplacement(both, 400);
  for (std::size_t f = 0; f < 400; ++f) {
    ASSERT_EQ(rab.per_frame[f], ra.per_frame[f] + rb.per_frame[f]) << "frame " << f;
  }
}

TEST(FitChannelDisplacement, WindowClippedByTheClipHasNoAnchorsThere) {
  const std::vector<WindowedPoint> cs = {{2, 1.0, 10}, {995, -1.0, 10}};
  const ChannelDisplacement r = FitChannelDisplacement(cs, 1000);
  ASSERT_EQ(r.groups.size(), 2u);
  EXPECT_EQ(r.groups[0].first, 0);
  EXPECT_EQ(r.groups[0].last, 12);
  EXPECT_EQ(r.groups[1].first, 985);
  EXPECT_EQ(r.groups[1].last, 999);
  EXPECT_NEAR(r.per_frame[2], 1.0, kFitTolerance);
  EXPECT_NEAR(r.per_frame[995], -1.0, kFitTolerance);
  // Nothing to fade into at the clip's ends, so no zero is forced there: the free end of the fit
  // keeps part of the change (measured: 0.69 two frames before the point at 2, -0.31 four frames
  // after the point at 995; the curve relaxes without data, it is not pinned).
  EXPECT_GT(r.per_frame[0], 0.2);
  EXPECT_LT(r.per_frame[999], -0.2);
  EXPECT_EQ(r.per_frame[13], 0.0);
  EXPECT_EQ(r.per_frame[984], 0.0);
}

TEST(FitChannelDisplacement, HugeRadiusCoversTheClipWithoutOverflow) {
  const std::int64_t huge = std::numeric_limits<std::int64_t>::max();
  const std::vector<WindowedPoint> cs = {{10, 1.0, huge}, {20, 2.0, huge}};
  const ChannelDisplacement r = FitChannelDisplacement(cs, 31);
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].first, 0);
  EXPECT_EQ(r.groups[0].last, 30);
  EXPECT_NEAR(r.per_frame[10], 1.0, kFitTolerance * 2.0);
  EXPECT_NEAR(r.per_frame[20], 2.0, kFitTolerance * 2.0);
}

TEST(FitChannelDisplacement, OneFrameClip) {
  const std::vector<WindowedPoint> cs = {{0, 4.0, 3}};
  const ChannelDisplacement r = FitChannelDisplacement(cs, 1);
  EXPECT_EQ(r.per_frame[0], 4.0);
}

TEST(FitChannelDisplacement, SameFrameTwiceMeetsTheMean) {
  const std::vector<WindowedPoint> cs = {{50, 1.0, 10}, {50, 2.0, 5}};
  const ChannelDisplacement r = FitChannelDisplacement(cs, 100);
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].stats.merged_duplicates, 1);
  EXPECT_NEAR(r.per_frame[50], 1.5, kFitTolerance * 2.0);
  // Two same-frame constraints with k = 0 on a one-frame run go through the fit (no shortcut).
  const std::vector<WindowedPoint> zero = {{50, 1.0, 0}, {50, 2.0, 0}};
  EXPECT_NEAR(FitChannelDisplacement(zero, 100).per_frame[50], 1.5, kFitTolerance * 2.0);
}

// The fit is linear in the data and scaling by a power of two is exact in binary floating point:
// b for 4d must be exactly 4 times b for d (same levels, since the tolerance scales with max|d|).
TEST(FitChannelDisplacement, ScalingDByFourScalesBExactly) {
  const std::vector<WindowedPoint> cs = {{100, 1.5, 25}, {130, -0.75, 25}, {400, 2.0, 60}};
  std::vector<WindowedPoint> cs4 = cs;
  for (auto& c : cs4) c.d *= 4.0;
  const auto r = FitChannelDisplacement(cs, 600);
  const auto r4 = FitChannelDisplacement(cs4, 600);
  for (std::size_t f = 0; f < 600; ++f) ASSERT_EQ(r4.per_frame[f], 4.0 * r.per_frame[f]) << f;
}

// Seeded random constraint sets: every constraint met, exact zeros outside, and the second
// differences bounded by C max|d| / g^2, with g the smallest of (k + 1) and the gaps between
// constrained frames whose windows overlap: the curve must rise from 0 to d within k + 1 frames,
// and change between neighbouring constraints within their gap. A cos^2 bump gives C = 4.9; two
// opposite constraints g apart need up to ~4x that. Measured worst over 300 seeds: C = 25.2;
// bound 50.
TEST(FitChannelDisplacement, RandomConstraintSetsAreExactSmoothAndZeroOutside) {
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    std::mt19937_64 rng(seed);
    const std::int64_t frames = 200 + static_cast<std::int64_t>(rng() % 800);
    const int count = 1 + static_cast<int>(rng() % 8);
    const std::int64_t k = 3 + static_cast<std::int64_t>(rng() % 40);
    std::uniform_real_distribution<double> ud(-1.0, 1.0);
    std::vector<WindowedPoint> cs;
    std::vector<std::int64_t> used;
    while (static_cast<int>(cs.size()) < count) {
      const std::int64_t f = static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(frames));
      if (std::find(used.begin(), used.end(), f) != used.end()) continue;
      used.push_back(f);
      cs.push_back({f, ud(rng), k});
    }
    std::sort(used.begin(), used.end());
    double g = static_cast<double>(k + 1);
    for (std::size_t i = 1; i < used.size(); ++i) {
      const std::int64_t gap = used[i] - used[i - 1];
      if (gap <= 2 * k + 1) g = std::min(g, static_cast<double>(gap));
    }
    double dmax = 0.0;
    for (const auto& c : cs) dmax = std::max(dmax, std::abs(c.d));

    const ChannelDisplacement r = FitChannelDisplacement(cs, frames);
    ASSERT_TRUE(r.tolerance_met) << "max residual " << r.max_residual;
    for (const auto& c : cs) {
      ASSERT_NEAR(r.per_frame[static_cast<std::size_t>(c.frame)], c.d, kFitTolerance);
    }
    ExpectExactZerosOutside(cs, r);
    EXPECT_LE(MaxSecondDifference(r.per_frame), 50.0 * dmax / (g * g));
    // Never a wild overshoot: the largest displacement stays within 2x the largest asked for.
    EXPECT_LE(MaxAbs(r.per_frame), 2.0 * dmax);
  }
}

}  // namespace
}  // namespace mwarp::warp
