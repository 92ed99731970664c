// Internal to src/plot: SVG text helpers (escaping, fixed-decimal numbers, nice axis ticks,
// polyline simplification, a chart frame with axes). Pixel coordinates: x right, y down, in CSS px.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace mwarp::plot::svg {

// Text for HTML/SVG content and attribute values: & < > " ' escaped; bytes that are not UTF-8
// become U+FFFD.
std::string Escape(std::string_view s);
// A number with one decimal ("12.3", "-0.5"; never "-0.0"): pixel coordinates.
std::string Px(double v);
// A number for people: at most `digits` significant digits, no trailing zeros ("0.25", "1200",
// "1.5e-07").
std::string Num(double v, int digits = 4);

struct Point {
  double x = 0, y = 0;
};
// The points of `points` that a Ramer-Douglas-Peucker simplification with tolerance `epsilon`
// keeps (first and last always), in order; deterministic.
std::vector<Point> Simplify(const std::vector<Point>& points, double epsilon);
// "x,y x,y ..." of the simplified points (epsilon 0.3 px; the whole-clip trajectories of a long
// clip, behind their <details>, 1 px).
std::string PolylinePoints(const std::vector<Point>& points, double epsilon = 0.3);

// Axis ticks: values lo <= t <= hi at a step of 1, 2 or 5 x 10^n giving about `count` ticks.
std::vector<double> Ticks(double lo, double hi, int count);

// A chart: a plot area inside an SVG of width x height px, mapping data (x, y) to pixels.
struct Chart {
  double width = 560, height = 180;
  double left = 56, right = 12, top = 22, bottom = 34;  // margins around the plot area
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;                // data range shown
  double seconds_per_x = 0;  // > 0: x is frames, tick labels give the time too ("720 (6 s)")
  std::string attrs;         // more attributes of the <svg> (" data-cursor=..."), written by Open
  double X(double x) const;  // data -> pixel
  double Y(double y) const;
  double plot_left() const { return left; }
  double plot_right() const { return width - right; }
  double plot_top() const { return top; }
  double plot_bottom() const { return height - bottom; }
  // "<svg class=... viewBox=... width=... height=... role=img aria-label=...>" plus <title>.
  std::string Open(std::string_view css_class, std::string_view title) const;
  // Both axes with ticks, grid lines and labels ("frame", "deg" ...), and the title on top.
  // Without `x_tick_labels` the frame axis has grid lines only (a chart stacked above another).
  std::string Axes(std::string_view x_label, std::string_view y_label, std::string_view title,
                   bool x_tick_labels = true) const;
  // Widens the y range by `margin` of its size (at least `min_span` in all), so flat lines show.
  void PadY(double margin, double min_span);
};

}  // namespace mwarp::plot::svg
