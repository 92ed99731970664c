#include "ground/ground.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace mwarp::ground {
namespace {

// Sampling is a few multiplications and additions of values below 1e4: rounding ~1e-12.
constexpr double kTol = 1e-12;

// A reader over an in-memory table of files; a name it lacks is an IoError, like the disk's.
FileReader Files(std::map<std::string, std::string> files) {
  return [files](const std::string& path) {
    const auto it = files.find(path);
    if (it == files.end()) throw IoError(path + ": error: cannot open: No such file");
    return it->second;
  };
}

std::string Pgm8(int w, int h, const std::vector<int>& v, const std::string& header_extra = "") {
  std::string s = "P5\n# made by terrain_test\n" + std::to_string(w) + " " + std::to_string(h) +
                  header_extra + "\n255\n";
  for (int x : v) s += static_cast<char>(x);
  return s;
}

void Be32(std::string* s, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) *s += static_cast<char>((v >> shift) & 0xFF);
}

void Chunk(std::string* png, const std::string& type, const std::string& data) {
  Be32(png, static_cast<std::uint32_t>(data.size()));
  const std::string body = type + data;
  *png += body;
  Be32(png, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()),
                                             static_cast<uInt>(body.size()))));
}

// Chunks written between IHDR and IDAT: (type, data).
using Chunks = std::vector<std::pair<std::string, std::string>>;

// A PNG from already-filtered scanlines (each row: filter byte + data; for an interlaced image the
// rows of the seven passes one after the other), grayscale unless `colour` says otherwise.
std::string Png(std::uint32_t w, std::uint32_t h, int depth, const std::string& scanlines,
                int colour = 0, int interlace = 0, const Chunks& before_idat = {}) {
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  Be32(&ihdr, w);
  Be32(&ihdr, h);
  ihdr += static_cast<char>(depth);
  ihdr += static_cast<char>(colour);
  ihdr += std::string(2, '\0');
  ihdr += static_cast<char>(interlace);
  Chunk(&png, "IHDR", ihdr);
  for (const auto& [type, data] : before_idat) Chunk(&png, type, data);
  uLongf size = compressBound(static_cast<uLong>(scanlines.size()));
  std::string z(size, '\0');
  compress(reinterpret_cast<Bytef*>(z.data()), &size,
           reinterpret_cast<const Bytef*>(scanlines.data()), static_cast<uLong>(scanlines.size()));
  z.resize(size);
  Chunk(&png, "IDAT", z.substr(0, z.size() / 2));  // split over two IDAT chunks
  Chunk(&png, "IDAT", z.substr(z.size() / 2));
  Chunk(&png, "IEND", "");
  return png;
}

std::string Bytes(std::initializer_list<int> v) {
  std::string s;
  for (int x : v) s += static_cast<char>(x);
  return s;
}

// Samples of one row packed at `depth` bits (big-endian, the first sample in the high bits), after
// a filter byte 0 (None).
std::string Row(const std::vector<int>& samples, int depth) {
  std::string row(1, '\0');
  if (depth == 16) {
    for (int v : samples) row += Bytes({v >> 8, v & 0xFF});
    return row;
  }
  int bits = 0, byte = 0;
  for (int v : samples) {
    byte = (byte << depth) | v;
    bits += depth;
    if (bits == 8) {
      row += static_cast<char>(byte);
      bits = byte = 0;
    }
  }
  if (bits > 0) row += static_cast<char>(byte << (8 - bits));
  return row;
}

