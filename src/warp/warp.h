// mwarp warp: multilevel B-spline displacement curves (the paper's section 5, eq. 19; Lee, Wolberg
// and Shin's multilevel B-spline approximation, MBA, in one dimension) and the per-channel
// windowing of motion warping (sections 6-7). Pure math: no I/O, no logging.
//
// Conventions:
// - t is a frame index as a double (0-based frames of the clip; t = 12.0 is frame 12). The editor
//   only uses integer t; non-integer t is allowed by the general fit.
// - Displacements d are in whatever unit the caller's channel uses (degrees or radians for
//   rotation channels, file length units for position channels). Nothing here converts units; the
//   output has the unit of the input.
// - b(t) is the sum of levels f_0 + f_1 + ... + f_h. Level l is a uniform cubic B-spline with
//   control spacing s_l = s_0 / 2^l frames on one lattice of n_l = n_0 2^l intervals centred on
//   the fitting domain [lo, hi], control points b_{-1} .. b_{n_l + 1} (eq. 19's index range); it
//   fits, with eq. 19, what the levels above it left at the data points.
// - Exactness: a fit "meets" the points when every |d_i - b(t_i)| <= tolerance * max(1, max|d_i|)
//   (absolute for displacements up to 1 unit, relative beyond, so that the rounding of large
//   displacements cannot make the tolerance unreachable).
//
// Why fits at integer frames are always exact: once s_l <= 1/4, two data points at distinct integer
// frames are at least 4 lattice units apart, so no control point is in two points' neighbourhoods,
// and eq. 19 then reproduces each residual exactly (b = w d / |w|^2, so sum w b = d); and the
// support of such a level around a point, less than (t_i - 1, t_i + 1), holds no other integer
// frame. These "frame-local" levels change the constrained frames only: they are the documented
// final exact correction, and FitStats::residual_before_subframe says how much they corrected (for
// a single window of radius k >= 10 at most 5e-5 of d; up to ~1e-2 of d for k < 10; larger only
// where constraints on adjacent frames ask for different values, i.e. where the data itself has a
// kink). So at most ceil(log2(4 s_0)) + 1 levels are needed.
//
// Evaluation: after fitting, the levels that are not frame-local are summed into one lattice at
// the finest of their spacings (exact B-spline subdivision), so evaluating every frame of a window
// costs one cubic basis per frame plus one addition per constrained frame and frame-local level.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace mwarp::warp {

// One scattered data point of a displacement curve.
struct DisplacementPoint {
  // Frame index (0-based), as a double. No default.
  double t = 0.0;
  // Displacement at t, in the channel's unit. No default.
  double d = 0.0;
};

struct FitOptions {
  // A point is met when |d_i - b(t_i)| <= tolerance * max(1, max_i |d_i|). Must be > 0.
  double tolerance = 1e-9;
  // At most this many levels (level 0 included), 1 .. 40. Integer-frame fits need at most
  // ceil(log2(4 s_0)) + 1 levels (above): 13 for a 4,500-frame domain with the automatic spacing,
  // so the default binds only for domains over 5 10^6 frames or for points closer than one frame.
  // Levels of more than 2^24 intervals are never built (the cap binds first).
  int max_levels = 24;
  // Coarsest control spacing s_0 in frames, > 0. 0 = automatic: CoarsestSpacing(hi - lo).
  double coarsest_spacing = 0.0;
};

// How a fit went.
struct FitStats {
  // Levels used (level 0 included), >= 1 when there is at least one point, 0 for no points.
  int levels = 0;
  // Coarsest control spacing s_0 used, frames.
  double coarsest_spacing = 0.0;
  // max_i |d_i - b(t_i)| after the last level, channel units.
  double max_residual = 0.0;
  // max_i |d_i - b(t_i)| after the last level that is not frame-local, i.e. before the levels that
  // only touch the constrained frames themselves (channel units; see the top of this file). Equal
  // to max_residual when no frame-local level was needed.
  double residual_before_subframe = 0.0;
  // max_residual <= tolerance * max(1, max|d_i|).
  bool tolerance_met = true;
  // Number of data points fitted (after merging same-t duplicates, see MultilevelBSpline::Fit).
  int points = 0;
  // Number of input points that shared a frame with an earlier one and were merged into it.
  int merged_duplicates = 0;
};

// Automatic coarsest spacing: max(domain_length / 5, 1/4) frames, i.e. five intervals over the
// fitting domain. For one constraint of radius k (domain 2k + 4 frames: window plus anchors) the
// constrained frame then sits mid-interval and level 0 is one broad, symmetric bump across the
// window; the finished curve's largest second difference is 4.6 .. 6.6 |d| / k^2 for k = 10 .. 500
// (a cos^2 bump has 4.9), whereas four intervals put the frame on a knot and give up to 55 |d| /
// k^2 (sharp corrections near the window's edges), and powers of two jump between the two
// behaviours.
double CoarsestSpacing(double domain_length);

// A fitted multilevel B-spline b(t) over the domain [lo, hi].
class MultilevelBSpline {
 public:
  MultilevelBSpline() = default;

