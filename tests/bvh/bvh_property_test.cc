// Property: Parse(Write(clip, v)).values == v exactly (bitwise, so -0.0 stays -0.0), for seeded
// random values of every kind: mocap-like angles, integers, huge and tiny magnitudes, subnormals,
// signed zeros and arbitrary finite bit patterns. Each case prints its seed on failure.
#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "support/clips.h"

namespace mwarp::bvh {
namespace {

double RandomValue(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> kind(0, 7);
  std::uniform_real_distribution<double> angle(-360.0, 360.0);
  switch (kind(rng)) {
    case 0:
      return angle(rng);
    case 1:  // a short decimal, as exporters write: 4 to 6 fraction digits
      return std::round(angle(rng) * 1e4) / 1e4;
    case 2:
      return static_cast<double>(std::uniform_int_distribution<int>(-1000, 1000)(rng));
    case 3:  // |angle| < 2^9, so 2^1014 keeps it below DBL_MAX
      return std::ldexp(angle(rng), std::uniform_int_distribution<int>(-1080, 1014)(rng));
    case 4:
      return std::uniform_int_distribution<int>(0, 1)(rng) ? 0.0 : -0.0;
    case 5:  // subnormal
      return std::numeric_limits<double>::denorm_min() *
             static_cast<double>(std::uniform_int_distribution<std::int64_t>(1, 1LL << 52)(rng));
    case 6: {  // any finite bit pattern
      for (;;) {
        const double d = std::bit_cast<double>(rng());
        if (std::isfinite(d)) return d;
      }
    }
    default:
      return std::nextafter(angle(rng), 0.0);
  }
}

bool BitwiseEqual(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void CheckRoundTrip(const Clip& clip, std::uint64_t seed, double change_probability) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution change(change_probability);
  std::vector<double> values = clip.values;
  for (double& v : values) {
    if (change(rng)) v = RandomValue(rng);
  }
  const std::string out = Write(clip, values);
  const Clip back = Parse(out, "written.bvh");
  ASSERT_TRUE(BitwiseEqual(back.values, values));
  EXPECT_EQ(back.num_frames, clip.num_frames);
  EXPECT_EQ(back.frame_time, clip.frame_time);
  // Writing the parsed values again is the identity on bytes.
  EXPECT_EQ(Write(back, back.values), out);
}

TEST(BvhProperty, WriteThenParseGivesTheSameDoubles) {
  // A small CRLF clip without a final newline and a tab-separated one, with every value changed,
  // and with a few values changed per line.
  const Clip crlf = testing::LoadMocap("pybvh_test2_yxz_crlf.bvh");
  const Clip tabs = testing::LoadMocap("bandai2_raise_up_right_hand_normal_001.bvh");
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    CheckRoundTrip(crlf, seed, 1.0);
    CheckRoundTrip(crlf, 100 + seed, 0.05);
    CheckRoundTrip(tabs, 200 + seed, 0.3);
  }
}

TEST(BvhProperty, ParserMatchesFromCharsOnRandomDecimals) {
  // The parser's fast path must round exactly as std::from_chars does. Random decimals of up to
  // 19 significant digits with exponents around the fast-path limits (|10^k| <= 1e22).
  std::mt19937_64 rng(42);
  std::string text =
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 0\n"
      "Frame Time: 1\n";
  std::vector<std::string> numbers;
  for (int i = 0; i < 20000; ++i) {
    std::string s;
    if (rng() % 2 == 0) s += '-';
    const int int_digits = std::uniform_int_distribution<int>(0, 10)(rng);
    const int frac_digits = std::uniform_int_distribution<int>(int_digits == 0 ? 1 : 0, 12)(rng);
    for (int d = 0; d < int_digits; ++d) s += static_cast<char>('0' + rng() % 10);
    if (frac_digits > 0) s += '.';
    for (int d = 0; d < frac_digits; ++d) s += static_cast<char>('0' + rng() % 10);
    if (rng() % 3 == 0) {
      s += 'e';
      s += std::to_string(std::uniform_int_distribution<int>(-30, 30)(rng));
    }
    numbers.push_back(s);
    text += s;
    text += '\n';
  }
  const Clip clip = Parse(text, "decimals.bvh");
  ASSERT_EQ(clip.values.size(), numbers.size());
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    double expected = 0.0;
    const std::string& s = numbers[i];
    std::from_chars(s.data(), s.data() + s.size(), expected);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(clip.values[i]), std::bit_cast<std::uint64_t>(expected))
        << s;
  }
  EXPECT_EQ(clip.num_frames, 20000);
  EXPECT_EQ(clip.warnings.size(), 1u);  // "Frames: 0" declared
}

}  // namespace
}  // namespace mwarp::bvh