// The scanlines of a w x h image of `values` (row-major): plain, or in the seven passes of Adam7
// (PNG specification 8.2: pass p takes the pixels at x0 + k dx, y0 + l dy; an empty pass has no
// rows).
std::string Scanlines(int w, int h, int depth, const std::vector<int>& values, bool adam7) {
  std::string out;
  if (!adam7) {
    for (int y = 0; y < h; ++y) {
      out += Row(std::vector<int>(values.begin() + y * w, values.begin() + (y + 1) * w), depth);
    }
    return out;
  }
  static constexpr int kPass[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                      {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
  for (const auto& [x0, y0, dx, dy] : kPass) {
    if (x0 >= w) continue;
    for (int y = y0; y < h; y += dy) {
      std::vector<int> row;
      for (int x = x0; x < w; x += dx) row.push_back(values[static_cast<std::size_t>(y * w + x)]);
      out += Row(row, depth);
    }
  }
  return out;
}

// The samples a map holds (HeightMap::values: 16-bit integers).
std::vector<std::uint16_t> Samples(const std::vector<int>& v) {
  std::vector<std::uint16_t> out;
  for (int x : v) out.push_back(static_cast<std::uint16_t>(x));
  return out;
}

TEST(TerrainMap, Pgm8BitSamplesAtTheirPositions) {
  // 3 x 2 samples: row 0 = 10 20 40, row 1 = 30 50 80.
  const HeightMap m = DecodePgm(Pgm8(3, 2, {10, 20, 40, 30, 50, 80}), "m.pgm");
  ASSERT_EQ(m.width, 3);
  ASSERT_EQ(m.height, 2);
  EXPECT_EQ(m.values, (std::vector<std::uint16_t>{10, 20, 40, 30, 50, 80}));
  const Terrain t = Parse(
      R"({"version": 1, "height_map": "m.pgm", "origin": [100, -50], "cell_size": 2,
          "height_scale": 0.5, "height_offset": -3})",
      "dir/t.json", Files({{"dir/m.pgm", Pgm8(3, 2, {10, 20, 40, 30, 50, 80})}}));
  EXPECT_EQ(t.map_path, "dir/m.pgm");
  // Sample (i, j) at origin + (i, j) x 2: -3 + 0.5 x value.
  EXPECT_NEAR(t.Height(100, -50), -3 + 5, kTol);
  EXPECT_NEAR(t.Height(104, -50), -3 + 20, kTol);
  EXPECT_NEAR(t.Height(102, -48), -3 + 25, kTol);
  // Bilinear: the centre of cell (0, 0) is the mean of 10 20 30 50 = 27.5 -> 10.75.
  EXPECT_NEAR(t.Height(101, -49), -3 + 0.5 * 27.5, kTol);
  // A quarter into cell (1, 0) along u, half along v: row 0 at 25, row 1 at 57.5, mean 41.25.
  EXPECT_NEAR(t.Height(102.5, -49), -3 + 0.5 * 41.25, kTol);
  // Beyond the map: the edge value (clamped position).
  EXPECT_NEAR(t.Height(0, -1000), -3 + 5, kTol);
  EXPECT_NEAR(t.Height(1000, 1000), -3 + 40, kTol);
  EXPECT_NEAR(t.Height(1000, -49), -3 + 0.5 * 60, kTol);
  // Gradient in cell (0, 0) at its centre: du = ((20-10) + (50-30)) / 2 = 15 per sample,
  // x 0.5 / 2 = 3.75; dv = ((30-10) + (50-20)) / 2 = 25 -> 6.25.
  const auto g = t.Gradient(101, -49);
  EXPECT_NEAR(g[0], 3.75, kTol);
  EXPECT_NEAR(g[1], 6.25, kTol);
  // Beyond the edge along u: no slope along u; along v the edge column's own.
  const auto e = t.Gradient(1000, -49);
  EXPECT_EQ(e[0], 0.0);
  EXPECT_NEAR(e[1], 0.5 * (80 - 40) / 2, kTol);
}

TEST(TerrainMap, Pgm16BitIsBigEndian) {
  std::string s = "P5 2 1 65535\n";
  s += Bytes({0x01, 0x02, 0xFF, 0xFE});
  const HeightMap m = DecodePgm(s, "m.pgm");
  EXPECT_EQ(m.values, (std::vector<std::uint16_t>{258, 65534}));
  EXPECT_EQ(m.max_value, 65535);
}

