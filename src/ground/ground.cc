#include "ground/ground.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "json/json.h"

namespace mwarp::ground {

namespace {

namespace type = json_text::type;
using json_text::Key;
using json_text::kOptional;
using json_text::kRequired;

constexpr json_text::Bound kMax{1e12, "1e12"};
constexpr json_text::Type kNumber = type::Number(kMax);
constexpr json_text::Type kPair = type::Numbers(2, kMax);

constexpr Key kFileKeys[] = {
    {"version", kRequired, type::Integer(1, 1, "1")},
    {"note", kOptional, type::Any()},
    {"height_map", kOptional, type::String("a file name (PGM or PNG)")},
    {"origin", kOptional, kPair},
    {"cell_size", kOptional, kNumber},
    {"height_scale", kOptional, kNumber},
    {"height_offset", kOptional, kNumber},
    {"slope", kOptional, type::Object()},
    {"steps", kOptional, type::Object()},
    {"box", kOptional, type::Object()},
};
constexpr Key kSlopeKeys[] = {{"origin", kRequired, kPair},
                              {"direction", kRequired, kPair},
                              {"angle_deg", kRequired, kNumber},
                              {"height", kOptional, kNumber}};
constexpr Key kStepsKeys[] = {
    {"origin", kRequired, kPair},
    {"direction", kRequired, kPair},
    {"rise", kRequired, kNumber},
    {"run", kRequired, kNumber},
    {"count", kRequired, type::Integer(1, 1000000, "an integer from 1 to 1000000")},
    {"height", kOptional, kNumber}};
constexpr Key kBoxKeys[] = {{"min", kRequired, kPair},
                            {"max", kRequired, kPair},
                            {"top", kRequired, kNumber},
                            {"height", kOptional, kNumber}};

std::size_t U(std::int64_t i) { return static_cast<std::size_t>(i); }

[[noreturn]] void Bad(const std::string& source, const std::string& message) {
  throw InputError(source, 0, 0, message);
}

void Unit(const json_text::Object& o, std::array<double, 2> d, double out[2]) {
  const double n = std::hypot(d[0], d[1]);
  if (!(n > 0) || !std::isfinite(n)) {
    o.Get("direction").Fail("expected a non-zero direction [du, dv]");
  }
  out[0] = d[0] / n;
  out[1] = d[1] / n;
}

// ---- PGM ----

// Skips white space and '#' comments (to the end of the line) of a PNM header.
void SkipSpace(std::string_view b, std::size_t* i) {
  while (*i < b.size()) {
    const char c = b[*i];
    if (c == '#') {
      while (*i < b.size() && b[*i] != '\n' && b[*i] != '\r') ++*i;
    } else if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f') {
      ++*i;
    } else {
      return;
    }
  }
}

std::int64_t HeaderNumber(std::string_view b, std::size_t* i, const std::string& source,
                          const char* what) {
  SkipSpace(b, i);
  std::int64_t v = 0;
  const std::size_t start = *i;
  while (*i < b.size() && b[*i] >= '0' && b[*i] <= '9' && v < 100000000) {
    v = v * 10 + (b[*i] - '0');
    ++*i;
  }
  if (*i == start) Bad(source, fmt::format("PGM header: expected the {} (a number)", what));
  return v;
}

void CheckSize(std::int64_t w, std::int64_t h, const std::string& source) {
  if (w < 1 || h < 1 || w * h > kMaxSamples) {
    Bad(source, fmt::format("image size {} x {}: expected 1 to {} samples", w, h, kMaxSamples));
  }
}

// ---- PNG ----

std::uint32_t Be32(std::string_view b, std::size_t i) {
  return (std::uint32_t{static_cast<unsigned char>(b[i])} << 24) |
         (std::uint32_t{static_cast<unsigned char>(b[i + 1])} << 16) |
         (std::uint32_t{static_cast<unsigned char>(b[i + 2])} << 8) |
         std::uint32_t{static_cast<unsigned char>(b[i + 3])};
}

constexpr std::string_view kPngSignature = "\x89PNG\r\n\x1a\n";

int Paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// ---- Sampling ----

// Bilinear sample and its gradient (per cell) of the map at fractional (x, y) in samples.
void Bilinear(const HeightMap& m, double x, double y, double* h, double* dx, double* dy) {
  const bool clamp_x = x <= 0 || x >= m.width - 1, clamp_y = y <= 0 || y >= m.height - 1;
  x = std::clamp(x, 0.0, static_cast<double>(m.width - 1));
  y = std::clamp(y, 0.0, static_cast<double>(m.height - 1));
  const int i0 = std::min(static_cast<int>(std::floor(x)), std::max(0, m.width - 2));
  const int j0 = std::min(static_cast<int>(std::floor(y)), std::max(0, m.height - 2));
  const int i1 = std::min(i0 + 1, m.width - 1), j1 = std::min(j0 + 1, m.height - 1);
  const double tx = x - i0, ty = y - j0;
  auto at = [&](int i, int j) { return m.values[U(std::int64_t{j} * m.width + i)]; };
  const double h00 = at(i0, j0), h10 = at(i1, j0), h01 = at(i0, j1), h11 = at(i1, j1);
  *h = (1 - ty) * ((1 - tx) * h00 + tx * h10) + ty * ((1 - tx) * h01 + tx * h11);
  *dx = clamp_x ? 0.0 : (1 - ty) * (h10 - h00) + ty * (h11 - h01);
  *dy = clamp_y ? 0.0 : (1 - tx) * (h01 - h00) + tx * (h11 - h10);
}

}  // namespace

