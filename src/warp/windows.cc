// Motion-warping windows: per-channel constraints (frame, displacement, radius) -> per-frame b(t).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "core/error.h"
#include "warp/warp.h"

namespace mwarp::warp {

namespace {

// A constraint's window [first, last], clipped to the clip, and its place in the input.
struct Window {
  std::int64_t first;
  std::int64_t last;
  std::size_t index;  // into constraints
};

// Every constraint's window (checked: frame in the clip, radius >= 0, d finite), sorted by first
// frame, then input order.
std::vector<Window> SortedWindows(std::span<const WindowedPoint> constraints,
                                  std::int64_t frame_count) {
  std::vector<Window> windows;
  windows.reserve(constraints.size());
  for (std::size_t c = 0; c < constraints.size(); ++c) {
    const WindowedPoint& w = constraints[c];
    MWARP_ASSERT(w.frame >= 0 && w.frame < frame_count, "constraint frame outside the clip");
    MWARP_ASSERT(w.radius >= 0, "radius must be >= 0");
    MWARP_ASSERT(std::isfinite(w.d), "displacement must be finite");
    // Clip before adding so that huge radii cannot overflow.
    const std::int64_t first = w.frame - std::min(w.radius, w.frame);
    const std::int64_t last = w.frame + std::min(w.radius, frame_count - 1 - w.frame);
    windows.push_back({first, last, c});
  }
  std::sort(windows.begin(), windows.end(), [](const Window& a, const Window& b) {
    return a.first != b.first ? a.first < b.first : a.index < b.index;
  });
  return windows;
}

// One run of windows [group.first, group.last] with the run's points in `points`: b(t) there
// into `per_frame`. A one-frame run with one constraint is set exactly, nothing to fit; else one
// multilevel B-spline through the points and zero anchors at the two frames past each end, where
// they exist, so that the change fades to nothing at the run's edges.
void FitRun(std::int64_t frame_count, const FitOptions& options,
            std::vector<DisplacementPoint>* points, WindowGroup* group,
            std::vector<double>* per_frame) {
  const std::int64_t first = group->first;
  const std::int64_t last = group->last;
  if (first == last && group->constraints == 1) {
    (*per_frame)[static_cast<std::size_t>(first)] = (*points)[0].d;
    group->stats.points = 1;
    group->stats.coarsest_spacing = 0.0;
    return;
  }
  std::int64_t lo = first;
  std::int64_t hi = last;
  for (std::int64_t f = first - 2; f < first; ++f) {
    if (f >= 0) {
      points->push_back({static_cast<double>(f), 0.0});
      lo = std::min(lo, f);
    }
  }
  for (std::int64_t f = last + 1; f <= last + 2; ++f) {
    if (f < frame_count) {
      points->push_back({static_cast<double>(f), 0.0});
      hi = std::max(hi, f);
    }
  }
  const MultilevelBSpline curve =
      MultilevelBSpline::Fit(static_cast<double>(lo), static_cast<double>(hi), *points, options);
  group->stats = curve.stats();
  curve.EvaluateFrames(first, std::span<double>(per_frame->data() + first,
                                                static_cast<std::size_t>(last - first + 1)));
}

}  // namespace

ChannelDisplacement FitChannelDisplacement(std::span<const WindowedPoint> constraints,
                                           std::int64_t frame_count, const FitOptions& options) {
  MWARP_ASSERT(frame_count >= 1, "frame_count must be >= 1");
  ChannelDisplacement out;
  out.per_frame.assign(static_cast<std::size_t>(frame_count), 0.0);
  if (constraints.empty()) return out;
  const std::vector<Window> windows = SortedWindows(constraints, frame_count);

  std::vector<DisplacementPoint> points;
  for (std::size_t a = 0; a < windows.size();) {
    // Maximal run: windows that overlap or touch (next first <= run last + 1).
    std::int64_t last = windows[a].last;
    std::size_t b = a + 1;
    while (b < windows.size() && windows[b].first <= last + 1) {
      last = std::max(last, windows[b].last);
      ++b;
    }
    WindowGroup group;
    group.first = windows[a].first;
    group.last = last;
    group.constraints = static_cast<int>(b - a);
    points.clear();
    for (std::size_t w = a; w < b; ++w) {
      const WindowedPoint& c = constraints[windows[w].index];
      points.push_back({static_cast<double>(c.frame), c.d});
    }
    FitRun(frame_count, options, &points, &group, &out.per_frame);
    out.max_residual = std::max(out.max_residual, group.stats.max_residual);
    out.tolerance_met = out.tolerance_met && group.stats.tolerance_met;
    out.max_levels = std::max(out.max_levels, group.stats.levels);
    out.groups.push_back(group);
    a = b;
  }
  return out;
}

}  // namespace mwarp::warp