TEST(TerrainMap, PngGrayscale8And16BitWithEveryFilter) {
  // 3 x 5, 8-bit: the same values 10 20 40 / 30 50 80 / ... written with filters 0, 1, 2, 3, 4.
  // Row values: r0 = 10 20 40; r1 = 30 50 80; r2 = 31 52 90; r3 = 0 255 7; r4 = 100 90 80.
  std::string lines;
  lines += Bytes({0, 10, 20, 40});                                     // None
  lines += Bytes({1, 30, 20, 30});                                     // Sub: 30, 30+20, 50+30
  lines += Bytes({2, 1, 2, 10});                                       // Up: 30+1, 50+2, 80+10
  lines += Bytes({3, (0 - 15) & 0xFF, 255 - 26, 7 - (255 + 90) / 2});  // Average: a=left, b=up
  // Paeth: predictor per byte from left a, up b, upper-left c.
  //  x0: a=0 b=0 c=0 -> 0: 100; x1: a=100 b=255 c=0, p=355, pa=255 pb=100 pc=355 -> b=255:
  //  90-255; x2: a=90 b=7 c=255, p=-158, pa=248 pb=165 pc=413 -> b=7: 80-7.
  lines += Bytes({4, 100, (90 - 255) & 0xFF, 80 - 7});
  const HeightMap m = DecodePng(Png(3, 5, 8, lines), "m.png");
  EXPECT_EQ(m.values, (std::vector<std::uint16_t>{10, 20, 40, 30, 50, 80, 31, 52, 90, 0, 255, 7,
                                                  100, 90, 80}));
  // 16-bit, 2 x 2, Sub filter on row 1 works bytewise with 2 bytes per pixel.
  std::string l16 = Bytes({0, 0x12, 0x34, 0xAB, 0xCD});
  l16 += Bytes({1, 0x00, 0x01, 0x00, 0x02});  // 0x0001, then 0x0001 + 0x0002 (bytes: 00+00, 02+01)
  const HeightMap m16 = DecodePng(Png(2, 2, 16, l16), "m16.png");
  EXPECT_EQ(m16.values, (std::vector<std::uint16_t>{0x1234, 0xABCD, 0x0001, 0x0003}));
  EXPECT_EQ(DecodeImage(Png(2, 2, 16, l16), "x").values, m16.values);
}

TEST(TerrainMap, ImageErrorsNameTheFileAndTheProblem) {
  auto message = [](const std::string& bytes) {
    try {
      DecodeImage(bytes, "bad.img");
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "bad.img");
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("P2 1 1 255 7").find("binary PGM (P5) or PNG"), std::string::npos);
  EXPECT_NE(message("P5 2 2 255\n" + Bytes({1, 2, 3})).find("expected 4 bytes"), std::string::npos);
  EXPECT_NE(message("P5 1 1 100\n" + Bytes({101})).find("exceeds the maximum value 100"),
            std::string::npos);
  EXPECT_NE(message("P5 0 1 255\n").find("image size 0 x 1"), std::string::npos);
  EXPECT_NE(message("P5 x").find("expected the width"), std::string::npos);
  // Colour and alpha: RGB, palette, gray + alpha, RGBA.
  for (int colour : {2, 3, 4, 6}) {
    EXPECT_NE(message(Png(1, 1, 8, Bytes({0, 7, 7, 7, 7}), colour))
                  .find("PNG: colour type " + std::to_string(colour) +
                        ": expected 0 (grayscale, no alpha)"),
              std::string::npos);
  }
  EXPECT_NE(message(Png(1, 1, 3, Bytes({0, 7}))).find("bit depth 3: expected 1, 2, 4, 8 or 16"),
            std::string::npos);
  // What libpng finds, in its words after "PNG: ": damage to the header, the data or an
  // ancillary chunk, too little or too much image data, a bad filter type.
  std::string crc = Png(1, 1, 8, Bytes({0, 7}));
  crc[29] ^= 1;  // IHDR's CRC (a changed field could fail the size or colour checks first)
  EXPECT_NE(message(crc).find("PNG: IHDR: CRC error"), std::string::npos);
  std::string text = Png(1, 1, 8, Bytes({0, 7}), 0, 0, {{"tEXt", std::string("k\0v", 3)}});
  text[41] ^= 1;  // inside tEXt's data
  EXPECT_NE(message(text).find("PNG: tEXt: CRC error"), std::string::npos);
  EXPECT_NE(message(Png(2, 1, 8, Bytes({0, 7}))).find("PNG: Not enough image data"),
            std::string::npos);
  EXPECT_NE(message(Png(1, 1, 8, Bytes({0, 7, 0, 7}))).find("PNG: IDAT: Too much image data"),
            std::string::npos);
  EXPECT_NE(message(Png(1, 1, 8, Bytes({9, 7}))).find("PNG: bad adaptive filter value"),
            std::string::npos);
  // The chunk framing, read before libpng.
  const std::string good = Png(1, 1, 8, Bytes({0, 7}));
  EXPECT_NE(message(good.substr(0, good.size() - 5)).find("PNG: truncated chunk at byte"),
            std::string::npos);
  EXPECT_NE(message(good.substr(0, 45)).find("PNG: chunk IDAT at byte 33 runs past the end"),
            std::string::npos);
  EXPECT_NE(message(good.substr(0, 8) + good.substr(33)).find("PNG: expected the IHDR chunk first"),
            std::string::npos);
}

