// The edit's page (plot.h): FK of both clips, then the five sections as HTML and inline SVG.
#include "plot/plot.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "figure/anatomy.h"
#include "plot/player.h"
#include "plot/svg.h"

namespace mwarp::plot {

namespace {

using svg::Chart;
using svg::Escape;
using svg::Num;
using svg::Point;
using svg::Px;

constexpr std::string_view kStyle = R"(<style>
body{font:13px/1.45 "DejaVu Sans",Verdana,sans-serif;color:#111;background:#fff;margin:16px auto;max-width:1200px;padding:0 14px}
h1{font-size:20px;margin:0 0 6px}h2{font-size:16px;border-bottom:1px solid #888;margin:26px 0 8px;padding-bottom:2px}
h3{font-size:13px;margin:12px 0 4px}p{margin:4px 0}.note{color:#444;font-size:12px}
table{border-collapse:collapse;font-size:12px;margin:6px 0}td,th{border:1px solid #bbb;padding:2px 6px;text-align:left;vertical-align:top}
th{background:#eee}td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
tr.unmet td{font-weight:bold}td.w{font-size:11px;max-width:420px}
.figs{display:flex;flex-wrap:wrap;gap:10px 14px;align-items:flex-start}
figure{margin:0;break-inside:avoid;page-break-inside:avoid}figcaption{font-size:12px;font-weight:bold;margin:2px 0}
.pose-card{border:1px solid #ccc;padding:4px 6px}.pose-card .figs{gap:4px}
svg{max-width:100%;height:auto;background:#fff;overflow:visible}
svg text{font-size:10px;fill:#222}svg .title{font-weight:bold;font-size:11px}svg .label{fill:#444}
.frame{fill:none;stroke:#666;stroke-width:.8}.grid{stroke:#e2e2e2;stroke-width:.6}
.orig{fill:none;stroke:#8f8f8f;stroke-width:1.7;stroke-dasharray:5 3;stroke-linejoin:round}
.edit{fill:none;stroke:#0b2e6b;stroke-width:1.5;stroke-linejoin:round}
.window{fill:#000;fill-opacity:.07}.winpath{fill:none;stroke:#000;stroke-opacity:.13;stroke-width:10;stroke-linecap:round;stroke-linejoin:round}
.key{fill:none;stroke:#333;stroke-width:.9;stroke-dasharray:1.5 2}.keylabel{font-size:9px;fill:#333}
line.limit{stroke:#a50f15;stroke-width:1.3;stroke-dasharray:8 3 2 3;fill:none}
.target{stroke:#d95f02;stroke-width:2;fill:none}.mark-orig{fill:#fff;stroke:#666;stroke-width:1.3}.mark-edit{fill:#0b2e6b;stroke:#fff;stroke-width:.6}
.stick-figure.original path{fill:none;stroke:#b4b4b4;stroke-width:2.6;stroke-linecap:round;stroke-linejoin:round}
.stick-figure.edited path{fill:none;stroke:#0b2e6b;stroke-width:1.3;stroke-linecap:round;stroke-linejoin:round}
.ground{stroke:#999;stroke-width:.8}.zero{stroke:#777;stroke-width:.8}
@media print{body{max-width:none;margin:0;padding:0;font-size:11px}h2{break-after:avoid;page-break-after:avoid}a{color:inherit;text-decoration:none}}
</style>
)";

// ---- Geometry of the views ----

// Name of a signed world axis: "+X", "-Z".
std::string AxisName(const Vec3& a) {
  int i = 0;
  a.cwiseAbs().maxCoeff(&i);
  return std::string(a[i] < 0 ? "-" : "+") + "XYZ"[i];
}

// A signed world axis (unit) nearest to v.
Vec3 NearestAxis(const Vec3& v) {
  int i = 0;
  v.cwiseAbs().maxCoeff(&i);
  Vec3 a = Vec3::Zero();
  a[i] = v[i] < 0 ? -1.0 : 1.0;
  return a;
}

// h1 of the views (plot.h): the horizontal world axis (+X, +Y or +Z, not along `up`) along which
// `path` extends furthest; the first such axis when it has no extent.
Vec3 TravelAxis(const std::vector<Vec3>& path, const Vec3& up) {
  Vec3 extent = Vec3::Zero();
  if (!path.empty()) {
    Vec3 lo = path.front(), hi = lo;
    for (const Vec3& p : path) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    extent = hi - lo;
  }
  for (int i = 0; i < 3; ++i) {
    if (std::abs(up[i]) > 0.5) extent[i] = -1.0;
  }
  int axis = 0;
  extent.maxCoeff(&axis);
  Vec3 h1 = Vec3::Zero();
  h1[axis] = 1.0;
  return h1;
}

// A 2-D view: screen right = `right`, screen up = `up` (both unit, world frame).
struct View {
  Vec3 right, up;
  std::string right_name, up_name;
  Point Of(const Vec3& p) const { return {p.dot(right), p.dot(up)}; }
};

// Bounds of 2-D data points.
struct Box {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  void Add(const Point& p) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  bool empty() const { return !(x1 >= x0); }
};

// Sets `c`'s data ranges to show `b` at one scale on both axes (equal aspect), centred, with a
// 6 % margin; the plot area's height is chosen within [min_h, max_h] for the box's shape.
void FitEqual(const Box& b, double min_h, double max_h, Chart* c) {
  const double pw = c->plot_right() - c->plot_left();
  double rx = std::max(b.x1 - b.x0, 1e-9), ry = std::max(b.y1 - b.y0, 1e-9);
  rx *= 1.12;
  ry *= 1.12;
  const double ph = std::clamp(pw * ry / rx, min_h, max_h);
  c->height = ph + c->top + c->bottom;
  const double scale = std::min(pw / rx, ph / ry);
  const double cx = 0.5 * (b.x0 + b.x1), cy = 0.5 * (b.y0 + b.y1);
  c->x0 = cx - 0.5 * pw / scale;
  c->x1 = cx + 0.5 * pw / scale;
  c->y0 = cy - 0.5 * ph / scale;
  c->y1 = cy + 0.5 * ph / scale;
}

double AngleDeg(const Mat3& a, const Mat3& b) {
  const double c = std::clamp(0.5 * ((a.transpose() * b).trace() - 1.0), -1.0, 1.0);
  return std::acos(c) * kRadToDeg;
}

// ---- The motion, measured once ----

struct LimitDef {
  std::string name;                                      // "right elbow (interior angle)"
  std::string unit;                                      // "deg" or "share of the limit"
  double lo = std::numeric_limits<double>::quiet_NaN();  // limits, NaN = none on that side
  double hi = std::numeric_limits<double>::quiet_NaN();
  std::function<std::optional<double>(const figure::LimitAngles&)> get;
};

std::vector<LimitDef> LimitDefs(const figure::JointLimits& l) {
  constexpr double d = kRadToDeg;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<LimitDef> out;
  using A = figure::LimitAngles;
  out.push_back({"spine swing", "share of the limit ellipse", nan, 1.0,
                 [&l](const A& a) -> std::optional<double> {
                   if (!a.spine.present) return std::nullopt;
                   return figure::SpineSwingRatio(l, a.spine.flexion, a.spine.lateral);
                 }});
  out.push_back({"spine twist", "deg", -l.spine_twist_max * d, l.spine_twist_max * d,
                 [](const A& a) -> std::optional<double> {
                   if (!a.spine.present) return std::nullopt;
                   return a.spine.twist * kRadToDeg;
                 }});
  const auto head = [&](std::string name, double lo, double hi, double figure::HeadAngles::*m) {
    out.push_back({std::move(name), "deg", lo, hi, [m](const A& a) -> std::optional<double> {
                     if (!a.head.present) return std::nullopt;
                     return a.head.*m * kRadToDeg;
                   }});
  };
  head("neck bend", nan, l.neck_bend_max * d, &figure::HeadAngles::neck_bend);
  head("head swing", nan, l.head_swing_max * d, &figure::HeadAngles::head_swing);
  head("head twist", l.head_twist_min * d, l.head_twist_max * d, &figure::HeadAngles::head_twist);
  for (int s = 0; s < 2; ++s) {
    const std::string side = s == 0 ? "left " : "right ";
    const auto arm = [&](std::string name, double lo, double hi, double figure::ArmAngles::*m) {
      out.push_back({side + name, "deg", lo, hi, [m, s](const A& a) -> std::optional<double> {
                       if (!a.arm[s].present) return std::nullopt;
                       return a.arm[s].*m * kRadToDeg;
                     }});
    };
    arm("collar swing", nan, l.collar.swing_max * d, &figure::ArmAngles::collar_swing);
    arm("shoulder swing", nan, l.shoulder.swing_max * d, &figure::ArmAngles::shoulder_swing);
    arm("upper-arm twist", l.humeral_twist_min * d, l.humeral_twist_max * d,
        &figure::ArmAngles::humeral_twist);
    arm("elbow (interior angle)", l.elbow_interior_min * d, nan,
        &figure::ArmAngles::elbow_interior);
    arm("forearm twist", l.forearm_twist_min * d, l.forearm_twist_max * d,
        &figure::ArmAngles::forearm_twist);
    arm("wrist swing", nan, l.wrist_swing_max * d, &figure::ArmAngles::wrist_swing);
  }
  for (int s = 0; s < 2; ++s) {
    const std::string side = s == 0 ? "left " : "right ";
    const auto leg = [&](std::string name, double lo, double hi, double figure::LegAngles::*m) {
      out.push_back({side + name, "deg", lo, hi, [m, s](const A& a) -> std::optional<double> {
                       if (!a.leg[s].present) return std::nullopt;
                       return a.leg[s].*m * kRadToDeg;
                     }});
    };
    leg("hip swing", nan, l.hip.swing_max * d, &figure::LegAngles::hip_swing);
    leg("hip twist", l.hip_twist_min * d, l.hip_twist_max * d, &figure::LegAngles::hip_twist);
    leg("knee (interior angle)", l.knee_interior_min * d, nan, &figure::LegAngles::knee_interior);
    leg("ankle dorsiflexion", -l.ankle_plantarflexion_max * d, l.ankle_dorsiflexion_max * d,
        &figure::LegAngles::ankle_dorsiflexion);
  }
  return out;
}

struct Measured {
  int frames = 0, joints = 0, channels = 0;
  std::vector<Vec3> p_orig, p_edit;  // [frame * joints + joint], world, file units
  std::vector<figure::LimitAngles> a_orig, a_edit;
  Vec3 up = Vec3::UnitY();
  double height = 1.0;
  const Vec3& P(bool edited, int f, int j) const {
    return (edited ? p_edit : p_orig)[U(f) * U(joints) + U(j)];
  }
};

Measured Measure(const Request& in) {
  Measured m;
  const skeleton::Skeleton& sk = in.figure->skeleton();
  m.joints = sk.size();
  m.channels = sk.num_channels();
  m.frames = m.channels > 0 ? static_cast<int>(in.original.size() / U(m.channels)) : 0;
  const auto frame = [&](std::span<const double> v, int f) {
    return v.subspan(U(f) * U(m.channels), U(m.channels));
  };
  if (m.frames == 0) return m;
  const figure::BodyMeasures& body = in.figure->measures();
  m.up = body.up;
  m.height = body.height > 0 ? body.height : 1.0;
  const figure::Anatomy& anatomy = in.figure->anatomy();
  m.p_orig.resize(U(m.frames) * U(m.joints));
  m.p_edit.resize(m.p_orig.size());
  skeleton::Pose pose;
  for (int e = 0; e < 2; ++e) {
    const std::span<const double> values = e == 0 ? in.original : in.edited;
    std::vector<Vec3>& p = e == 0 ? m.p_orig : m.p_edit;
    std::vector<figure::LimitAngles>& a = e == 0 ? m.a_orig : m.a_edit;
    for (int f = 0; f < m.frames; ++f) {
      skeleton::ComputePose(sk, frame(values, f), &pose);
      std::copy(pose.p_world.begin(), pose.p_world.end(),
                p.begin() + static_cast<std::ptrdiff_t>(U(f) * U(m.joints)));
      a.push_back(anatomy.Measure(pose, in.figure->limits()));
    }
  }
  return m;
}

// ---- Marks shared by the frame-axis charts ----

// Window bands (their union, one path) and key lines (one path) of `keys` inside the chart's
// frame range.
std::string FrameMarks(const Chart& c, const std::vector<Key>& keys) {
  std::set<std::pair<int, int>> windows;
  std::set<int> frames;
  for (const Key& k : keys) {
    windows.insert({k.record.window_first, k.record.window_last});
    frames.insert(k.record.frame);
  }
  std::string bands, lines;
  for (const auto& [a, b] : windows) {
    const double x0 = std::max(c.x0, a - 0.5), x1 = std::min(c.x1, b + 0.5);
    if (x1 <= x0) continue;
    bands += fmt::format("M{} {}h{}V{}H{}Z", Px(c.X(x0)), Px(c.plot_top()), Px(c.X(x1) - c.X(x0)),
                         Px(c.plot_bottom()), Px(c.X(x0)));
  }
  for (const int f : frames) {
    if (f < c.x0 || f > c.x1) continue;
    lines += fmt::format("M{} {}V{}", Px(c.X(f)), Px(c.plot_top()), Px(c.plot_bottom()));
  }
  std::string s;
  if (!bands.empty()) s += "<path class=\"window\" d=\"" + bands + "\"/>";
  if (!lines.empty()) s += "<path class=\"key\" d=\"" + lines + "\"/>";
  return s.empty() ? s : s + "\n";
}

std::string Polyline(std::string_view css_class, const std::vector<Point>& px,
                     double epsilon = 0.3) {
  if (px.empty()) return "";
  return fmt::format("<polyline class=\"{}\" points=\"{}\"/>\n", css_class,
                     svg::PolylinePoints(px, epsilon));
}

// A curve over frames [a, b] of the chart. Where frames are denser than one per pixel column,
// each column keeps its first, lowest, highest and last point (in frame order), so peaks survive
// and the polyline stays a few points per pixel.
std::string FrameCurve(const Chart& c, std::string_view css_class, int a, int b,
                       const std::function<double(int)>& y) {
  std::vector<Point> px;
  const bool dense = (b - a) > 2 * (c.plot_right() - c.plot_left());
  std::vector<Point> column;
  const auto flush = [&] {
    if (column.empty()) return;
    std::size_t lo = 0, hi = 0;
    for (std::size_t i = 0; i < column.size(); ++i) {
      if (column[i].y > column[lo].y) lo = i;  // pixel y grows downwards
      if (column[i].y < column[hi].y) hi = i;
    }
    std::set<std::size_t> keep{0, lo, hi, column.size() - 1};
    for (const std::size_t i : keep) px.push_back(column[i]);
    column.clear();
  };
  for (int f = a; f <= b; ++f) {
    const Point p{c.X(f), c.Y(y(f))};
    if (dense && !column.empty() && std::floor(p.x) != std::floor(column.front().x)) flush();
    column.push_back(p);
    if (!dense) flush();
  }
  flush();
  return Polyline(css_class, px);
}

std::string Cross(const Point& p, double r) {
  return fmt::format("<path class=\"target\" d=\"M{} {}L{} {}M{} {}L{} {}\"/>", Px(p.x - r),
                     Px(p.y - r), Px(p.x + r), Px(p.y + r), Px(p.x - r), Px(p.y + r), Px(p.x + r),
                     Px(p.y - r));
}

std::string Circle(std::string_view css_class, const Point& p, double r) {
  return fmt::format("<circle class=\"{}\" cx=\"{}\" cy=\"{}\" r=\"{}\"/>", css_class, Px(p.x),
                     Px(p.y), Px(r));
}

// Frames [a, b] around the frames where `changed(f)` holds, padded; nullopt when none.
std::optional<std::pair<int, int>> FocusRange(int frames, const std::function<bool(int)>& changed) {
  int first = -1, last = -1;
  for (int f = 0; f < frames; ++f) {
    if (!changed(f)) continue;
    if (first < 0) first = f;
    last = f;
  }
  if (first < 0) return std::nullopt;
  const int pad = std::max(3, (last - first) / 8);
  return std::pair{std::max(0, first - pad), std::min(frames - 1, last + pad)};
}

// The changes of a long clip, one range each: runs of frames where `changed(f)` holds, merged
// where they are less than kMergeGap frames (or a tenth of the clip) apart, each padded as
// FocusRange pads. A channel changed by several keys far apart gets one chart per change.
inline constexpr int kMergeGap = 30;
// A chain's speed counts as changed where edited and original differ by more than this (deg/s or
// file units/s): above the rounding of re-written decimals divided by a frame time.
inline constexpr double kSpeedChange = 1e-6;
std::vector<std::pair<int, int>> FocusRanges(int frames, const std::function<bool(int)>& changed) {
  std::vector<std::pair<int, int>> runs;
  const int gap = std::max(kMergeGap, frames / 10);
  for (int f = 0; f < frames; ++f) {
    if (!changed(f)) continue;
    if (!runs.empty() && f - runs.back().second <= gap) {
      runs.back().second = f;
    } else {
      runs.push_back({f, f});
    }
  }
  for (auto& [first, last] : runs) {
    const int pad = std::max(3, (last - first) / 8);
    first = std::max(0, first - pad);
    last = std::min(frames - 1, last + pad);
  }
  return runs;
}

// A text's box in pixels (an estimate of the 9 px key labels: 5.6 px per digit, 11 px high).
struct LabelBox {
  double x0, y0, x1, y1;
  bool Hits(const LabelBox& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

// Where a label of `chars` characters goes beside the point `p` of chart `c`: the first of a ring
// of places (right above, right below, left above, left below, then twice as far) inside the plot
// area whose box hits no box in `placed` (then added to it), as the text's baseline start; nullopt
// when none is free.
std::optional<Point> PlaceLabel(const Chart& c, const Point& p, std::size_t chars,
                                std::vector<LabelBox>* placed) {
  const double w = 5.6 * static_cast<double>(chars) + 2, h = 11;
  for (const double far : {1.0, 2.0, 3.0}) {
    for (const auto& [dx, dy] : {std::pair{1, -1}, {1, 1}, {-1, -1}, {-1, 1}, {0, -1}, {0, 1}}) {
      const double x = dx > 0 ? p.x + 5 * far : dx < 0 ? p.x - 5 * far - w : p.x - 0.5 * w;
      const double base = dy < 0 ? p.y - 6 * far : p.y + 6 * far + h - 2;
      const LabelBox box{x - 1, base - h + 2, x + w, base + 2};
      if (box.x0 < c.plot_left() || box.x1 > c.plot_right() || box.y0 < c.plot_top() ||
          box.y1 > c.plot_bottom()) {
        continue;
      }
      if (std::any_of(placed->begin(), placed->end(),
                      [&](const LabelBox& o) { return o.Hits(box); })) {
        continue;
      }
      placed->push_back(box);
      return Point{x, base};
    }
  }
  return std::nullopt;
}

// Frame range of a chart: [a, b], at least one frame wide.
void SetFrames(int a, int b, double frame_time, Chart* c) {
  c->x0 = a;
  c->x1 = b > a ? b : a + 1;
  c->seconds_per_x = frame_time;
}

// ---- The page ----

class Page {
 public:
  explicit Page(const Request& in) : in_(in), m_(Measure(in)) {
    for (const Key& k : in.keys) key_frames_.insert(k.record.frame);
    ChooseViews();
  }

  std::string Html() {
    std::string s = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
    s += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
    s += fmt::format("<title>mwarp plot: {}</title>\n", Escape(Title()));
    s += kStyle;
    s += fmt::format("<style>\n{}</style>\n", player::kStyle);
    s += "</head>\n<body>\n";
    s += fmt::format("<h1>mwarp plot: {}</h1>\n", Escape(Title()));
    s += Player();
    s += Header();
    s += Trajectories();
    s += Channels();
    s += Limits();
    s += Poses();
    s += Speeds();
    s += player::Script();
    s += "</body>\n</html>\n";
    return s;
  }

 private:
  const Request& in_;
  Measured m_;
  std::set<int> key_frames_;
  View top_, side_;

  const skeleton::Skeleton& sk() const { return in_.figure->skeleton(); }
  double Orig(int f, int c) const { return in_.original[U(f) * U(m_.channels) + U(c)]; }
  double Edit(int f, int c) const { return in_.edited[U(f) * U(m_.channels) + U(c)]; }
  bool Changed(int f, int c) const { return std::abs(Edit(f, c) - Orig(f, c)) > kChangeThreshold; }
  std::string Title() const {
    return in_.edited_name.empty() ? in_.original_name : in_.edited_name;
  }
  // The joint a key's target is on: its joint; a terrain report's contact (joint "", effector
  // left_foot / left_toe / right_...) is on its side's ankle; else the first ROOT.
  int KeyJoint(const Key& k) const {
    if (k.record.joint.empty()) {
      const std::string& e = k.record.effector;
      const bool left = e == "left_foot" || e == "left_toe";
      const bool right = e == "right_foot" || e == "right_toe";
      if (left || right) {
        const int j =
            in_.figure->roles()[left ? figure::Role::kLeftAnkle : figure::Role::kRightAnkle];
        if (j >= 0) return j;
      }
      return 0;
    }
    const int j = sk().Find(k.record.joint);
    return j < 0 ? 0 : j;
  }

  void ChooseViews() {
    std::vector<Vec3> root(U(m_.frames));
    for (int f = 0; f < m_.frames; ++f) root[U(f)] = m_.P(false, f, 0);
    const Vec3 h1 = TravelAxis(root, m_.up);
    const Vec3 h2 = NearestAxis(h1.cross(m_.up));
    top_ = {h1, -h2, AxisName(h1), AxisName(-h2)};
    side_ = {h1, m_.up, AxisName(h1), AxisName(m_.up)};
  }

  // ---- 0. Player ----
  std::string Player() const {
    player::Input p;
    p.figure = in_.figure;
    p.original = in_.original;
    p.edited = in_.edited;
    p.up = m_.up;
    p.h1 = side_.right;
    p.height = m_.height;
    for (const Key& k : in_.keys) {
      p.marks.push_back({k.record.frame, k.record.window_first, k.record.window_last,
                         k.record.target,
                         fmt::format("#{} {}", k.record.index, k.record.effector)});
    }
    return player::Section(p);
  }

  // ---- 1. Header ----
  std::string Header() const {
    std::string s = "<table class=\"inputs\">";
    const auto row = [&](std::string_view what, const std::string& v) {
      if (!v.empty()) s += fmt::format("<tr><th>{}</th><td>{}</td></tr>", what, Escape(v));
    };
    row("original", in_.original_name);
    row("edited", in_.edited_name);
    row("constraints", in_.constraints_name);
    row("report", in_.report_name);
    s += fmt::format(
        "<tr><th>clip</th><td>{} frames, frame time {} s ({} fps), {} joints, {} channels; "
        "up axis {}, figure height {} (file units)</td></tr>",
        m_.frames, Num(in_.figure->clip().frame_time, 6),
        Num(1.0 / in_.figure->clip().frame_time, 4), m_.joints, m_.channels, AxisName(m_.up),
        Num(m_.height, 4));
    s += "</table>\n";

    int frames_changed = 0;
    for (int f = 0; f < m_.frames; ++f) {
      bool any = false;
      for (int c = 0; c < m_.channels && !any; ++c) any = Changed(f, c);
      frames_changed += any ? 1 : 0;
    }
    const std::size_t n = in_.keys.size();
    std::string summary;
    if (in_.report) {
      const report::Report& r = *in_.report;
      summary = fmt::format(
          "{} constraint{}: <b>{} met</b>, {} limited, {} unreachable; worst error {} (file "
          "units); {} of {} frames changed",
          n, n == 1 ? "" : "s", r.met, r.limited, r.unreachable, Num(r.worst_error, 3),
          r.frames_changed, m_.frames);
    } else if (in_.keys.empty()) {
      summary = fmt::format(
          "no constraint rows (neither a report nor a constraint file); {} of {} "
          "frames changed",
          frames_changed, m_.frames);
    } else {
      double worst = 0;
      for (const Key& k : in_.keys) worst = std::max(worst, k.record.error);
      summary = fmt::format(
          "{} constraint{} (no report: targets resolved from the constraint file, achieved "
          "positions by FK of the edited clip); worst distance to a target {} (file units); {} "
          "of {} frames changed",
          n, n == 1 ? "" : "s", Num(worst, 3), frames_changed, m_.frames);
    }
    s += "<p class=\"summary\">" + summary + "</p>\n";
    s += Legend();
    if (!in_.keys.empty()) s += ConstraintTable();
    return s;
  }

  static std::string Legend() {
    std::string s =
        "<svg class=\"legend\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 760 22\" "
        "width=\"760\" height=\"22\" role=\"img\" aria-label=\"legend\">";
    s += "<line class=\"orig\" x1=\"4\" y1=\"11\" x2=\"34\" y2=\"11\"/><text x=\"40\" y=\"15\">"
         "original</text>";
    s += "<line class=\"edit\" x1=\"96\" y1=\"11\" x2=\"126\" y2=\"11\"/><text x=\"132\" "
         "y=\"15\">edited</text>";
    s += Cross({190, 11}, 4) + "<text x=\"199\" y=\"15\">target</text>";
    s += Circle("mark-orig", {250, 11}, 3.5) + Circle("mark-edit", {262, 11}, 3.5) +
         "<text x=\"270\" y=\"15\">joint at a key, original / edited</text>";
    s += "<rect class=\"window\" x=\"440\" y=\"3\" width=\"26\" height=\"16\"/><text x=\"472\" "
         "y=\"15\">window (k)</text>";
    s += "<line class=\"key\" x1=\"548\" y1=\"2\" x2=\"548\" y2=\"20\"/><text x=\"554\" "
         "y=\"15\">key frame</text>";
    s += "<line class=\"limit\" x1=\"624\" y1=\"11\" x2=\"654\" y2=\"11\"/><text x=\"660\" "
         "y=\"15\">joint limit</text>";
    return s + "</svg>\n";
  }

  std::string ConstraintTable() const {
    std::string s =
        "<table class=\"constraints\"><tr><th>#</th><th>frame</th><th>effector</th><th>joint</th>"
        "<th>k</th><th>window</th><th>status</th><th>met</th><th>error</th><th>orientation "
        "error, deg</th><th>adjustments</th><th>clamped</th><th>warnings</th></tr>\n";
    const auto list = [](const std::vector<std::string>& v) {
      std::string out;
      for (const std::string& x : v) out += (out.empty() ? "" : ", ") + Escape(x);
      return out;
    };
    for (const Key& k : in_.keys) {
      const report::ConstraintRecord& r = k.record;
      const bool unmet = k.reported && !r.met;
      s += fmt::format(
          "<tr{}><td class=\"n\">{}</td><td class=\"n\"><a href=\"#pose-{}\" "
          "data-frame=\"{}\">{}</a></td><td>{}"
          "</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}..{}</td><td>{}</td><td>{}"
          "</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td><td>{}</td><td "
          "class=\"w\">{}</td></tr>\n",
          unmet ? " class=\"unmet\"" : "", r.index, r.frame, r.frame, r.frame, Escape(r.effector),
          Escape(sk().joint(KeyJoint(k)).name), r.k, r.window_first, r.window_last,
          k.reported ? Escape(r.status) : "-", k.reported ? (r.met ? "yes" : "NO") : "-",
          Num(r.error, 3), r.orientation_error_deg ? Num(*r.orientation_error_deg, 3) : "-",
          list(r.adjustments), list(r.clamped), list(r.warnings));
    }
    return s + "</table>\n";
  }

  // ---- 2. Trajectories ----
  std::string Trajectories() const {
    std::vector<int> joints;  // effector joints, first appearance
    std::map<int, std::string> effector;
    for (const Key& k : in_.keys) {
      const int j = KeyJoint(k);
      if (!effector.count(j)) {
        joints.push_back(j);
        effector[j] = k.record.effector;
      }
    }
    for (const auto& [j, label] : in_.paths) {
      if (!effector.count(j)) {
        joints.push_back(j);
        effector[j] = label;
      }
    }
    if (joints.empty()) return "";
    std::string s = fmt::format(
        "<h2>Trajectories</h2>\n<p class=\"note\">World paths of the constrained joints over all "
        "{} frames (on a clip of more than 600 frames: around their keys, the whole clip below), "
        "file units. Top view: {} to the right, {} up (seen from above); side view: "
        "{} to the right, {} up. Bands: the constraints' windows along the edited path.</p>\n"
        "<div class=\"figs\">\n",
        m_.frames, top_.right_name, top_.up_name, side_.right_name, side_.up_name);
    bool cropped = false;
    for (const int j : joints) {
      cropped = cropped || PathRanges(j).size() > 0;
      for (const View* v : {&top_, &side_}) {
        s += "<figure>" + Trajectory(j, effector[j], *v, v == &top_, false) + "</figure>\n";
      }
    }
    s += "</div>\n";
    if (cropped) {
      s += "<details class=\"whole-clip\"><summary>The trajectories over the whole clip</summary>"
           "\n<div class=\"figs\">\n";
      for (const int j : joints) {
        for (const View* v : {&top_, &side_}) {
          s += "<figure>" + Trajectory(j, effector[j], *v, v == &top_, true) + "</figure>\n";
        }
      }
      s += "</div></details>\n";
    }
    return s;
  }

  // The frames the trajectory of joint j draws by default on a long clip: its keys' windows, each
  // widened by half its length on both sides, merged; empty (= the whole clip) when the clip has
  // at most kCropFrames frames, the joint no key, or the ranges would cover half the clip.
  static constexpr int kCropFrames = 600;
  std::vector<std::pair<int, int>> PathRanges(int j) const {
    std::vector<std::pair<int, int>> ranges;
    if (m_.frames <= kCropFrames) return ranges;
    for (const Key& k : in_.keys) {
      if (KeyJoint(k) != j) continue;
      const int pad = std::max(3, (k.record.window_last - k.record.window_first) / 2);
      ranges.push_back({std::max(0, k.record.window_first - pad),
                        std::min(m_.frames - 1, k.record.window_last + pad)});
    }
    std::sort(ranges.begin(), ranges.end());
    std::vector<std::pair<int, int>> merged;
    int covered = 0;
    for (const auto& r : ranges) {
      if (!merged.empty() && r.first <= merged.back().second + 1) {
        merged.back().second = std::max(merged.back().second, r.second);
      } else {
        merged.push_back(r);
      }
    }
    for (const auto& [a, b] : merged) covered += b - a + 1;
    if (2 * covered > m_.frames) merged.clear();
    return merged;
  }

  std::string Trajectory(int j, const std::string& effector, const View& v, bool top,
                         bool whole) const {
    std::vector<const Key*> keys;
    for (const Key& k : in_.keys) {
      if (KeyJoint(k) == j) keys.push_back(&k);
    }
    std::vector<std::pair<int, int>> ranges =
        whole ? std::vector<std::pair<int, int>>{} : PathRanges(j);
    const bool cropped = !ranges.empty();
    if (!cropped) ranges.push_back({0, m_.frames - 1});
    Box box;
    for (const auto& [a, b] : ranges) {
      for (int f = a; f <= b; ++f) {
        box.Add(v.Of(m_.P(false, f, j)));
        box.Add(v.Of(m_.P(true, f, j)));
      }
    }
    for (const Key* k : keys) box.Add(v.Of(k->record.target));
    Chart c;
    c.width = 580;
    FitEqual(box, 150, 360, &c);
    std::string title =
        fmt::format("{} ({}), {} view", effector, sk().joint(j).name, top ? "top" : "side");
    if (cropped) title += ", around its keys";
    if (whole) title += ", whole clip";
    std::string s = c.Open(whole ? "trajectory whole" : "trajectory", title);
    s += c.Axes(v.right_name + ", file units", v.up_name + ", file units", title);
    s += "<g class=\"paths\">";
    std::set<std::pair<int, int>> windows;
    for (const Key* k : keys) windows.insert({k->record.window_first, k->record.window_last});
    const auto path = [&](bool edited, int a, int b) {
      std::vector<Point> px;
      for (int f = a; f <= b; ++f) {
        const Point p = v.Of(m_.P(edited, f, j));
        px.push_back({c.X(p.x), c.Y(p.y)});
      }
      return px;
    };
    // The whole clip of a long one (behind <details>) at 1 px: its page stays within 3 MB.
    const double epsilon = whole ? 1.0 : 0.3;
    for (const auto& [a, b] : windows) s += Polyline("winpath", path(true, a, b), epsilon);
    for (const auto& [a, b] : ranges) s += Polyline("orig", path(false, a, b), epsilon);
    for (const auto& [a, b] : ranges) s += Polyline("edit", path(true, a, b), epsilon);
    std::vector<LabelBox> placed;
    std::string labels;
    int dropped = 0;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const Key* k = keys[i];
      const int f = k->record.frame;
      const Point po = v.Of(m_.P(false, f, j)), pe = v.Of(m_.P(true, f, j));
      const Point pt = v.Of(k->record.target);
      s += Circle("mark-orig", {c.X(po.x), c.Y(po.y)}, 3.2);
      s += Circle("mark-edit", {c.X(pe.x), c.Y(pe.y)}, 3.2);
      s += Cross({c.X(pt.x), c.Y(pt.y)}, 4.5);
      // The frame label beside its target where it overlaps no label placed before it.
      const std::string text = std::to_string(f);
      const std::optional<Point> at = PlaceLabel(c, {c.X(pt.x), c.Y(pt.y)}, text.size(), &placed);
      if (at) {
        labels += fmt::format("<text class=\"keylabel\" x=\"{}\" y=\"{}\">{}</text>", Px(at->x),
                              Px(at->y), text);
      } else {
        ++dropped;
      }
    }
    s += labels;
    if (dropped > 0) {
      s += fmt::format("<desc>{} key label{} left out (no free place beside the target)</desc>",
                       dropped, dropped == 1 ? "" : "s");
    }
    return s + "</g></svg>";
  }

  // ---- 3. Displacement curves ----
  std::string Channels() const {
    std::string s;
    int shown = 0;
    for (int j = 0; j < m_.joints; ++j) {
      const bvh::Joint& bj = in_.figure->clip().joints[U(j)];
      std::string figs;
      for (std::size_t i = 0; i < bj.channels.size(); ++i) {
        const int ch = bj.first_channel + static_cast<int>(i);
        const auto ranges = FocusRanges(m_.frames, [&](int f) { return Changed(f, ch); });
        if (ranges.empty()) continue;
        for (const auto& range : ranges) {
          figs += "<figure>" + ChannelFigure(bj, bj.channels[i], ch, range) + "</figure>\n";
        }
        ++shown;
      }
      if (!figs.empty()) {
        s += fmt::format("<h3>{}</h3>\n<div class=\"figs\">\n{}</div>\n", Escape(bj.name), figs);
      }
    }
    const std::string head = fmt::format(
        "<h2>Displacement curves</h2>\n<p class=\"note\">{} channel{} changed (by more than {} "
        "degrees or file units on some frame), by joint in file order: the original and the "
        "edited value over the frames around the change.</p>\n",
        shown, shown == 1 ? "" : "s", Num(kChangeThreshold, 2));
    return head + s;
  }

  // The values (original and edited) above, the displacement (edited - original) below, on one
  // frame axis.
  std::string ChannelFigure(const bvh::Joint& bj, bvh::Channel channel, int ch,
                            std::pair<int, int> range) const {
    const auto [a, b] = range;
    Chart c;
    c.width = 380;
    c.height = 224;
    c.bottom = c.height - (c.top + 104);
    SetFrames(a, b, in_.figure->clip().frame_time, &c);
    Chart d = c;
    d.top = c.height - c.bottom + 18;
    d.bottom = 34;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, dlo = 0, dhi = 0;
    for (int f = a; f <= b; ++f) {
      lo = std::min({lo, Orig(f, ch), Edit(f, ch)});
      hi = std::max({hi, Orig(f, ch), Edit(f, ch)});
      dlo = std::min(dlo, Edit(f, ch) - Orig(f, ch));
      dhi = std::max(dhi, Edit(f, ch) - Orig(f, ch));
    }
    c.y0 = lo;
    c.y1 = hi;
    c.PadY(0.08, 1e-6);
    d.y0 = dlo;
    d.y1 = dhi;
    d.PadY(0.08, 1e-6);
    const bool rotation = bvh::IsRotation(channel);
    const std::string unit = rotation ? "deg" : "file units";
    const double worst = std::max(-dlo, dhi);
    const std::string title = fmt::format("{} {}: largest change {} {}", bj.name,
                                          bvh::ChannelName(channel), Num(worst, 3), unit);
    c.attrs = fmt::format(" data-channel=\"{}\"", ch);
    c.attrs += player::CursorAttrs(c.x0, c.x1, c.plot_left(), c.plot_right(), c.plot_top(),
                                   d.plot_bottom());
    std::string s = c.Open("channel", title);
    s += FrameMarks(c, in_.keys);
    s += FrameMarks(d, in_.keys);
    s += c.Axes("", unit, title, false);
    s += d.Axes("frame (time)", "", "edited \u2212 original, " + unit);
    s += FrameCurve(c, "orig", a, b, [&](int f) { return Orig(f, ch); });
    s += FrameCurve(c, "edit", a, b, [&](int f) { return Edit(f, ch); });
    s += fmt::format("<line class=\"zero\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\"/>\n",
                     Px(d.plot_left()), Px(d.Y(0)), Px(d.plot_right()));
    s += FrameCurve(d, "edit", a, b, [&](int f) { return Edit(f, ch) - Orig(f, ch); });
    return s + "</svg>";
  }

  // ---- 3b. Joint limits ----
  std::string Limits() const {
    std::string figs;
    int shown = 0;
    for (const LimitDef& d : LimitDefs(in_.figure->limits())) {
      const auto value = [&](bool edited, int f) {
        return d.get((edited ? m_.a_edit : m_.a_orig)[U(f)]);
      };
      if (m_.frames == 0 || !value(false, 0)) continue;
      const double threshold = d.unit == "deg" ? kLimitChangeDeg : kLimitChangeDeg / 90.0;
      const auto range = FocusRange(m_.frames, [&](int f) {
        return std::abs(*value(true, f) - *value(false, f)) > threshold;
      });
      if (!range) continue;
      ++shown;
      const auto [a, b] = *range;
      Chart c;
      c.width = 380;
      c.height = 160;
      SetFrames(a, b, in_.figure->clip().frame_time, &c);
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int f = a; f <= b; ++f) {
        lo = std::min({lo, *value(false, f), *value(true, f)});
        hi = std::max({hi, *value(false, f), *value(true, f)});
      }
      // A limit is drawn inside the chart when it lies near the curves; else the title says it.
      const double near = std::max(hi - lo, d.unit == "deg" ? 20.0 : 0.2);
      std::vector<double> drawn;
      std::string off;
      for (const double l : {d.lo, d.hi}) {
        if (std::isnan(l)) continue;
        if (l >= lo - near && l <= hi + near) {
          drawn.push_back(l);
          lo = std::min(lo, l);
          hi = std::max(hi, l);
        } else {
          off += fmt::format("{}limit {}", off.empty() ? "" : ", ", Num(l, 4));
        }
      }
      c.y0 = lo;
      c.y1 = hi;
      c.PadY(0.08, 1e-6);
      const std::string title =
          fmt::format("{}{}", d.name, off.empty() ? "" : " (" + off + ", off the chart)");
      c.attrs = player::CursorAttrs(c.x0, c.x1, c.plot_left(), c.plot_right(), c.plot_top(),
                                    c.plot_bottom());
      std::string s = c.Open("limit", title);
      s += FrameMarks(c, in_.keys);
      s += c.Axes("frame (time)", d.unit, title);
      for (const double l : drawn) {
        s += fmt::format("<line class=\"limit\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\"/>\n",
                         Px(c.plot_left()), Px(c.Y(l)), Px(c.plot_right()));
      }
      s += FrameCurve(c, "orig", a, b, [&](int f) { return *value(false, f); });
      s += FrameCurve(c, "edit", a, b, [&](int f) { return *value(true, f); });
      figs += "<figure>" + s + "</svg></figure>\n";
    }
    std::string s = fmt::format(
        "<h3>Joint limits</h3>\n<p class=\"note\">{} limited angle{} changed (by more than {} "
        "deg), measured in the anatomical frames of the joint-limit definitions; the dash-dotted "
        "line is the limit (a captured pose beyond it widens it for that frame).</p>\n",
        shown, shown == 1 ? "" : "s", Num(kLimitChangeDeg, 2));
    if (!figs.empty()) s += "<div class=\"figs\">\n" + figs + "</div>\n";
    return s;
  }

  // ---- 4. Poses ----
  std::string Poses() const {
    if (key_frames_.empty()) return "";
    // The views of each key frame, then one scale for all panels.
    struct Panel {
      int frame;
      View view;
      Box box;
      skeleton::Pose orig, edit;
    };
    std::vector<Panel> panels;
    const auto n = U(m_.channels);
    for (const int f : key_frames_) {
      skeleton::Pose po, pe;
      skeleton::ComputePose(sk(), in_.original.subspan(U(f) * n, n), &po);
      skeleton::ComputePose(sk(), in_.edited.subspan(U(f) * n, n), &pe);
      const int hips = in_.figure->anatomy().hips_joint();
      Vec3 fwd = po.world_R_joint[U(hips)] * in_.figure->anatomy().pelvis_forward();
      fwd -= fwd.dot(m_.up) * m_.up;
      fwd = fwd.norm() > 1e-9 ? Vec3(fwd.normalized()) : top_.up;
      const Vec3 left = m_.up.cross(fwd);
      for (const View& v : {View{left, m_.up, "figure's left", AxisName(m_.up)},
                            View{fwd, m_.up, "figure's forward", AxisName(m_.up)}}) {
        Panel p{f, v, {}, po, pe};
        for (const skeleton::Pose* pose : {&po, &pe}) {
          for (int j = 0; j < m_.joints; ++j) {
            p.box.Add(v.Of(pose->p_world[U(j)]));
            if (sk().joint(j).has_end_site) p.box.Add(v.Of(pose->EndSite(sk(), j)));
          }
        }
        for (const Key& k : in_.keys) {
          if (k.record.frame == f) p.box.Add(v.Of(k.record.target));
        }
        panels.push_back(std::move(p));
      }
    }
    constexpr double kW = 176, kH = 224, kMargin = 10;
    double scale = std::numeric_limits<double>::infinity();
    for (const Panel& p : panels) {
      scale = std::min({scale, (kW - 2 * kMargin) / std::max(p.box.x1 - p.box.x0, 1e-9),
                        (kH - 2 * kMargin - 14) / std::max(p.box.y1 - p.box.y0, 1e-9)});
    }
    std::string s = fmt::format(
        "<h2>Poses at the keys</h2>\n<p class=\"note\">Stick figures of the original (grey) and "
        "edited (dark) skeleton at each of the {} key frame{}, one scale for all; front: seen "
        "from in front of the original hips (the figure's left to the right), side: seen from "
        "its right; {} up. Circles: the constrained joints; crosses: their targets.</p>\n"
        "<div class=\"figs\">\n",
        key_frames_.size(), key_frames_.size() == 1 ? "" : "s", AxisName(m_.up));
    for (std::size_t i = 0; i < panels.size(); i += 2) {
      const int f = panels[i].frame;
      std::string who;
      for (const Key& k : in_.keys) {
        if (k.record.frame == f) {
          who +=
              fmt::format("{}{} (#{})", who.empty() ? "" : ", ", k.record.effector, k.record.index);
        }
      }
      s += fmt::format(
          "<figure class=\"pose-card\" id=\"pose-{}\"><figcaption>frame {} ({} s): {}"
          "</figcaption><div class=\"figs\">",
          f, f, Num(f * in_.figure->clip().frame_time, 4), Escape(who));
      for (std::size_t v = 0; v < 2; ++v) s += PosePanel(panels[i + v], v == 0, scale, kW, kH);
      s += "</div></figure>\n";
    }
    return s + "</div>\n";
  }

  template <typename Panel>
  std::string PosePanel(const Panel& p, bool front, double scale, double w, double h) const {
    const double cx = 0.5 * (p.box.x0 + p.box.x1), cy = 0.5 * (p.box.y0 + p.box.y1);
    const auto px = [&](const Vec3& q) {
      const Point d = p.view.Of(q);
      return Point{0.5 * w + (d.x - cx) * scale, 0.5 * (h + 14) - (d.y - cy) * scale};
    };
    const std::string title = fmt::format("frame {}, {} view", p.frame, front ? "front" : "side");
    std::string s = fmt::format(
        "<svg class=\"pose\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {0} {1}\" "
        "width=\"{0}\" height=\"{1}\" role=\"img\" aria-label=\"{2}\"><title>{2}</title>"
        "<rect class=\"frame\" x=\"0.5\" y=\"0.5\" width=\"{3}\" height=\"{4}\"/>"
        "<text class=\"title\" x=\"6\" y=\"13\">{5}</text>\n",
        Px(w), Px(h), Escape(title), Px(w - 1), Px(h - 1), front ? "front" : "side");
    // The ground: the lowest joint of the original, along up.
    double ground = std::numeric_limits<double>::infinity();
    for (int j = 0; j < m_.joints; ++j) ground = std::min(ground, p.orig.p_world[U(j)].dot(m_.up));
    const Point g = px(m_.up * ground);
    s += fmt::format("<line class=\"ground\" x1=\"4\" y1=\"{0}\" x2=\"{1}\" y2=\"{0}\"/>\n",
                     Px(g.y), Px(w - 4));
    for (int e = 0; e < 2; ++e) {
      const skeleton::Pose& pose = e == 0 ? p.orig : p.edit;
      // One path per figure, a segment per bone (a parent to its child, a joint to its End Site).
      s += e == 0 ? "<g class=\"stick-figure original\"><path d=\""
                  : "<g class=\"stick-figure edited\"><path d=\"";
      const auto line = [&](const Vec3& a, const Vec3& b) {
        const Point pa = px(a), pb = px(b);
        s += fmt::format("M{} {}L{} {}", Px(pa.x), Px(pa.y), Px(pb.x), Px(pb.y));
      };
      for (int j = 0; j < m_.joints; ++j) {
        const int parent = sk().joint(j).parent;
        if (parent != kNoParent) line(pose.p_world[U(parent)], pose.p_world[U(j)]);
        if (sk().joint(j).has_end_site) line(pose.p_world[U(j)], pose.EndSite(sk(), j));
      }
      s += "\"/></g>\n";
    }
    for (const Key& k : in_.keys) {
      if (k.record.frame != p.frame) continue;
      const int j = KeyJoint(k);
      s += Circle("mark-orig", px(p.orig.p_world[U(j)]), 3.5);
      s += Circle("mark-edit", px(p.edit.p_world[U(j)]), 3.5);
      s += Cross(px(k.record.target), 5);
    }
    return s + "</svg>";
  }

  // ---- 5. Speed ----
  struct Chain {
    std::string name;
    std::vector<int> joints;  // empty: the root's linear speed
  };

  // The joints from role `top` down to role `end` (inclusive), by parents; empty if unmapped or
  // `top` is not an ancestor of `end`.
  std::vector<int> Path(figure::Role top, figure::Role end) const {
    const int a = in_.figure->roles()[top], b = in_.figure->roles()[end];
    std::vector<int> out;
    if (a < 0 || b < 0) return out;
    for (int j = b; j != kNoParent; j = sk().joint(j).parent) {
      out.push_back(j);
      if (j == a) {
        std::reverse(out.begin(), out.end());
        return out;
      }
    }
    return {};
  }

  std::string Speeds() const {
    using R = figure::Role;
    const std::vector<Chain> chains = {
        {"left arm", Path(R::kLeftCollar, R::kLeftWrist)},
        {"right arm", Path(R::kRightCollar, R::kRightWrist)},
        {"left leg", Path(R::kLeftHip, R::kLeftAnkle)},
        {"right leg", Path(R::kRightHip, R::kRightAnkle)},
        {"spine and head", Path(R::kHips, R::kHead)},
        {"root", {}},
    };
    std::set<int> changed_joints;
    for (int j = 0; j < m_.joints; ++j) {
      const bvh::Joint& bj = in_.figure->clip().joints[U(j)];
      for (int f = 0; f < m_.frames && !changed_joints.count(j); ++f) {
        for (std::size_t i = 0; i < bj.channels.size(); ++i) {
          if (bvh::IsRotation(bj.channels[i]) &&
              Changed(f, bj.first_channel + static_cast<int>(i))) {
            changed_joints.insert(j);
            break;
          }
        }
      }
    }
    std::string figs;
    int shown = 0;
    for (const Chain& chain : chains) {
      std::vector<double> so, se;  // per frame; frame 0: 0
      if (chain.joints.empty()) {
        if (chain.name != "root") continue;
        bool moved = false;
        for (int f = 0; f < m_.frames && !moved; ++f) {
          moved = (m_.P(true, f, 0) - m_.P(false, f, 0)).norm() > kChangeThreshold;
        }
        if (!moved) continue;
        for (int f = 0; f < m_.frames; ++f) {
          for (int e = 0; e < 2; ++e) {
            (e ? se : so)
                .push_back(f == 0 ? 0.0
                                  : (m_.P(e, f, 0) - m_.P(e, f - 1, 0)).norm() /
                                        in_.figure->clip().frame_time);
          }
        }
      } else {
        const bool any = std::any_of(chain.joints.begin(), chain.joints.end(),
                                     [&](int j) { return changed_joints.count(j) > 0; });
        if (!any) continue;
        const auto n = U(m_.channels);
        std::vector<Mat3> prev_o(chain.joints.size()), prev_e(chain.joints.size());
        for (int f = 0; f < m_.frames; ++f) {
          double vo = 0, ve = 0;
          for (std::size_t i = 0; i < chain.joints.size(); ++i) {
            const int j = chain.joints[i];
            const Mat3 ro = sk().LocalRotation(j, in_.original.subspan(U(f) * n, n));
            const Mat3 re = sk().LocalRotation(j, in_.edited.subspan(U(f) * n, n));
            if (f > 0) {
              vo = std::max(vo, AngleDeg(prev_o[i], ro));
              ve = std::max(ve, AngleDeg(prev_e[i], re));
            }
            prev_o[i] = ro;
            prev_e[i] = re;
          }
          so.push_back(vo / in_.figure->clip().frame_time);
          se.push_back(ve / in_.figure->clip().frame_time);
        }
      }
      const auto ranges = FocusRanges(
          m_.frames, [&](int f) { return std::abs(se[U(f)] - so[U(f)]) > kSpeedChange; });
      if (ranges.empty()) continue;
      ++shown;
      for (const auto& range : ranges) {
        figs += "<figure>" + SpeedFigure(chain, so, se, range) + "</figure>\n";
      }
    }
    std::string s = fmt::format(
        "<h2>Speed</h2>\n<p class=\"note\">Per chain the edit changed ({}): how the edit "
        "changed its speed, edited \u2212 original, of the largest angular speed of its joints' "
        "local rotations between consecutive frames, deg/s (root: the root joint's linear speed, "
        "file units/s), over the frames around each change (the captured speed's own spikes "
        "cancel out).</p>\n",
        shown);
    if (!figs.empty()) s += "<div class=\"figs\">\n" + figs + "</div>\n";
    return s;
  }

  std::string SpeedFigure(const Chain& chain, const std::vector<double>& so,
                          const std::vector<double>& se, std::pair<int, int> range) const {
    const auto [a, b] = range;
    Chart c;
    c.width = 380;
    c.height = 170;
    SetFrames(a, b, in_.figure->clip().frame_time, &c);
    double lo = 0, hi = 0, max_o = 0, max_e = 0;
    for (int f = a; f <= b; ++f) {
      max_o = std::max(max_o, so[U(f)]);
      max_e = std::max(max_e, se[U(f)]);
      lo = std::min(lo, se[U(f)] - so[U(f)]);
      hi = std::max(hi, se[U(f)] - so[U(f)]);
    }
    c.y0 = lo;
    c.y1 = hi;
    c.PadY(0.08, 1e-6);
    std::string joints;
    for (const int j : chain.joints) joints += (joints.empty() ? "" : ", ") + sk().joint(j).name;
    const std::string unit = chain.joints.empty() ? "file units/s" : "deg/s";
    const std::string title = fmt::format("{}: edited \u2212 original, up to {} {}", chain.name,
                                          Num(std::max(-lo, hi), 3), unit);
    c.attrs = player::CursorAttrs(c.x0, c.x1, c.plot_left(), c.plot_right(), c.plot_top(),
                                  c.plot_bottom());
    std::string s = c.Open("speed", fmt::format("{}; frames {}..{}: peak {} original, {} edited{}",
                                                title, a, b, Num(max_o, 4), Num(max_e, 4),
                                                joints.empty() ? "" : "; joints " + joints));
    s += FrameMarks(c, in_.keys);
    s += c.Axes("frame (time)", unit, title);
    s += fmt::format("<line class=\"zero\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\"/>\n",
                     Px(c.plot_left()), Px(c.Y(0)), Px(c.plot_right()));
    s += FrameCurve(c, "edit", a, b, [&](int f) { return se[U(f)] - so[U(f)]; });
    return s + "</svg>";
  }
};

}  // namespace

std::string Request::Validate() const {
  if (!figure) return "a page needs the original clip's figure (Request::figure)";
  const std::size_t frame = U(figure->skeleton().num_channels());
  if (original.size() != edited.size() || (frame > 0 && original.size() % frame != 0)) {
    return "the original and the edited values must be whole frames of the same count";
  }
  return "";
}

Outcome Run(const Request& request) {
  const std::string m = request.Validate();
  MWARP_ASSERT(m.empty(), m.c_str());
  Page page(request);
  return {page.Html()};
}

constexpr const char* kOverviewScript = R"JS(
(function () {
  'use strict';
  var table = document.querySelector('table.jobs'), bar = document.getElementById('jobs-bar');
  if (!table || !bar) return;
  var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);
  var status = document.getElementById('jobs-status'), text = document.getElementById('jobs-text');
  var shown = document.getElementById('jobs-shown');
  function filter() {
    var s = status.value, t = text.value.toLowerCase(), n = 0;
    rows.forEach(function (r) {
      var on = (!s || r.getAttribute('data-status') === s) &&
               (!t || r.textContent.toLowerCase().indexOf(t) >= 0);
      r.hidden = !on; n += on ? 1 : 0;
    });
    shown.textContent = n + ' of ' + rows.length + ' shown';
  }
  var order = {key: '', dir: 1};
  Array.prototype.forEach.call(table.querySelectorAll('th[data-sort]'), function (th) {
    var b = document.createElement('button');
    b.type = 'button'; b.textContent = th.textContent; th.textContent = ''; th.appendChild(b);
    b.addEventListener('click', function () {
      var key = th.getAttribute('data-sort');
      order.dir = order.key === key ? -order.dir : 1; order.key = key;
      var num = key === 'error' || key === 'index';
      rows.sort(function (a, c) {
        var x = a.getAttribute('data-' + key), y = c.getAttribute('data-' + key);
        if (num) {
          x = x === '' ? Infinity : +x; y = y === '' ? Infinity : +y;
          return (x < y ? -1 : x > y ? 1 : 0) * order.dir;
        }
        return x.localeCompare(y) * order.dir;
      });
      rows.forEach(function (r) { body.appendChild(r); });
    });
  });
  status.addEventListener('change', filter);
  text.addEventListener('input', filter);
  bar.hidden = false;
  filter();
})();
)JS";

std::string RenderOverviewHtml(std::string_view title, const std::vector<OverviewRow>& rows) {
  std::string s = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  s += fmt::format("<title>mwarp plot: {}</title>\n", Escape(title));
  s += kStyle;
  s += "<style>\n.jobs th button{font:inherit;font-weight:bold;border:0;background:none;padding:0;"
       "cursor:pointer}.jobs th button::after{content:\" \\2195\";color:#888}"
       "#jobs-bar{margin:6px 0;font-size:12px}\n@media print{#jobs-bar{display:none}}\n</style>\n";
  s += "</head>\n<body>\n";
  s += fmt::format("<h1>mwarp plot: {}</h1>\n", Escape(title));
  std::map<std::string, int> counts;
  for (const OverviewRow& r : rows) ++counts[r.status];
  std::string summary, options;
  for (const auto& [status, n] : counts) {
    summary += fmt::format("{}{} {}", summary.empty() ? "" : ", ", n, Escape(status));
    options += fmt::format("<option value=\"{0}\">{0} ({1})</option>", Escape(status), n);
  }
  s += fmt::format("<p class=\"summary\">{} job{}: {}</p>\n", rows.size(),
                   rows.size() == 1 ? "" : "s", summary);
  s += fmt::format(
      "<div id=\"jobs-bar\" hidden><label>status <select id=\"jobs-status\"><option value=\"\">"
      "all</option>{}</select></label> <label>filter <input type=\"search\" id=\"jobs-text\" "
      "placeholder=\"job, clip, constraints, error\"></label> <span id=\"jobs-shown\"></span> "
      "\u00b7 click a column's title to sort</div>\n",
      options);
  s += "<table class=\"jobs\"><thead><tr><th data-sort=\"index\">#</th><th data-sort=\"job\">job"
       "</th><th data-sort=\"status\">status</th><th data-sort=\"clip\">clip</th>"
       "<th data-sort=\"constraints\">constraints</th><th data-sort=\"error\">worst error</th>"
       "<th>how far the edit moved the joint, per frame</th><th>detail</th></tr></thead>"
       "<tbody>\n";
  int index = 0;
  for (const OverviewRow& r : rows) {
    std::string thumb;
    if (!r.original_path.empty() && r.original_path.size() == r.edited_path.size()) {
      // One line: |edited - original| of the joint per frame, scaled to its largest move; flat
      // where the edit left the joint, so the polyline simplifies to a few points.
      double most = 0;
      std::vector<double> move(r.original_path.size());
      for (std::size_t f = 0; f < move.size(); ++f) {
        move[f] = (r.edited_path[f] - r.original_path[f]).norm();
        most = std::max(most, move[f]);
      }
      Chart c;
      c.width = 150;
      c.height = 24;
      c.left = c.right = 2;
      c.top = c.bottom = 2;
      c.x0 = 0;
      c.x1 = std::max<double>(1, static_cast<double>(move.size() - 1));
      c.y0 = 0;
      c.y1 = most > 0 ? most : 1;
      thumb =
          c.Open("thumbnail", fmt::format("{}: largest move {} (file units)", r.job, Num(most, 3)));
      std::vector<Point> px;
      const double cols = c.plot_right() - c.plot_left();
      // One point per pixel column (its largest move), the first and last frames kept.
      std::vector<double> column(static_cast<std::size_t>(cols) + 1, 0.0);
      for (std::size_t f = 0; f < move.size(); ++f) {
        const auto col =
            static_cast<std::size_t>(std::floor(c.X(static_cast<double>(f)) - c.plot_left()));
        column[std::min(col, column.size() - 1)] =
            std::max(column[std::min(col, column.size() - 1)], move[f]);
      }
      for (std::size_t i = 0; i < column.size(); ++i) {
        px.push_back({c.plot_left() + static_cast<double>(i), c.Y(column[i])});
      }
      thumb += Polyline("edit", px) + "</svg>";
    }
    const std::string name =
        r.link.empty() ? Escape(r.job)
                       : fmt::format("<a href=\"{}\">{}</a>", Escape(r.link), Escape(r.job));
    s += fmt::format(
        "<tr class=\"job{}\" data-index=\"{}\" data-job=\"{}\" data-status=\"{}\" data-clip=\"{}\" "
        "data-constraints=\"{}\" data-error=\"{}\"><td class=\"n\">{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td><td>{}</td><td class=\"n\">{}</td><td>{}</td><td class=\"w\">{}</td></tr>\n",
        r.status == "ok" ? "" : " unmet", index, Escape(r.job), Escape(r.status), Escape(r.clip),
        Escape(r.constraints), r.worst_error ? fmt::format("{:.6g}", *r.worst_error) : "", index,
        name, Escape(r.status), Escape(r.clip), Escape(r.constraints),
        r.worst_error ? Num(*r.worst_error, 3) : "-", thumb, Escape(r.detail));
    ++index;
  }
  s += "</tbody></table>\n";
  s += std::string("<script>") + kOverviewScript + "</script>\n</body>\n</html>\n";
  return s;
}

void SetThumbnail(const Request& input, OverviewRow* row) {
  const skeleton::Skeleton& sk = input.figure->skeleton();
  const auto n = U(sk.num_channels());
  if (n == 0 || input.original.empty()) return;
  int j = 0;
  if (!input.keys.empty() && !input.keys.front().record.joint.empty()) {
    j = std::max(0, sk.Find(input.keys.front().record.joint));
  }
  const int frames = static_cast<int>(input.original.size() / n);
  row->up = input.figure->measures().up;
  if (input.report) row->worst_error = input.report->worst_error;
  skeleton::Pose pose;
  for (int f = 0; f < frames; ++f) {
    skeleton::ComputePose(sk, input.original.subspan(U(f) * n, n), &pose);
    row->original_path.push_back(pose.p_world[U(j)]);
    skeleton::ComputePose(sk, input.edited.subspan(U(f) * n, n), &pose);
    row->edited_path.push_back(pose.p_world[U(j)]);
  }
}

}  // namespace mwarp::plot
