// Multilevel B-spline approximation in 1D (Lee, Wolberg & Shin; the paper's eq. 19).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "core/error.h"
#include "warp/warp.h"

namespace mwarp::warp {
namespace {

// Lattices beyond 2^24 intervals (128 MiB of controls) are not built: the level cap binds first.
constexpr std::int64_t kMaxIntervals = std::int64_t{1} << 24;

// Uniform cubic B-spline basis B_0..B_3 at s in [0, 1].
inline void Basis(double s, double w[4]) {
  const double s2 = s * s;
  const double s3 = s2 * s;
  const double r = 1.0 - s;
  w[0] = r * r * r / 6.0;
  w[1] = (3.0 * s3 - 6.0 * s2 + 4.0) / 6.0;
  w[2] = (-3.0 * s3 + 3.0 * s2 + 3.0 * s + 1.0) / 6.0;
  w[3] = s3 / 6.0;
}

// Knot index i = floor(u) and fraction s = u - i of lattice coordinate u in [0, n]; u = n maps to
// i = n, s = 0 (the extra zero control b_{n+2} keeps it in bounds).
inline void Locate(double u, int n, int* i, double* s) {
  u = std::clamp(u, 0.0, static_cast<double>(n));
  double fl = std::floor(u);
  *i = static_cast<int>(fl);
  *s = u - fl;
}

// Fit's preconditions (asserted): a finite domain lo <= hi, a tolerance > 0, a level cap in
// [1, 40], an automatic or finite positive coarsest spacing, and finite points inside the domain.
void CheckFitArguments(double lo, double hi, std::span<const DisplacementPoint> points,
                       const FitOptions& options) {
  MWARP_ASSERT(std::isfinite(lo) && std::isfinite(hi) && lo <= hi, "domain must be finite, lo<=hi");
  MWARP_ASSERT(options.tolerance > 0.0, "tolerance must be > 0");
  MWARP_ASSERT(options.max_levels >= 1 && options.max_levels <= 40, "max_levels in [1, 40]");
  MWARP_ASSERT(options.coarsest_spacing == 0.0 ||
                   (std::isfinite(options.coarsest_spacing) && options.coarsest_spacing > 0.0),
               "coarsest_spacing must be 0 (automatic) or finite and > 0");
  for (const DisplacementPoint& p : points) {
    MWARP_ASSERT(std::isfinite(p.t) && std::isfinite(p.d), "point must be finite");
    MWARP_ASSERT(p.t >= lo && p.t <= hi, "point outside the domain");
  }
}

// The points sorted by t, exact duplicates merged into their mean: their t in `t`, their d in
// `residual` (what the levels are still to fit). Returns how many points were merged away.
int MergedPoints(std::span<const DisplacementPoint> points, std::vector<double>* t,
                 std::vector<double>* residual) {
  std::vector<DisplacementPoint> pts(points.begin(), points.end());
  std::stable_sort(
      pts.begin(), pts.end(),
      [](const DisplacementPoint& a, const DisplacementPoint& b) { return a.t < b.t; });
  t->reserve(pts.size());
  residual->reserve(pts.size());
  int merged = 0;
  for (std::size_t a = 0; a < pts.size();) {
    std::size_t b = a;
    double sum = 0.0;
    while (b < pts.size() && pts[b].t == pts[a].t) sum += pts[b++].d;
    merged += static_cast<int>(b - a) - 1;
    t->push_back(pts[a].t);
    residual->push_back(sum / static_cast<double>(b - a));
    a = b;
  }
  return merged;
}

double MaxAbs(const std::vector<double>& residual) {
  double m = 0.0;
  for (double r : residual) m = std::max(m, std::abs(r));
  return m;
}

// The coarsest lattice's interval count n_0 = ceil(L / s_0), at least 1. (1 - 1e-12): L / (L / 5)
// may round to 5 + ulp, which must not become 6 intervals.
int CoarsestIntervals(double length, double s0) {
  return std::max(1, static_cast<int>(std::ceil(length / s0 * (1.0 - 1e-12))));
}

// Whether every t is a whole frame (then the fine levels are frame-local, warp.h).
bool AllIntegers(const std::vector<double>& t) {
  bool all_integer = true;
  for (double x : t) all_integer = all_integer && x == std::floor(x);
  return all_integer;
}

// One level's controls (eq. 19) on the lattice of `intervals` intervals of `spacing` from
// `origin`: each point proposes phi_a = w_a d / sum_b w_b^2 to the four controls around it; each
// control takes the w_a^2-weighted mean of the proposals it received (0 without any). `delta` and
// `omega` are scratch.
std::vector<double> LevelControls(const std::vector<double>& t, const std::vector<double>& residual,
                                  double origin, double spacing, int intervals,
                                  std::vector<double>* delta, std::vector<double>* omega) {
  const std::size_t nc = static_cast<std::size_t>(intervals) + 4;
  delta->assign(nc, 0.0);
  omega->assign(nc, 0.0);
  for (std::size_t p = 0; p < t.size(); ++p) {
    int i = 0;
    double s = 0.0;
    Locate((t[p] - origin) / spacing, intervals, &i, &s);
    double w[4];
    Basis(s, w);
    const double sw2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + w[3] * w[3];
    for (int k = 0; k < 4; ++k) {
      const double w2 = w[k] * w[k];
      const double phi = w[k] * residual[p] / sw2;
      (*delta)[static_cast<std::size_t>(i + k)] += w2 * phi;
      (*omega)[static_cast<std::size_t>(i + k)] += w2;
    }
  }
  std::vector<double> controls(nc, 0.0);
  for (std::size_t j = 0; j + 1 < nc; ++j) {
    if ((*omega)[j] > 0.0) controls[j] = (*delta)[j] / (*omega)[j];
  }
  return controls;
}

// What a level leaves for the finer ones: its value (`value_at(t)`) subtracted from each point's
// residual; a frame-local level lists its non-zero values at the points (EvaluateFrames adds them
// there).
template <class ValueAt>
void SubtractLevel(const std::vector<double>& t, ValueAt value_at, bool frame_local,
                   std::vector<double>* residual, std::vector<std::int64_t>* local_frames,
                   std::vector<double>* local_values) {
  for (std::size_t p = 0; p < t.size(); ++p) {
    const double v = value_at(t[p]);
    (*residual)[p] -= v;
    if (frame_local && v != 0.0) {
      local_frames->push_back(static_cast<std::int64_t>(t[p]));
      local_values->push_back(v);
    }
  }
}

}  // namespace

double CoarsestSpacing(double domain_length) { return std::max(domain_length / 5.0, 0.25); }

double MultilevelBSpline::EvaluateLevel(const Level& level, double origin, double t) {
  int i = 0;
  double s = 0.0;
  Locate((t - origin) / level.spacing, level.intervals, &i, &s);
  double w[4];
  Basis(s, w);
  const double* b = level.controls.data() + i;
  return w[0] * b[0] + w[1] * b[1] + w[2] * b[2] + w[3] * b[3];
}

MultilevelBSpline MultilevelBSpline::Fit(double lo, double hi,
                                         std::span<const DisplacementPoint> points,
                                         const FitOptions& options) {
  CheckFitArguments(lo, hi, points, options);
  MultilevelBSpline curve;
  curve.lo_ = lo;
  curve.hi_ = hi;
  std::vector<double> t;
  std::vector<double> residual;
  const int merged = MergedPoints(points, &t, &residual);

  FitStats& st = curve.stats_;
  st.points = static_cast<int>(t.size());
  st.merged_duplicates = merged;
  const double length = hi - lo;
  const double s0 =
      options.coarsest_spacing > 0.0 ? options.coarsest_spacing : CoarsestSpacing(length);
  st.coarsest_spacing = s0;
  if (t.empty()) return curve;

  // The tolerance is relative to the largest displacement (at least 1).
  double scale = 1.0;
  for (double r : residual) scale = std::max(scale, std::abs(r));
  const double tol = options.tolerance * scale;
  st.max_residual = MaxAbs(residual);
  st.residual_before_subframe = st.max_residual;
  // The lattice spans n_0 * s_0 >= hi - lo frames, centred on [lo, hi], so that data symmetric
  // about the domain's centre gives a symmetric curve.
  const int n0 = CoarsestIntervals(length, s0);
  const double extra = static_cast<double>(n0) * s0 - length;
  curve.origin_ = lo - extra / 2.0;
  const bool all_integer = AllIntegers(t);

  std::vector<double> delta;
  std::vector<double> omega;
  double spacing = s0;
  while (st.max_residual > tol && st.levels < options.max_levels &&
         (static_cast<std::int64_t>(n0) << st.levels) <= kMaxIntervals) {
    Level level;
    level.spacing = spacing;
    level.intervals = n0 << st.levels;
    level.controls =
        LevelControls(t, residual, curve.origin_, spacing, level.intervals, &delta, &omega);
    level.frame_local = all_integer && spacing <= 0.25;
    SubtractLevel(
        t, [&](double x) { return EvaluateLevel(level, curve.origin_, x); }, level.frame_local,
        &residual, &level.local_frames, &level.local_values);
    const bool frame_local = level.frame_local;
    curve.levels_.push_back(std::move(level));
    ++st.levels;
    st.max_residual = MaxAbs(residual);
    if (!frame_local) st.residual_before_subframe = st.max_residual;
    spacing *= 0.5;
  }
  st.tolerance_met = st.max_residual <= tol;

  // Merge the levels that are not frame-local into one lattice at the finest of their spacings
  // (uniform cubic B-spline subdivision represents a coarse level exactly on the finer lattice), so
  // that evaluating b costs one basis per frame instead of one per level and frame.
  std::size_t merged_levels = 0;
  for (Level& level : curve.levels_) {
    if (level.frame_local) break;
    if (merged_levels == 0) {
      curve.combined_ = std::move(level);
    } else {
      Refine(&curve.combined_);
      MWARP_ASSERT(curve.combined_.intervals == level.intervals, "refined lattice mismatch");
      for (std::size_t j = 0; j < level.controls.size(); ++j) {
        curve.combined_.controls[j] += level.controls[j];
      }
    }
    ++merged_levels;
  }
  curve.levels_.erase(curve.levels_.begin(),
                      curve.levels_.begin() + static_cast<std::ptrdiff_t>(merged_levels));
  return curve;
}

void MultilevelBSpline::Refine(Level* level) {
  // controls[j + 1] = b_j for j = -1 .. n + 1, controls[n + 3] = 0. Halving the spacing:
  // c_{2j} = (b_{j-1} + 6 b_j + b_{j+1}) / 8 at knot j, c_{2j+1} = (b_j + b_{j+1}) / 2 between.
  const int n = level->intervals;
  const std::vector<double>& b = level->controls;
  std::vector<double> c(static_cast<std::size_t>(2 * n + 4), 0.0);
  for (int j = -1; j <= n; ++j) {
    const auto jj = static_cast<std::size_t>(j + 1);  // index of b_j
    if (j >= 0)
      c[static_cast<std::size_t>(2 * j + 1)] = (b[jj - 1] + 6.0 * b[jj] + b[jj + 1]) / 8.0;
    c[static_cast<std::size_t>(2 * j + 2)] = (b[jj] + b[jj + 1]) / 2.0;
  }
  level->controls = std::move(c);
  level->intervals = 2 * n;
  level->spacing *= 0.5;
}

double MultilevelBSpline::Evaluate(double t) const {
  double sum = combined_.controls.empty() ? 0.0 : EvaluateLevel(combined_, origin_, t);
  for (const Level& level : levels_) sum += EvaluateLevel(level, origin_, t);
  return sum;
}

void MultilevelBSpline::EvaluateFrames(std::int64_t first_frame, std::span<double> out) const {
  std::fill(out.begin(), out.end(), 0.0);
  const std::int64_t count = static_cast<std::int64_t>(out.size());
  if (!combined_.controls.empty()) {
    const double inv = 1.0 / combined_.spacing;
    const double* b = combined_.controls.data();
    const int n = combined_.intervals;
    for (std::int64_t f = 0; f < count; ++f) {
      const double u = (static_cast<double>(first_frame + f) - origin_) * inv;
      int i = 0;
      double s = 0.0;
      Locate(u, n, &i, &s);
      double w[4];
      Basis(s, w);
      const double* c = b + i;
      out[static_cast<std::size_t>(f)] = w[0] * c[0] + w[1] * c[1] + w[2] * c[2] + w[3] * c[3];
    }
  }
  for (const Level& level : levels_) {
    for (std::size_t p = 0; p < level.local_frames.size(); ++p) {
      const std::int64_t f = level.local_frames[p] - first_frame;
      if (f >= 0 && f < count) out[static_cast<std::size_t>(f)] += level.local_values[p];
    }
  }
}

}  // namespace mwarp::warp