TEST(TerrainMap, PngSizeIsCheckedBeforeAnythingIsAllocated) {
  auto message = [](std::uint32_t w, std::uint32_t h) {
    try {
      DecodePng(Png(w, h, 16, Bytes({0, 0, 7})), "big.png");  // one sample of data
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // The largest header a PNG can hold: width x height overflows 64-bit signed arithmetic.
  EXPECT_EQ(message(4294967295u, 4294967295u),
            "big.png: error: image size 4294967295 x 4294967295: expected 1 to 67108864 samples");
  EXPECT_EQ(message(8193, 8192),
            "big.png: error: image size 8193 x 8192: expected 1 to 67108864 samples");
  EXPECT_EQ(message(0, 1), "big.png: error: image size 0 x 1: expected 1 to 67108864 samples");
  EXPECT_EQ(message(1000001, 1),
            "big.png: error: PNG: image size 1000001 x 1: expected at most 1000000 columns and "
            "1000000 rows (the limit of libpng)");
  // Within both limits the header passes, but a few bytes of data cannot hold 2 MB of samples
  // (deflate's ratio is at most 1032:1): refused before libpng allocates for them.
  const std::string forged = message(1000000, 1);
  EXPECT_NE(forged.find("big.png: error: PNG: "), std::string::npos) << forged;
  EXPECT_NE(forged.find("bytes of image data (IDAT) cannot hold 1000000 x 1 samples of 16 bit "
                        "(2000000 bytes; deflate compresses at most 1032:1)"),
            std::string::npos)
      << forged;
  EXPECT_NE(message(8192, 8192).find("cannot hold 8192 x 8192 samples"), std::string::npos);
  // Data that could hold the samples: the missing data is what is wrong (libpng's words).
  EXPECT_EQ(message(64, 64), "big.png: error: PNG: Not enough image data");
}

// A real map near the deflate bound: 1024 x 1024 zeros at 8 bits compress to about 1 KB, within
// 1032:1, and decode (the bound refuses only data that cannot hold the samples).
TEST(TerrainMap, PngHighlyCompressedMapIsAccepted) {
  const int w = 1024, h = 1024;
  const std::string lines(static_cast<std::size_t>((w + 1) * h), '\0');
  const HeightMap m = DecodePng(Png(w, h, 8, lines), "zeros.png");
  EXPECT_EQ(m.width, w);
  EXPECT_EQ(m.height, h);
  EXPECT_EQ(*std::max_element(m.values.begin(), m.values.end()), 0);
}

// Bit depths 1, 2 and 4: the raw integers 0 .. 2^depth - 1, interlaced (Adam7) or not.
TEST(TerrainMap, PngEveryGrayscaleDepthAndInterlacingGivesTheStoredIntegers) {
  std::mt19937 rng(20240620);
  for (int depth : {1, 2, 4, 8, 16}) {
    // Sizes with empty and partial Adam7 passes, and rows that end inside a byte.
    for (const auto& [w, h] :
         std::vector<std::pair<int, int>>{{1, 1}, {3, 2}, {5, 7}, {9, 9}, {17, 3}}) {
      std::vector<int> values(static_cast<std::size_t>(w * h));
      for (int& v : values) v = static_cast<int>(rng() % (1u << depth));
      for (bool adam7 : {false, true}) {
        SCOPED_TRACE("depth " + std::to_string(depth) + ", " + std::to_string(w) + " x " +
                     std::to_string(h) + (adam7 ? ", interlaced" : "") + ", seed 20240620");
        const HeightMap m =
            DecodePng(Png(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h), depth,
                          Scanlines(w, h, depth, values, adam7), 0, adam7 ? 1 : 0),
                      "m.png");
        EXPECT_EQ(m.width, w);
        EXPECT_EQ(m.height, h);
        EXPECT_EQ(m.max_value, (1 << depth) - 1);
        EXPECT_EQ(m.values, Samples(values));
      }
    }
  }
}

// Gamma, colour space and transparency chunks do not change a sample: every 8-bit value and a
// spread of 16-bit ones come back as stored (libpng's simplified reader would convert them).
TEST(TerrainMap, PngGammaColourSpaceAndTransparencyAreIgnored) {
  const std::string gamma_1 = Bytes({0, 1, 0x86, 0xA0});     // gAMA 1.0 (100000)
  const std::string gamma_srgb = Bytes({0, 0, 0xB1, 0x8F});  // gAMA 1/2.2 (45455)
  const std::string chrm(32, '\x01');
  const Chunks chunk_sets[] = {
      {},
      {{"gAMA", gamma_1}},
      {{"gAMA", gamma_srgb}, {"cHRM", chrm}},
      {{"sRGB", Bytes({0})}},
      {{"gAMA", gamma_1}, {"tRNS", Bytes({0, 0})}},
  };
  std::vector<int> all8(256);
  for (int v = 0; v < 256; ++v) all8[static_cast<std::size_t>(v)] = v;
  std::vector<int> spread16;
  for (int v = 0; v < 65536; v += 257) spread16.push_back(v);
  spread16.push_back(1);
  spread16.push_back(65534);
  for (const Chunks& chunks : chunk_sets) {
    SCOPED_TRACE(chunks.empty() ? std::string("no chunks") : chunks.front().first);
    const HeightMap m8 =
        DecodePng(Png(16, 16, 8, Scanlines(16, 16, 8, all8, false), 0, 0, chunks), "m.png");
    EXPECT_EQ(m8.values, Samples(all8));
    const int n = static_cast<int>(spread16.size());
    const HeightMap m16 = DecodePng(Png(static_cast<std::uint32_t>(n), 1, 16,
                                        Scanlines(n, 1, 16, spread16, true), 0, 1, chunks),
                                    "m.png");
    EXPECT_EQ(m16.values, Samples(spread16));
    EXPECT_EQ(m16.max_value, 65535);
  }
}

TEST(TerrainForms, SlopeStepsAndBox) {
  const FileReader none = Files({});
  const Terrain slope = Parse(
      R"({"version": 1, "slope": {"origin": [1, 2], "direction": [0, 2], "angle_deg": 10,
          "height": 5}})",
      "s.json", none);
  // 3 units along +v from the origin: 5 + 3 tan 10 deg.
  EXPECT_NEAR(slope.Height(7, 5), 5 + 3 * std::tan(10 * kDegToRad), kTol);
  EXPECT_NEAR(slope.Height(-100, 2), 5, kTol);  // across the slope: level
  const Axes y_up = AxesFor(Vec3::UnitY());
  EXPECT_EQ(y_up.u, 0);
  EXPECT_EQ(y_up.v, 2);
  // Normal of a 10-degree slope rising along +Z: (0, cos 10, -sin 10).
  const Vec3 n = NormalUnder(slope, y_up, Vec3(0, 0, 0));
  EXPECT_NEAR(n.y(), std::cos(10 * kDegToRad), kTol);
  EXPECT_NEAR(n.z(), -std::sin(10 * kDegToRad), kTol);
  EXPECT_NEAR(n.x(), 0, kTol);
  // A Z-up clip: u, v = X, Y and the height is z.
  const Axes z_up = AxesFor(Vec3::UnitZ());
  EXPECT_EQ(z_up.u, 0);
  EXPECT_EQ(z_up.v, 1);
  EXPECT_NEAR(HeightUnder(slope, z_up, Vec3(0, 5, -40)), 5 + 3 * std::tan(10 * kDegToRad), kTol);

  const Terrain steps = Parse(
      R"({"version": 1, "steps": {"origin": [0, 10], "direction": [0, 1], "rise": 15,
          "run": 30, "count": 3}})",
      "st.json", none);
  EXPECT_EQ(steps.Height(0, 9.99), 0);
  EXPECT_EQ(steps.Height(0, 10), 15);
  EXPECT_EQ(steps.Height(0, 39.9), 15);
  EXPECT_EQ(steps.Height(0, 40), 30);
  EXPECT_EQ(steps.Height(0, 75), 45);
  EXPECT_EQ(steps.Height(0, 1000), 45);  // count 3: the top stays
  EXPECT_EQ(NormalUnder(steps, y_up, Vec3(0, 0, 20)), Vec3::UnitY());

  const Terrain box = Parse(
      R"({"version": 1, "box": {"min": [-1, -1], "max": [1, 2], "top": 7, "height": -2},
          "note": "a crate"})",
      "b.json", none);
  EXPECT_EQ(box.Height(0, 0), 7);
  EXPECT_EQ(box.Height(1, 2), 7);
  EXPECT_EQ(box.Height(1.01, 0), -2);
}

