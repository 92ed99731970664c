// The written number format (edit.h NumberFormat, bvh.h LineDecimals / RoundToDecimals): changed
// numbers keep their line's decimals, the report's errors are those of the written text (FK of
// the file read back gives the report's positions exactly), a key that the line's decimals would
// break takes more, and --numbers shortest writes the exact doubles.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "edit/edit.h"
#include "io/io.h"
#include "load/load.h"
#include "skeleton/skeleton.h"
#include "support/clips.h"
#include "support/paths.h"

namespace mwarp::edit {
namespace {

// Digits after the point of each number on frame f's line of `text`'s clip that differs from
// `original`'s token at the same place; -1 for a number without a point.
std::vector<int> ChangedTokenDecimals(const bvh::Clip& edited, const bvh::Clip& original, int f) {
  auto tokens = [](const bvh::Clip& c, int frame) {
    const bvh::LineSpan l = c.frame_lines[static_cast<std::size_t>(frame)];
    std::vector<std::string> out;
    std::string token;
    for (std::uint64_t i = l.begin; i <= l.end; ++i) {
      const char ch = i < l.end ? c.text[i] : ' ';
      if (ch == ' ' || ch == '\t' || ch == '\r') {
        if (!token.empty()) out.push_back(token);
        token.clear();
      } else {
        token += ch;
      }
    }
    return out;
  };
  const std::vector<std::string> a = tokens(edited, f), b = tokens(original, f);
  std::vector<int> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] == b[i]) continue;
    const std::size_t dot = a[i].find('.');
    out.push_back(dot == std::string::npos ? -1 : static_cast<int>(a[i].size() - dot - 1));
  }
  return out;
}

TEST(Numbers, LineDecimalsByHand) {
  const std::string head =
      "HIERARCHY\nROOT A\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n"
      "  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: 4\nFrame Time: 0.5\n";
  const bvh::Clip c = bvh::Parse(
      head + "1.500000 -0.25 3\n0 0 0\n1e-07 2.5 -0.000\n12.3456789 1.0E+2 7.\n", "d.bvh");
  EXPECT_EQ(bvh::LineDecimals(c, 0), 6);
  EXPECT_EQ(bvh::LineDecimals(c, 1), bvh::kShortest);  // integers say nothing of a precision
  EXPECT_EQ(bvh::LineDecimals(c, 2), 3);               // exponent forms are not counted
  EXPECT_EQ(bvh::LineDecimals(c, 3), 7);
}

// Rounding is the writer's own: the value is the decimal text of v with d decimals read back
// (also on the fast path's near-halves: 0.5 + k x 10^-d values are among the cases), the text of
// the rounded value reads back as it, and rounding again changes nothing (20,000 random values, 0
// to 17 decimals).
TEST(Numbers, RoundToDecimalsIsWhatTheWriterWrites) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> mantissa(-1, 1);
  for (int i = 0; i < 20000; ++i) {
    double v = mantissa(g) * std::pow(10.0, static_cast<double>(g() % 16) - 4);
    if (i % 4 == 0) v = (std::round(v * 1e3) + 0.5) / 1e3;  // a half at 3 decimals
    const int d = static_cast<int>(g() % 18);
    const double r = bvh::RoundToDecimals(v, d);
    EXPECT_EQ(bvh::RoundToDecimals(r, d), r) << v << " " << d;
    char text[64];
    // The decimal text of v itself, read back: what the rounding must give.
    const auto t = std::to_chars(text, text + sizeof text, v, std::chars_format::fixed, d);
    double want = 0;
    std::from_chars(text, t.ptr, want);
    EXPECT_EQ(r, want) << v << " " << d;
    const auto w = std::to_chars(text, text + sizeof text, r, std::chars_format::fixed, d);
    double back = 0;
    std::from_chars(text, w.ptr, back);
    EXPECT_EQ(back, r) << v << " " << d;
    EXPECT_LE(std::abs(r - v), 0.5 * std::pow(10.0, -d) * (1 + 1e-9) + std::abs(v) * 1e-15);
  }
  EXPECT_EQ(bvh::RoundToDecimals(1e300, 6), 1e300);  // no digits after the point: as it is
}

struct Edited {
  constraints::ConstraintSet set;
  Outcome outcome;
  bvh::Clip written;
};

Edited EditWith(const std::string& clip, const std::string& constraints, NumberFormat numbers) {
  Request r;
  r.clip = &testing::ClipAt(clip);
  r.clip_name = clip;
  r.constraints = constraints::Parse(constraints, "c.json");
  r.options.numbers = numbers;
  Edited e{r.constraints, edit::Run(r), {}};
  e.written = bvh::Parse(e.outcome.bvh.str(), "written.bvh");
  return e;
}

// FK of the file read back puts every effector exactly where the report says: the report measured
// the written numbers.
void ExpectReportIsTheWrittenFile(const Edited& e) {
  const skeleton::Skeleton s(e.written, skeleton::DetectPositionPolicy(e.written));
  const figure::RoleMap map = figure::DetectRoles(s);
  skeleton::Pose pose;
  for (const constraints::Constraint& c : e.set.constraints) {
    const report::ConstraintRecord& r =
        e.outcome.record.constraint_records[static_cast<std::size_t>(c.index)];
    const std::span<const double> frame = e.written.Frame(r.frame);
    skeleton::ComputePose(s, frame, &pose);
    const std::optional<figure::Role> role = constraints::EffectorRole(c.effector);
    const Vec3 at =
        role ? pose.p_world[static_cast<std::size_t>(map[*role])] : s.LocalTranslation(0, frame);
    EXPECT_EQ(at, r.achieved) << r.index;
  }
}