HeightMap DecodePgm(std::string_view b, const std::string& source) {
  if (b.size() < 2 || b[0] != 'P' || b[1] != '5') {
    Bad(source, "expected a binary PGM image (magic number P5)");
  }
  std::size_t i = 2;
  const std::int64_t w = HeaderNumber(b, &i, source, "width");
  const std::int64_t h = HeaderNumber(b, &i, source, "height");
  const std::int64_t maxval = HeaderNumber(b, &i, source, "maximum value");
  if (maxval < 1 || maxval > 65535) {
    Bad(source, fmt::format("PGM maximum value {}: expected 1 to 65535", maxval));
  }
  CheckSize(w, h, source);
  if (i >= b.size() || !(b[i] == ' ' || b[i] == '\t' || b[i] == '\n' || b[i] == '\r' ||
                         b[i] == '\v' || b[i] == '\f')) {
    Bad(source, "PGM header: expected one white-space byte after the maximum value");
  }
  ++i;
  const std::int64_t bytes = maxval > 255 ? 2 : 1;
  const std::int64_t need = w * h * bytes;
  const std::int64_t have = static_cast<std::int64_t>(b.size() - i);
  if (have != need) {
    Bad(source, fmt::format("PGM data: expected {} bytes for {} x {} samples of {} bit, found {}",
                            need, w, h, 8 * bytes, have));
  }
  HeightMap m;
  m.width = static_cast<int>(w);
  m.height = static_cast<int>(h);
  m.max_value = static_cast<int>(maxval);
  m.values.resize(U(w * h));
  for (std::int64_t k = 0; k < w * h; ++k) {
    const auto* p = reinterpret_cast<const unsigned char*>(b.data() + i + U(k * bytes));
    const int v = bytes == 2 ? (p[0] << 8) | p[1] : p[0];
    if (v > maxval) {
      Bad(source, fmt::format("PGM sample {} (column {}, row {}) = {} exceeds the maximum value {}",
                              k, k % w, k / w, v, maxval));
    }
    m.values[U(k)] = v;
  }
  return m;
}