TEST(TerrainJson, ErrorsNameTheJsonPath) {
  auto message = [](const std::string& text) {
    try {
      Parse(text, "t.json", Files({}));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"({"version": 1})")
                .find("expected exactly one of height_map, slope, steps "
                      "and box, found none"),
            std::string::npos);
  EXPECT_NE(message(R"({"version": 1, "box": {"min": [0, 0], "max": [1, 1], "top": 1},
                        "slope": {"origin": [0, 0], "direction": [1, 0], "angle_deg": 1}})")
                .find("found 2"),
            std::string::npos);
  EXPECT_NE(message(R"({"version": 2, "box": {}})").find("version"), std::string::npos);
  EXPECT_NE(message(R"({"version": 1, "height_map": "m.pgm", "origin": [0, 0], "cell_size": 0})")
                .find("cell_size: expected a number > 0, found 0"),
            std::string::npos);
  EXPECT_NE(
      message(R"({"version": 1, "height_map": "m.pgm", "cell_size": 1})").find("origin: missing"),
      std::string::npos);
  EXPECT_NE(message(R"({"version": 1, "slope": {"origin": [0, 0], "direction": [0, 0],
                        "angle_deg": 5}})")
                .find("slope.direction: expected a non-zero direction"),
            std::string::npos);
  EXPECT_NE(message(R"({"version": 1, "slope": {"origin": [0, 0], "direction": [1, 0],
                        "angle_deg": 90}})")
                .find("slope.angle_deg: expected an angle in (-90, 90) degrees"),
            std::string::npos);
  EXPECT_NE(message(R"({"version": 1, "steps": {"origin": [0, 0], "direction": [1, 0],
                        "rise": 1, "run": 1, "count": 0}})")
                .find("steps.count"),
            std::string::npos);
  EXPECT_NE(message(R"({"version": 1, "box": {"min": [0, 0], "max": [1, 1], "top": 1},
                        "cell_size": 3})")
                .find("cell_size: only allowed with height_map"),
            std::string::npos);
  EXPECT_NE(message(R"({"version": 1, "box": {"min": [0, 0], "max": [1, 1], "tops": 1}})")
                .find("box.tops: unknown key"),
            std::string::npos);
  // The height map's file: unreadable is an IoError; malformed names the image file.
  EXPECT_THROW(Parse(R"({"version": 1, "height_map": "gone.pgm", "origin": [0, 0],
                         "cell_size": 1})",
                     "t.json", Files({})),
               IoError);
  try {
    Parse(R"({"version": 1, "height_map": "m.pgm", "origin": [0, 0], "cell_size": 1})",
          "maps/t.json", Files({{"maps/m.pgm", "P6 1 1 255\n\x07"}}));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "maps/m.pgm");
  }
}

}  // namespace
}  // namespace mwarp::ground