  // Fits b(t) to `points` over [lo, hi] (lo <= hi; every t_i in [lo, hi]; all values finite;
  // asserted). Levels are added until the points are met (FitOptions::tolerance) or
  // FitOptions::max_levels is reached; stats() says which. Points at the same t (exactly equal
  // doubles) are merged into one whose d is their mean, since no function can pass through two
  // values at one t. No points gives b = 0.
  static MultilevelBSpline Fit(double lo, double hi, std::span<const DisplacementPoint> points,
                               const FitOptions& options = {});

  // b(t). t outside the lattice's domain is clamped to it (the caller decides what happens
  // outside).
  double Evaluate(double t) const;

  // out[i] = b(first_frame + i) for i in [0, out.size()): one basis evaluation per frame, plus one
  // addition per data point and frame-local level (see the top of this file).
  void EvaluateFrames(std::int64_t first_frame, std::span<double> out) const;

  const FitStats& stats() const { return stats_; }
  double lo() const { return lo_; }
  double hi() const { return hi_; }

 private:
  struct Level {
    double spacing = 1.0;  // s_l, frames
    int intervals = 0;     // n_l; controls[j + 1] = b_j for j = -1 .. n_l + 1, plus a trailing 0
                           // that keeps the evaluation at the right end in bounds
    std::vector<double> controls;
    // True for levels with s_l <= 1/4 fitted to integer frames only: at integer frames they are
    // non-zero at the data points alone, listed here with their value.
    bool frame_local = false;
    std::vector<std::int64_t> local_frames;
    std::vector<double> local_values;
  };
  static double EvaluateLevel(const Level& level, double origin, double t);
  // Re-expresses a level on the lattice of half its spacing (exact B-spline subdivision).
  static void Refine(Level* level);

  double lo_ = 0.0;
  double hi_ = 0.0;
  double origin_ = 0.0;  // lattice origin, frames: knot 0 of every level
  // The sum of all levels that are not frame-local, refined to the finest of their spacings.
  Level combined_;
  // The frame-local levels, in order.
  std::vector<Level> levels_;
  FitStats stats_;
};

// A displacement asked for at one frame of one channel, with its influence radius.
struct WindowedPoint {
  // Constrained frame m, 0-based, in [0, frame_count). No default.
  std::int64_t frame = 0;
  // new - original at frame m, in the channel's unit (angles already unwrapped). Finite.
  double d = 0.0;
  // Influence radius k >= 0: frames m-k .. m+k may change, no other. k = 0 changes frame m alone.
  std::int64_t radius = 0;
};

// One fitted group: a maximal run of consecutive frames covered by the windows.
struct WindowGroup {
  // First and last frame of the run (inclusive), clipped to the clip.
  std::int64_t first = 0;
  std::int64_t last = 0;
  // Number of constraints in the run (before merging same-frame duplicates).
  int constraints = 0;
  FitStats stats;
};

struct ChannelDisplacement {
  // One value per frame of the clip, channel units. Exactly 0.0 (positive zero) on every frame
  // outside all windows; b(t) of the run's fit inside.
  std::vector<double> per_frame;
  // One entry per run, in frame order.
  std::vector<WindowGroup> groups;
  // Worst over the groups: max residual (channel units) and whether every group met its tolerance.
  double max_residual = 0.0;
  bool tolerance_met = true;
  // Most levels any group used.
  int max_levels = 0;
};

// Motion warping for one channel of a clip with `frame_count` frames.
//
// Windows: constraint c changes frames W_c = [m_c - k_c, m_c + k_c] clipped to [0, frame_count).
// The union of the W_c splits into maximal runs of consecutive frames; each run is fitted on its
// own with all constraints whose windows lie in it (so overlapping or touching windows are fitted
// together and every constraint is met), plus zero-displacement anchor points at the two frames
// just past each end of the run (first-2, first-1, last+1, last+2) where those frames exist in the
// clip. The two zeros make b and its first difference vanish where the run meets unchanged frames,
// so the edited channel is continuous in value and slope there. The anchors lie outside the window
// (not on its edge frames m-k, m+k) so that all 2k + 1 frames of a window may change: k = 1 really
// moves three frames. Every frame of the run may change,
// frames outside all runs are set to exactly 0 without evaluating anything. A run that reaches the
// clip's first or last frame has no anchors on that side (there is nothing to fade into). A run of
// one frame with one constraint (k = 0, or clipped) is set to exactly d, not fitted. The fitting
// domain of a run is [anchor or run start, anchor or run end], and its coarsest spacing is
// CoarsestSpacing(domain length) unless options.coarsest_spacing says otherwise.
//
// Preconditions (asserted; the caller validated the user's constraints): frame_count >= 1, every
// frame in [0, frame_count), radius >= 0, d finite.
ChannelDisplacement FitChannelDisplacement(std::span<const WindowedPoint> constraints,
                                           std::int64_t frame_count,
                                           const FitOptions& options = {});

}  // namespace mwarp::warp