HeightMap DecodePng(std::string_view b, const std::string& source) {
  if (!b.starts_with(kPngSignature)) Bad(source, "expected a PNG image (signature)");
  std::size_t i = kPngSignature.size();
  std::int64_t w = 0, h = 0;
  int depth = 0;
  bool header = false, end = false;
  std::string idat;
  while (!end) {
    if (b.size() - i < 12) Bad(source, fmt::format("PNG: truncated chunk at byte {}", i));
    const std::uint32_t len = Be32(b, i);
    const std::string_view kind = b.substr(i + 4, 4);
    if (len > b.size() - i - 12) {
      Bad(source, fmt::format("PNG: chunk {} at byte {} runs past the end of the file",
                              std::string(kind), i));
    }
    const std::string_view data = b.substr(i + 8, len);
    const auto crc = static_cast<std::uint32_t>(
        crc32(0, reinterpret_cast<const Bytef*>(b.data() + i + 4), static_cast<uInt>(len + 4)));
    if (crc != Be32(b, i + 8 + len)) {
      Bad(source, fmt::format("PNG: chunk {} at byte {}: CRC mismatch", std::string(kind), i));
    }
    if (!header && kind != "IHDR") Bad(source, "PNG: expected the IHDR chunk first");
    if (kind == "IHDR") {
      if (len != 13) Bad(source, "PNG: IHDR: expected 13 bytes");
      w = Be32(data, 0);
      h = Be32(data, 4);
      depth = static_cast<unsigned char>(data[8]);
      const int colour = static_cast<unsigned char>(data[9]);
      if (colour != 0) {
        Bad(source, fmt::format("PNG: colour type {}: expected 0 (grayscale, no alpha)", colour));
      }
      if (depth != 8 && depth != 16) {
        Bad(source, fmt::format("PNG: bit depth {}: expected 8 or 16", depth));
      }
      if (data[10] != 0 || data[11] != 0) Bad(source, "PNG: unknown compression or filter method");
      if (data[12] != 0) Bad(source, "PNG: interlaced (Adam7) images are not supported");
      CheckSize(w, h, source);
      header = true;
    } else if (kind == "IDAT") {
      idat.append(data);
    } else if (kind == "IEND") {
      end = true;
    }
    i += 12 + len;
  }
  const std::int64_t bpp = depth / 8;
  const std::int64_t stride = w * bpp;
  const std::int64_t raw_size = h * (stride + 1);
  std::string raw(U(raw_size), '\0');
  z_stream z{};
  if (inflateInit(&z) != Z_OK) throw ResourceError(source + ": error: zlib inflateInit failed");
  z.next_in = reinterpret_cast<Bytef*>(idat.data());
  z.avail_in = static_cast<uInt>(idat.size());
  z.next_out = reinterpret_cast<Bytef*>(raw.data());
  z.avail_out = static_cast<uInt>(raw.size());
  const int rc = inflate(&z, Z_FINISH);
  const std::uint64_t produced = z.total_out;
  inflateEnd(&z);
  if (rc != Z_STREAM_END || produced != static_cast<std::uint64_t>(raw_size)) {
    Bad(source, fmt::format("PNG: image data: expected {} bytes after inflating, {}", raw_size,
                            rc == Z_STREAM_END ? fmt::format("found {}", produced)
                                               : std::string("the stream is damaged or longer")));
  }
  // Unfilter in place (PNG filter types 0-4 per scanline; bpp bytes per pixel).
  auto* p = reinterpret_cast<unsigned char*>(raw.data());
  for (std::int64_t y = 0; y < h; ++y) {
    unsigned char* line = p + U(y * (stride + 1));
    const int filter = line[0];
    unsigned char* cur = line + 1;
    const unsigned char* prev = y > 0 ? p + U((y - 1) * (stride + 1)) + 1 : nullptr;
    if (filter > 4) Bad(source, fmt::format("PNG: row {}: unknown filter type {}", y, filter));
    for (std::int64_t x = 0; x < stride; ++x) {
      const int a = x >= bpp ? cur[x - bpp] : 0;
      const int up = prev ? prev[x] : 0;
      const int c = prev && x >= bpp ? prev[x - bpp] : 0;
      int add = 0;
      if (filter == 1) add = a;
      if (filter == 2) add = up;
      if (filter == 3) add = (a + up) / 2;
      if (filter == 4) add = Paeth(a, up, c);
      cur[x] = static_cast<unsigned char>((cur[x] + add) & 0xFF);
    }
  }
  HeightMap m;
  m.width = static_cast<int>(w);
  m.height = static_cast<int>(h);
  m.max_value = depth == 16 ? 65535 : 255;
  m.values.resize(U(w * h));
  for (std::int64_t y = 0; y < h; ++y) {
    const unsigned char* row = p + U(y * (stride + 1)) + 1;
    for (std::int64_t x = 0; x < w; ++x) {
      m.values[U(y * w + x)] = bpp == 2 ? (row[2 * x] << 8) | row[2 * x + 1] : row[x];
    }
  }
  return m;
}

HeightMap DecodeImage(std::string_view bytes, const std::string& source) {
  if (bytes.starts_with("P5")) return DecodePgm(bytes, source);
  if (bytes.starts_with(kPngSignature)) return DecodePng(bytes, source);
  Bad(source, "expected a height map image: binary PGM (P5) or PNG");
}

double Terrain::Height(double u, double v) const {
  switch (form) {
    case Form::kHeightMap: {
      double h = 0, dx = 0, dy = 0;
      Bilinear(map, (u - origin[0]) / cell_size, (v - origin[1]) / cell_size, &h, &dx, &dy);
      return height_offset + height_scale * h;
    }
    case Form::kSlope:
      return height + slope * ((u - origin[0]) * direction[0] + (v - origin[1]) * direction[1]);
    case Form::kSteps: {
      const double s = (u - origin[0]) * direction[0] + (v - origin[1]) * direction[1];
      if (s < 0) return height;
      return height + rise * std::min(static_cast<double>(count), std::floor(s / run) + 1);
    }
    case Form::kBox:
      return u >= box_min[0] && u <= box_max[0] && v >= box_min[1] && v <= box_max[1] ? top
                                                                                      : height;
  }
  return height;
}

std::array<double, 2> Terrain::Gradient(double u, double v) const {
  if (form == Form::kHeightMap) {
    double h = 0, dx = 0, dy = 0;
    Bilinear(map, (u - origin[0]) / cell_size, (v - origin[1]) / cell_size, &h, &dx, &dy);
    return {height_scale * dx / cell_size, height_scale * dy / cell_size};
  }
  if (form == Form::kSlope) return {slope * direction[0], slope * direction[1]};
  return {0, 0};
}

