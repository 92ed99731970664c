#include "ground/ground.h"

#include <fmt/format.h>
#include <png.h>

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

// Before any allocation. Each side is compared first, so the product cannot overflow (a PNG header
// may claim 4294967295 x 4294967295).
void CheckSize(std::int64_t w, std::int64_t h, const std::string& source) {
  if (w < 1 || h < 1 || w > kMaxSamples || h > kMaxSamples || w * h > kMaxSamples) {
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

// Ancillary chunks that libpng's simplified reader applies to the samples: gamma and colour space
// (gAMA, cHRM, sRGB, iCCP; cICP for later libpng versions) convert them, transparency (tRNS)
// composes them onto a background. A height map's samples are numbers, not light: these chunks
// are removed before libpng reads the file, so that it returns the samples as stored.
bool ChangesSamples(std::string_view type) {
  return type == "gAMA" || type == "cHRM" || type == "sRGB" || type == "iCCP" || type == "cICP" ||
         type == "tRNS";
}

// What DecodePng reads itself: the chunk framing (each chunk's length and type, from IHDR first
// to IEND; libpng checks the CRCs and the contents) and the IHDR fields it decides on.
struct PngLayout {
  std::int64_t width = 0, height = 0;
  int depth = 0, colour = 0;
  std::string without;  // the file without the chunks of ChangesSamples; empty when it has none
};

// Deflate's largest ratio of output to input (a 258-byte match in 1 or 2 bits, RFC 1951: the
// bound zlib's documentation gives is 1032:1), so IDAT chunks of n bytes in all decompress to at
// most about 1032 x n bytes. A file claiming more samples than its data can hold is refused before
// anything is allocated (a 70-byte PNG declaring 8192 x 8192 16-bit samples would otherwise cost
// 640 MB until libpng found the data missing).
inline constexpr std::int64_t kMaxDeflateRatio = 1032;

// The check of the IDAT total against the image's size: at least w x h x depth / 8
// bytes of samples must come out of `idat` compressed bytes (overflow-safe: each factor is
// bounded by CheckPngHeader, so the products fit in 64 bits).
void CheckPngData(const PngLayout& layout, std::int64_t idat, const std::string& source) {
  const std::int64_t sample_bytes = layout.width * layout.height * layout.depth / 8;
  if (sample_bytes > kMaxDeflateRatio * idat + 64) {
    Bad(source, fmt::format("PNG: {} bytes of image data (IDAT) cannot hold {} x {} samples of {} "
                            "bit ({} bytes; deflate compresses at most {}:1): truncated or forged",
                            idat, layout.width, layout.height, layout.depth, sample_bytes,
                            kMaxDeflateRatio));
  }
}

// The IHDR fields DecodePng accepts: grayscale of any bit depth, at most kMaxSamples samples and
// libpng's (compile-time) limit of columns and rows. Checked as IHDR is read, before any
// allocation.
void CheckPngHeader(const PngLayout& layout, const std::string& source) {
  if (layout.colour != 0) {
    Bad(source,
        fmt::format("PNG: colour type {}: expected 0 (grayscale, no alpha)", layout.colour));
  }
  const int depth = layout.depth;
  if (depth != 1 && depth != 2 && depth != 4 && depth != 8 && depth != 16) {
    Bad(source, fmt::format("PNG: bit depth {}: expected 1, 2, 4, 8 or 16", depth));
  }
  const std::int64_t w = layout.width, h = layout.height;
  CheckSize(w, h, source);
  if (w > PNG_USER_WIDTH_MAX || h > PNG_USER_HEIGHT_MAX) {
    Bad(source, fmt::format("PNG: image size {} x {}: expected at most {} columns and {} rows (the "
                            "limit of libpng)",
                            w, h, PNG_USER_WIDTH_MAX, PNG_USER_HEIGHT_MAX));
  }
}

PngLayout ReadPngLayout(std::string_view b, const std::string& source) {
  PngLayout layout;
  std::size_t i = kPngSignature.size();
  std::size_t copied = 0;  // b[0, copied) minus the removed chunks is in layout.without
  bool header = false, end = false, removed = false;
  std::int64_t idat = 0;  // bytes of image data, all IDAT chunks
  while (!end) {
    if (b.size() - i < 12) Bad(source, fmt::format("PNG: truncated chunk at byte {}", i));
    const std::uint32_t len = Be32(b, i);
    const std::string_view kind = b.substr(i + 4, 4);
    if (len > b.size() - i - 12) {
      Bad(source, fmt::format("PNG: chunk {} at byte {} runs past the end of the file",
                              std::string(kind), i));
    }
    if (!header) {
      if (kind != "IHDR") Bad(source, "PNG: expected the IHDR chunk first");
      if (len != 13) Bad(source, "PNG: IHDR: expected 13 bytes");
      layout.width = Be32(b, i + 8);
      layout.height = Be32(b, i + 12);
      layout.depth = static_cast<unsigned char>(b[i + 16]);
      layout.colour = static_cast<unsigned char>(b[i + 17]);
      CheckPngHeader(layout, source);
      header = true;
    }
    end = kind == "IEND";
    if (kind == "IDAT") idat += len;
    const std::size_t next = i + 12 + len;
    if (ChangesSamples(kind)) {
      layout.without.append(b.substr(copied, i - copied));
      copied = next;
      removed = true;
    }
    i = next;
  }
  if (removed) layout.without.append(b.substr(copied, i - copied));
  CheckPngData(layout, idat, source);
  return layout;
}

// A png_image that is freed however DecodePng leaves (libpng reports errors through its return
// values and image.message; nothing longjmps through C++ frames).
struct PngImage {
  png_image image{};
  PngImage() { image.version = PNG_IMAGE_VERSION; }
  PngImage(const PngImage&) = delete;
  PngImage& operator=(const PngImage&) = delete;
  ~PngImage() { png_image_free(&image); }
};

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
  auto at = [&](int i, int j) {
    return static_cast<double>(m.values[U(std::int64_t{j} * m.width + i)]);
  };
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
    m.values[U(k)] = static_cast<std::uint16_t>(v);
  }
  return m;
}

