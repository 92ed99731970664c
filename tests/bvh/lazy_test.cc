// Decode::kLazy against Decode::kAll on every shared clip and on hand-written cases: the same
// frames, the same doubles (bitwise), the same errors, and WriteRows giving Write's bytes.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "bvh/scan.h"
#include "core/error.h"
#include "io/io.h"
#include "support/paths.h"

namespace mwarp::bvh {
namespace {

bool SameBits(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

// Every frame, every channel, and the edited bytes of seeded changes (some frames rewritten,
// some listed with their own values, which must stay as they are).
TEST(Lazy, SharedClipsDecodeAndWriteAsEager) {
  const std::vector<std::filesystem::path> files = testing::AllMocapFiles();
  ASSERT_GE(files.size(), 20u) << "shared mocap folder " << testing::MocapDir();
  for (const auto& path : files) {
    const std::string text = io::ReadWholeFile(path.string());
    const Clip all = Parse(text, path.string(), Decode::kAll);
    const Clip lazy = Parse(text, path.string(), Decode::kLazy);
    const std::string name = path.filename().string();
    ASSERT_TRUE(all.decoded && !lazy.decoded) << name;
    EXPECT_TRUE(lazy.values.empty()) << name;
    ASSERT_EQ(lazy.num_frames, all.num_frames) << name;
    EXPECT_EQ(lazy.warnings, all.warnings) << name;
    const std::size_t nc = static_cast<std::size_t>(all.num_channels);
    std::vector<double> row(nc);
    for (int f = 0; f < all.num_frames; ++f) {
      DecodeFrame(lazy, f, row);
      ASSERT_TRUE(SameBits(row, all.Frame(f))) << name << " frame " << f;
    }
    for (int c = 0; c < all.num_channels; c += 7) {
      const std::vector<double> a = ChannelValues(all, c);
      const std::vector<double> b = ChannelValues(lazy, c);
      ASSERT_TRUE(SameBits(a, b)) << name << " channel " << c;
    }
    std::mt19937_64 rng(std::hash<std::string>{}(name) % 1000);
    std::vector<double> values = all.values;
    FrameRows changes;
    for (int f = 0; f < all.num_frames; f += 1 + static_cast<int>(rng() % 40)) {
      changes.frames.push_back(f);
      for (std::size_t c = 0; c < nc; ++c) {
        double& v = values[static_cast<std::size_t>(f) * nc + c];
        if (rng() % 3 == 0) v += 0.125 * static_cast<double>(rng() % 17) - 1.0;
        changes.rows.push_back(v);
      }
    }
    const std::string want = Write(all, values);
    EXPECT_EQ(WriteRows(lazy, changes).str(), want) << name;
    EXPECT_EQ(WriteRows(all, changes).str(), want) << name;
    EXPECT_EQ(WriteRows(lazy, changes).size(), want.size()) << name;
    // Unchanged: the file's bytes (a wrong "Frames:" count corrected, as Write() does).
    EXPECT_EQ(WriteRows(lazy, FrameRows{}).str(),
              all.declared_frames == all.num_frames ? text : Write(all, all.values))
        << name;
  }
}

// Changed lines less than 64 bytes apart become one piece (the bytes between copied into it);
// CRLF endings and a missing final newline are kept.
TEST(Lazy, WriteRowsPiecesAndLineEndings) {
  const std::string text =
      "HIERARCHY\r\nROOT a\r\n{\r\n OFFSET 0 0 0\r\n CHANNELS 1 Xrotation\r\n End Site\r\n {\r\n"
      "  OFFSET 0 1 0\r\n }\r\n}\r\nMOTION\r\nFrames: 5\r\nFrame Time: "
      "0.1\r\n1\r\n2\r\n3\r\n4\r\n5";
  const Clip clip = Parse(text, "t.bvh", Decode::kLazy);
  const Output out = WriteRows(clip, FrameRows{{1, 2, 4}, {20, 30, 50}, {}, {}});
  EXPECT_EQ(out.str(), text.substr(0, text.size() - 13) + "1\r\n20\r\n30\r\n4\r\n50");
  // The header and "1\r\n" from the text; "20\r\n30\r\n4\r\n50" from the rewritten lines.
  const std::vector<std::string_view> views = out.Views();
  ASSERT_EQ(views.size(), 2u);
  EXPECT_EQ(views[1], "20\r\n30\r\n4\r\n50");
  EXPECT_EQ(views[0].data(), clip.text.data());  // not a copy
}

// The errors of a lazy read are the eager read's, word for word and at the same place; odd but
// valid numbers decode to the eager read's doubles.
TEST(Lazy, SameErrorsAsEager) {
  const std::string head =
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 2 Xrotation Yrotation\n End Site\n {\n"
      "  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n";
  for (const std::string motion :
       {"1 2\n3\n", "1 2\n3 4 5\n", "1 x\n3 4\n", "1 2\n1e999 4\n", "nan 2\n3 4\n", "1 2\n",
        "1 2\n3 4-\n", "+-1 2\n3 4\n", "1e 2\n3 4\n", "1e+ 2\n3 4\n", "1 2\n1e-400 4\n",
        ". 2\n3 4\n", "- 2\n3 4\n", "1.2.3 2\n3 4\n", "1e5x 2\n3 4\n", "0x10 2\n3 4\n",
        "1 2\n123456789012345678901e300 4\n", "inf 2\n3 4\n"}) {
    std::string eager, lazy;
    try {
      Parse(head + motion, "t.bvh", Decode::kAll);
    } catch (const InputError& e) {
      eager = e.what();
    }
    try {
      Parse(head + motion, "t.bvh", Decode::kLazy);
    } catch (const InputError& e) {
      lazy = e.what();
    }
    EXPECT_FALSE(eager.empty()) << motion;
    EXPECT_EQ(lazy, eager) << motion;
  }
  for (const std::string motion :
       {"1e00001 2\n+3 -4.\n", "1E+280 2\n1e-280 4\n", "12345678901234567890 0\n-0 .5\n"}) {
    const Clip all = Parse(head + motion, "t.bvh", Decode::kAll);
    const Clip lazy = Parse(head + motion, "t.bvh", Decode::kLazy);
    std::vector<double> row(2);
    for (int f = 0; f < 2; ++f) {
      DecodeFrame(lazy, f, row);
      EXPECT_TRUE(SameBits(row, all.Frame(f))) << motion;
    }
  }
}

// The lazy reader's check (internal::CheckNumber) and the converting reader (ParseNumber) agree on
// the verdict and the end of every token: seeded strings over the characters numbers are made of.
TEST(Lazy, CheckNumberAgreesWithParseNumber) {
  const std::string alphabet = "0123456789012345678901234567890123456789.eE+-x ";
  std::mt19937_64 rng(11);
  for (int i = 0; i < 200000; ++i) {
    std::string t(1 + rng() % 28, '0');
    for (char& c : t) c = alphabet[rng() % alphabet.size()];
    if (i % 7 == 0) t = std::to_string(rng() % 100000) + "e" + std::to_string(rng() % 400);
    if (i % 11 == 0) t = "1e-" + std::to_string(rng() % 400);
    const char* b = t.data();
    const char* e = t.data() + t.size();
    double unused = 0.0;
    const internal::NumberResult want = internal::ParseNumber(b, e, &unused);
    const internal::NumberResult got = internal::CheckNumber(b, e);
    ASSERT_EQ(got.status, want.status) << "'" << t << "'";
    if (want.status == internal::NumberStatus::kOk) {
      ASSERT_EQ(got.end, want.end) << "'" << t << "'";
    }
  }
}

// Seeded frame lines over the characters numbers are made of: the lazy reader (its fast path for
// plain lines included) and the eager one give the same verdict, message and doubles.
TEST(Lazy, RandomFrameLinesAsEager) {
  const std::string head =
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 2 Xrotation Yrotation\n End Site\n {\n"
      "  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n";
  const std::string alphabet = "0123456789012345678901234567890123456789..--+eE \t\r";
  std::mt19937_64 rng(5);
  int accepted = 0;
  for (int i = 0; i < 50000; ++i) {
    std::string line(rng() % 40, '0');
    for (char& c : line) c = alphabet[rng() % alphabet.size()];
    if (i % 3 == 0) line = std::to_string(rng() % 1000) + "." + std::to_string(rng()) + " -" + line;
    const std::string text = head + line + "\n1 2" + (i % 2 ? "\n" : "");
    std::string eager, lazy;
    Clip all, lz;
    try {
      all = Parse(text, "t.bvh", Decode::kAll);
    } catch (const InputError& e) {
      eager = e.what();
    }
    try {
      lz = Parse(text, "t.bvh", Decode::kLazy);
    } catch (const InputError& e) {
      lazy = e.what();
    }
    ASSERT_EQ(lazy, eager) << "'" << line << "'";
    if (!eager.empty()) continue;
    ++accepted;
    ASSERT_EQ(lz.num_frames, all.num_frames);
    std::vector<double> row(2);
    for (int f = 0; f < all.num_frames; ++f) {
      DecodeFrame(lz, f, row);
      ASSERT_TRUE(SameBits(row, all.Frame(f))) << "'" << line << "'";
      ASSERT_EQ(lz.frame_lines[static_cast<std::size_t>(f)].begin,
                all.frame_lines[static_cast<std::size_t>(f)].begin);
      ASSERT_EQ(lz.frame_lines[static_cast<std::size_t>(f)].end,
                all.frame_lines[static_cast<std::size_t>(f)].end);
    }
  }
  EXPECT_GT(accepted, 2000);  // the cases are not all errors (4,294 of 50,000 parse)
}

}  // namespace
}  // namespace mwarp::bvh