Axes AxesFor(const Vec3& up) {
  Axes a;
  a.up = up;
  int axis = 0;
  up.cwiseAbs().maxCoeff(&axis);
  a.u = axis == 0 ? 1 : 0;
  a.v = axis == 2 ? 1 : 2;
  return a;
}

double HeightUnder(const Terrain& t, const Axes& a, const Vec3& p) {
  return t.Height(p[a.u], p[a.v]);
}

Vec3 NormalUnder(const Terrain& t, const Axes& a, const Vec3& p) {
  const std::array<double, 2> g = t.Gradient(p[a.u], p[a.v]);
  // The surface x(u, v) = u e_u + v e_v + h(u, v) up; its upward normal is up - g0 e_u - g1 e_v
  // (for a negative up axis, e_u and e_v are mirrored along with it, which the sign of up covers).
  Vec3 n = a.up;
  Vec3 eu = Vec3::Zero(), ev = Vec3::Zero();
  eu[a.u] = 1;
  ev[a.v] = 1;
  n -= g[0] * eu + g[1] * ev;
  return n.normalized();
}

std::string MapPath(const std::string& source, const std::string& name) {
  if (name.starts_with('/')) return name;
  const std::size_t slash = source.rfind('/');
  if (slash == std::string::npos) return name;
  return source.substr(0, slash + 1) + name;
}

Terrain Parse(std::string_view text, const std::string& source, const FileReader& read) {
  const json_text::Document doc = json_text::ParseJsonText(text, source);
  const json_text::Value top(doc);
  const json_text::Object o = top.AsObject(kFileKeys);
  int forms = 0;
  for (const char* k : {"height_map", "slope", "steps", "box"}) forms += o.Has(k) ? 1 : 0;
  if (forms != 1) {
    o.Fail(fmt::format("expected exactly one of height_map, slope, steps and box, found {}",
                       forms == 0 ? "none" : std::to_string(forms)));
  }
  Terrain t;
  const bool map = o.Has("height_map");
  for (const char* k : {"origin", "cell_size", "height_scale", "height_offset"}) {
    if (!map && o.Has(k)) o.Get(k).Fail("only allowed with height_map");
  }
  if (map) {
    t.form = Form::kHeightMap;
    const std::array<double, 2> origin = o.Numbers<2>("origin");
    t.origin[0] = origin[0];
    t.origin[1] = origin[1];
    t.cell_size = o.Number("cell_size");
    if (!(t.cell_size > 0)) {
      o.Get("cell_size").FailExpected("a number > 0");
    }
    if (o.Has("height_scale")) t.height_scale = o.Number("height_scale");
    if (o.Has("height_offset")) t.height_offset = o.Number("height_offset");
    const std::string name = o.String("height_map");
    if (name.empty()) o.Get("height_map").FailExpected("a file name (PGM or PNG)");
    t.map_path = MapPath(source, name);
    t.map = DecodeImage(read(t.map_path), t.map_path);
  } else if (o.Has("slope")) {
    t.form = Form::kSlope;
    const json_text::Object s = o.Get("slope").AsObject(kSlopeKeys);
    const auto origin = s.Numbers<2>("origin");
    t.origin[0] = origin[0];
    t.origin[1] = origin[1];
    Unit(s, s.Numbers<2>("direction"), t.direction);
    const double a = s.Number("angle_deg");
    if (!(std::abs(a) < 90)) s.Get("angle_deg").FailExpected("an angle in (-90, 90) degrees");
    t.slope = std::tan(a * kDegToRad);
    if (s.Has("height")) t.height = s.Number("height");
  } else if (o.Has("steps")) {
    t.form = Form::kSteps;
    const json_text::Object s = o.Get("steps").AsObject(kStepsKeys);
    const auto origin = s.Numbers<2>("origin");
    t.origin[0] = origin[0];
    t.origin[1] = origin[1];
    Unit(s, s.Numbers<2>("direction"), t.direction);
    t.rise = s.Number("rise");
    t.run = s.Number("run");
    if (!(t.run > 0)) s.Get("run").FailExpected("a number > 0");
    t.count = static_cast<int>(s.Integer("count"));
    if (s.Has("height")) t.height = s.Number("height");
  } else {
    t.form = Form::kBox;
    const json_text::Object s = o.Get("box").AsObject(kBoxKeys);
    const auto lo = s.Numbers<2>("min"), hi = s.Numbers<2>("max");
    if (!(lo[0] <= hi[0] && lo[1] <= hi[1])) s.Get("max").FailExpected("a corner >= min");
    t.box_min[0] = lo[0];
    t.box_min[1] = lo[1];
    t.box_max[0] = hi[0];
    t.box_max[1] = hi[1];
    t.top = s.Number("top");
    if (s.Has("height")) t.height = s.Number("height");
  }
  return t;
}

}  // namespace mwarp::ground
