// Decoding height maps (ground::DecodeImage): a generated 4096 x 4096 terrain (a smooth relief plus
// a little noise, so that it compresses as a real map does) as 16-bit and 8-bit grayscale PNG, and
// as 16-bit PGM (no compression: the cost of turning samples into doubles alone), MB/s of samples
// (2 or 1 bytes each):
//
//   ground_bench --benchmark_min_time=1 --benchmark_repetitions=5
//                --benchmark_enable_random_interleaving=true
//                --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <png.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ground/ground.h"

namespace {

constexpr int kSide = 4096;

std::size_t At(int i, int j) {
  return static_cast<std::size_t>(j) * kSide + static_cast<std::size_t>(i);
}

// Sample (i, j) of the relief, 0 .. 65535.
std::uint16_t Relief(int i, int j) {
  const double h = 30000 + 12000 * std::sin(i / 310.0) * std::cos(j / 170.0) +
                   8000 * std::sin((i + 2 * j) / 900.0);
  const std::uint32_t noise =
      (static_cast<std::uint32_t>(i) * 2654435761u) ^ (static_cast<std::uint32_t>(j) * 40503u);
  return static_cast<std::uint16_t>(h + static_cast<double>(noise % 64));
}

// The map written by libpng (simplified API, default compression), `depth` 8 or 16.
std::string MakePng(int depth) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = kSide;
  image.height = kSide;
  image.format = depth == 16 ? PNG_FORMAT_LINEAR_Y : PNG_FORMAT_GRAY;
  std::vector<std::uint16_t> wide;
  std::vector<std::uint8_t> narrow;
  const void* pixels = nullptr;
  if (depth == 16) {
    wide.resize(At(0, kSide));
    for (int j = 0; j < kSide; ++j) {
      for (int i = 0; i < kSide; ++i) wide[At(i, j)] = Relief(i, j);
    }
    pixels = wide.data();
  } else {
    narrow.resize(At(0, kSide));
    for (int j = 0; j < kSide; ++j) {
      for (int i = 0; i < kSide; ++i) {
        narrow[At(i, j)] = static_cast<std::uint8_t>(Relief(i, j) >> 8);
      }
    }
    pixels = narrow.data();
  }
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&image, nullptr, &size, 0, pixels, 0, nullptr)) {
    std::fprintf(stderr, "ground_bench: %s\n", image.message);
    std::exit(1);
  }
  std::string png(size, '\0');
  if (!png_image_write_to_memory(&image, png.data(), &size, 0, pixels, 0, nullptr)) {
    std::fprintf(stderr, "ground_bench: %s\n", image.message);
    std::exit(1);
  }
  png.resize(size);
  return png;
}

std::string MakePgm16() {
  std::string pgm = "P5\n" + std::to_string(kSide) + " " + std::to_string(kSide) + "\n65535\n";
  pgm.reserve(pgm.size() + 2 * At(0, kSide));
  for (int j = 0; j < kSide; ++j) {
    for (int i = 0; i < kSide; ++i) {
      const std::uint16_t v = Relief(i, j);
      pgm += static_cast<char>(v >> 8);
      pgm += static_cast<char>(v & 0xFF);
    }
  }
  return pgm;
}

void Decode(benchmark::State& state, const std::string& bytes, int bytes_per_sample) {
  for (auto _ : state) {
    const mwarp::ground::HeightMap m = mwarp::ground::DecodeImage(bytes, "generated");
    benchmark::DoNotOptimize(m.values.data());
  }
  const double samples = double{kSide} * kSide * static_cast<double>(state.iterations());
  state.counters["MB_per_s"] =
      benchmark::Counter(samples * bytes_per_sample / 1e6, benchmark::Counter::kIsRate);
  state.counters["file_MB"] = static_cast<double>(bytes.size()) / 1e6;
}

void BM_DecodePng16(benchmark::State& state) {
  static const std::string png = MakePng(16);
  Decode(state, png, 2);
}
BENCHMARK(BM_DecodePng16)->Unit(benchmark::kMillisecond);

void BM_DecodePng8(benchmark::State& state) {
  static const std::string png = MakePng(8);
  Decode(state, png, 1);
}
BENCHMARK(BM_DecodePng8)->Unit(benchmark::kMillisecond);

void BM_DecodePgm16(benchmark::State& state) {
  static const std::string pgm = MakePgm16();
  Decode(state, pgm, 2);
}
BENCHMARK(BM_DecodePgm16)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