HeightMap DecodePng(std::string_view b, const std::string& source) {
  if (!b.starts_with(kPngSignature)) Bad(source, "expected a PNG image (signature)");
  const PngLayout layout = ReadPngLayout(b, source);  // checks the header (CheckPngHeader)
  const int depth = layout.depth;
  const std::int64_t w = layout.width, h = layout.height;
  const std::string_view file = layout.without.empty() ? b : std::string_view(layout.without);
  PngImage png;
  png_image& image = png.image;
  auto fail = [&] { Bad(source, std::string("PNG: ") + image.message); };
  if (!png_image_begin_read_from_memory(&image, file.data(), file.size())) fail();
  // Without the chunks of ChangesSamples libpng converts nothing: 16-bit samples are taken as
  // linear and given as they are (PNG_FORMAT_LINEAR_Y), 8-bit ones as sRGB and given as they are
  // (PNG_FORMAT_GRAY); 1-, 2- and 4-bit ones are scaled to 8 bits by repeating their bits
  // (v x 255 / (2^depth - 1)), which the division below undoes exactly.
  image.format = depth == 16 ? PNG_FORMAT_LINEAR_Y : PNG_FORMAT_GRAY;
  const std::size_t n = U(w * h);
  HeightMap m;
  m.width = static_cast<int>(w);
  m.height = static_cast<int>(h);
  m.max_value = (1 << depth) - 1;
  if (depth == 16) {
    m.values.resize(n);  // libpng writes the samples straight into the map
    if (!png_image_finish_read(&image, nullptr, m.values.data(), 0, nullptr)) fail();
  } else {
    std::vector<std::uint8_t> samples(n);
    if (!png_image_finish_read(&image, nullptr, samples.data(), 0, nullptr)) fail();
    const int scale = 255 / m.max_value;
    m.values.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      m.values[k] = static_cast<std::uint16_t>(samples[k] / scale);
    }
  }
  // A warning is damage libpng read past (a CRC error in an ancillary chunk, image data beyond
  // the last row): a height map that is not exactly what was written is refused.
  if (image.warning_or_error != 0) fail();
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