const std::string kWalk = testing::SourcePath("data/walk.bvh").string();
const std::string kExample =
    io::ReadWholeFile(testing::SourcePath("examples/constraints/reach_and_wave.json").string());

// data/walk.bvh is "%.6f": every changed number has 6 decimals, and every constraint is met as
// it is with the exact doubles.
TEST(Numbers, InputStyleKeepsTheLinesDecimals) {
  const Edited input = EditWith(kWalk, kExample, NumberFormat::kInput);
  const Edited shortest = EditWith(kWalk, kExample, NumberFormat::kShortest);
  const bvh::Clip original = load::ReadClip(kWalk);
  int changed = 0;
  for (int f = 0; f < original.num_frames; ++f) {
    for (int d : ChangedTokenDecimals(input.written, original, f)) {
      EXPECT_EQ(d, 6) << "frame " << f;
      ++changed;
    }
  }
  EXPECT_GT(changed, 500);
  EXPECT_EQ(input.outcome.unmet, shortest.outcome.unmet);
  EXPECT_EQ(input.outcome.exit, ExitCode::kOk);
  ExpectReportIsTheWrittenFile(input);
  ExpectReportIsTheWrittenFile(shortest);
  // Shortest writes the exact doubles: somewhere a number needs more than 6 decimals.
  int longer = 0;
  for (int f = 0; f < original.num_frames; ++f) {
    for (int d : ChangedTokenDecimals(shortest.written, original, f)) longer += d > 6;
  }
  EXPECT_GT(longer, 0);
}

// This CMU clip is written with 4 decimals ("%.4f"): non-key lines keep 4, and everything met
// with the exact doubles stays met.
TEST(Numbers, FourDecimalsOfACmuClip) {
  const std::string clip = testing::MocapPath("cmu_01_01_jumps.bvh").string();
  const std::string constraints = R"({"version": 1, "constraints": [
      {"frame": 100, "effector": "right_hand", "offset": [0.5, 1.5, 0.2], "k": 20},
      {"frame": 160, "effector": "left_hand", "offset": [0, 1, 0.5], "k": 20,
       "orientation": "keep"},
      {"frame": 220, "effector": "left_foot", "offset": [0, 0.4, 0], "k": 20}]})";
  const Edited input = EditWith(clip, constraints, NumberFormat::kInput);
  const Edited shortest = EditWith(clip, constraints, NumberFormat::kShortest);
  EXPECT_EQ(input.outcome.unmet, shortest.outcome.unmet);
  EXPECT_EQ(input.outcome.exit, ExitCode::kOk);
  ExpectReportIsTheWrittenFile(input);
  const bvh::Clip original = load::ReadClip(clip);
  for (int f = 0; f < original.num_frames; ++f) {
    const bool key = f == 100 || f == 160 || f == 220;
    ASSERT_EQ(bvh::LineDecimals(original, f), 4);
    for (int d : ChangedTokenDecimals(input.written, original, f)) {
      EXPECT_TRUE(key ? d >= 4 : d == 4) << "frame " << f << ": " << d;
    }
  }
}

// data/walk.bvh written with one decimal: rounding a key's joints by up to 0.05 degree would move
// a hand by some 4e-4 x arm, far beyond the 1e-6 x arm the report holds it to, so each key line
// takes the decimals its constraints need, the other lines keep one.
TEST(Numbers, AKeyTakesTheDecimalsItNeeds) {
  const bvh::Clip walk = load::ReadClip(kWalk);
  std::string text = walk.text.substr(0, walk.frame_lines[0].begin);
  const std::size_t nc = static_cast<std::size_t>(walk.num_channels);
  for (int f = 0; f < walk.num_frames; ++f) {
    for (std::size_t c = 0; c < nc; ++c) {
      char number[32];
      std::snprintf(number, sizeof number, "%.1f", walk.Frame(f)[c]);
      if (c > 0) text += ' ';
      text += number;
    }
    text += '\n';
  }
  io::AtomicOutputs out;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("mwarp_numbers_" + std::to_string(::getpid()) + ".bvh"))
                               .string();
  out.Add(path, text);
  out.Commit();
  const Edited input = EditWith(path, kExample, NumberFormat::kInput);
  const Edited shortest = EditWith(path, kExample, NumberFormat::kShortest);
  const bvh::Clip original = load::ReadClip(path);
  std::filesystem::remove(path);
  EXPECT_EQ(input.outcome.exit, ExitCode::kOk);
  EXPECT_EQ(input.outcome.unmet, shortest.outcome.unmet);
  ExpectReportIsTheWrittenFile(input);
  std::set<int> keys;
  for (const constraints::Constraint& c : input.set.constraints) keys.insert(c.frame);
  int more = 0;
  for (int f = 0; f < original.num_frames; ++f) {
    for (int d : ChangedTokenDecimals(input.written, original, f)) {
      if (keys.count(f)) {
        more += d > 1;
      } else {
        EXPECT_EQ(d, 1) << "frame " << f;
      }
    }
  }
  EXPECT_GT(more, 0);
}

}  // namespace
}  // namespace mwarp::edit
