#include "plot/svg.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

namespace mwarp::plot::svg {

namespace {

// Length of the well-formed UTF-8 sequence at s[i], 0 when it is not one.
std::size_t Utf8Length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned c = b(i);
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  }
  return n;
}

}  // namespace

std::string Escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const char c = s[i];
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default: {
        const std::size_t n = Utf8Length(s, i);
        if (n == 0) {
          out += "\xEF\xBF\xBD";
          ++i;
          continue;
        }
        const unsigned char u = static_cast<unsigned char>(c);
        if (u < 0x20 && c != '\n' && c != '\t') {
          out += "\xEF\xBF\xBD";
        } else {
          out.append(s.substr(i, n));
        }
        i += n;
        continue;
      }
    }
    ++i;
  }
  return out;
}

std::string Px(double v) {
  const double r = std::round(v * 10.0) / 10.0;
  if (r == 0.0 || !std::isfinite(r)) return "0";
  std::string s = fmt::format("{:.1f}", r);
  if (s.size() > 2 && s.ends_with(".0")) s.resize(s.size() - 2);
  return s;
}

std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  if (std::abs(v) < 1e-300) return "0";
  std::string s = fmt::format("{:.{}g}", v, digits);
  if (s == "-0") s = "0";
  return s;
}

std::vector<Point> Simplify(const std::vector<Point>& points, double epsilon) {
  const std::size_t n = points.size();
  if (n <= 2) return points;
  std::vector<bool> keep(n, false);
  keep[0] = keep[n - 1] = true;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, n - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    const Point& p = points[a];
    const Point& q = points[b];
    const double dx = q.x - p.x, dy = q.y - p.y;
    const double len = std::hypot(dx, dy);
    double worst = -1.0;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const Point& r = points[i];
      const double d = len > 0.0 ? std::abs(dx * (p.y - r.y) - dy * (p.x - r.x)) / len
                                 : std::hypot(r.x - p.x, r.y - p.y);
      if (d > worst) {
        worst = d;
        at = i;
      }
    }
    if (worst > epsilon) {
      keep[at] = true;
      stack.emplace_back(a, at);
      stack.emplace_back(at, b);
    }
  }
  std::vector<Point> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) out.push_back(points[i]);
  }
  return out;
}

std::string PolylinePoints(const std::vector<Point>& points, double epsilon) {
  std::string out;
  for (const Point& p : Simplify(points, epsilon)) {
    if (!out.empty()) out += ' ';
    out += Px(p.x);
    out += ',';
    out += Px(p.y);
  }
  return out;
}

std::vector<double> Ticks(double lo, double hi, int count) {
  std::vector<double> out;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi) || count < 1) return out;
  const double raw = (hi - lo) / count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first; k * step <= hi + step * 1e-9; k += 1.0) {
    const double t = k * step;
    out.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
    if (out.size() > 50) break;
  }
  return out;
}

double Chart::X(double x) const {
  const double span = x1 - x0;
  return plot_left() + (span > 0 ? (x - x0) / span : 0.5) * (plot_right() - plot_left());
}

double Chart::Y(double y) const {
  const double span = y1 - y0;
  return plot_bottom() - (span > 0 ? (y - y0) / span : 0.5) * (plot_bottom() - plot_top());
}

void Chart::PadY(double margin, double min_span) {
  double span = y1 - y0;
  if (!(span >= min_span)) {
    const double mid = 0.5 * (y0 + y1);
    y0 = mid - 0.5 * min_span;
    y1 = mid + 0.5 * min_span;
    span = min_span;
  }
  y0 -= margin * span;
  y1 += margin * span;
}

std::string Chart::Open(std::string_view css_class, std::string_view title) const {
  return fmt::format(
      "<svg class=\"{}\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {} {}\" width=\"{}\" "
      "height=\"{}\" role=\"img\" aria-label=\"{}\"{}><title>{}</title>\n",
      css_class, Px(width), Px(height), Px(width), Px(height), Escape(title), attrs, Escape(title));
}

std::string Chart::Axes(std::string_view x_label, std::string_view y_label, std::string_view title,
                        bool x_tick_labels) const {
  std::string s;
  s += fmt::format("<rect class=\"frame\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n",
                   Px(plot_left()), Px(plot_top()), Px(plot_right() - plot_left()),
                   Px(plot_bottom() - plot_top()));
  const int nx = std::max(2, static_cast<int>((plot_right() - plot_left()) / 90.0));
  // About one labelled value per 30 px on the value axis, at least three where the plot area is
  // 80 px high or more (a thin strip gets two, so its labels do not overlap).
  const double h = plot_bottom() - plot_top();
  const int ny = h >= 80 ? std::max(3, static_cast<int>(h / 30.0)) : 2;
  s += "<g class=\"ticks\">";
  for (const double t : Ticks(x0, x1, nx)) {
    const double px = X(t);
    s += fmt::format("<line class=\"grid\" x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>", Px(px),
                     Px(plot_top()), Px(plot_bottom()));
    if (x_tick_labels) {
      s += fmt::format(
          "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>", Px(px),
          Px(plot_bottom() + 13),
          Escape(seconds_per_x > 0 ? fmt::format("{} ({} s)", Num(t, 6), Num(t * seconds_per_x, 3))
                                   : Num(t, 6)));
    }
  }
  for (const double t : Ticks(y0, y1, ny)) {
    const double py = Y(t);
    s += fmt::format(
        "<line class=\"grid\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\"/>"
        "<text x=\"{3}\" y=\"{4}\" text-anchor=\"end\">{5}</text>",
        Px(plot_left()), Px(py), Px(plot_right()), Px(plot_left() - 4), Px(py + 3.5),
        Escape(Num(t, 6)));
  }
  s += "</g>\n";
  if (!x_label.empty()) {
    s += fmt::format("<text class=\"label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                     Px(0.5 * (plot_left() + plot_right())), Px(plot_bottom() + 27),
                     Escape(x_label));
  }
  s += fmt::format(
      "<text class=\"label\" x=\"{0}\" y=\"{1}\" text-anchor=\"middle\" "
      "transform=\"rotate(-90 {0} {1})\">{2}</text>\n",
      Px(12), Px(0.5 * (plot_top() + plot_bottom())), Escape(y_label));
  s += fmt::format("<text class=\"title\" x=\"{}\" y=\"{}\">{}</text>\n", Px(plot_left()),
                   Px(plot_top() - 7), Escape(title));
  return s;
}

}  // namespace mwarp::plot::svg
