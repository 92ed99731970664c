// Helpers shared by the warp tests: tolerances with their reasons, seeded RNG, independent
// B-spline.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace mwarp::warp::testing {

// Exactness the fit promises: FitOptions::tolerance (default 1e-9) times max(1, max|d|).
inline constexpr double kFitTolerance = 1e-9;
// Two evaluations of the same curve by different but equivalent arithmetic (multiplying by 1/s
// instead of dividing by s, a different summation order): a few ulps per level, ~13 levels at most.
inline constexpr double kSameCurve = 1e-13;

inline double MaxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// b[f] for a signed frame number f >= 0.
inline double At(const std::vector<double>& b, std::int64_t f) {
  return b[static_cast<std::size_t>(f)];
}

// Largest |b[f-1] - 2 b[f] + b[f+1]| over the buffer.
inline double MaxSecondDifference(const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t f = 1; f + 1 < b.size(); ++f) {
    m = std::max(m, std::abs(b[f - 1] - 2.0 * b[f] + b[f + 1]));
  }
  return m;
}

// The centred uniform cubic B-spline with unit knot spacing, support (-2, 2), written from its
// textbook piecewise form (independent of the library's B_0..B_3).
inline double CentredCubicBSpline(double x) {
  const double a = std::abs(x);
  if (a >= 2.0) return 0.0;
  if (a >= 1.0) return (2.0 - a) * (2.0 - a) * (2.0 - a) / 6.0;
  return 2.0 / 3.0 - a * a + a * a * a / 2.0;
}

}  // namespace mwarp::warp::testing
