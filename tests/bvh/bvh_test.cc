// bvh::Parse / Write / load::ReadClip on the shared corpus and on hand-written files.
//
// All comparisons are exact (tolerance 0): the parser must return the correctly rounded double of
// each decimal in the file, and the writer must give back the file's bytes.
#include "bvh/bvh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "load/load.h"
#include "support/clips.h"
#include "support/paths.h"

namespace mwarp::bvh {
namespace {

using testing::AllMocapFiles;
using testing::LoadMocap;
using testing::MocapDir;

std::vector<std::string_view> SplitLines(std::string_view s) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  for (;;) {
    const std::size_t nl = s.find('\n', start);
    if (nl == std::string_view::npos) {
      lines.push_back(s.substr(start));
      return lines;
    }
    lines.push_back(s.substr(start, nl + 1 - start));  // keeps "\r\n" / "\n"
    start = nl + 1;
  }
}

TEST(BvhCorpus, EveryClipRoundTripsByteIdentical) {
  const auto files = AllMocapFiles();
  ASSERT_FALSE(files.empty()) << "no .bvh files in " << MocapDir()
                              << " (tests need ../shared/mocap beside the checkout)";
  // SOURCES.md lists 27 clips; fewer means the corpus is incomplete.
  EXPECT_GE(files.size(), 27u);
  for (const auto& path : files) {
    SCOPED_TRACE(path.string());
    const Clip clip = load::ReadClip(path.string());
    EXPECT_GT(clip.num_frames, 0);
    EXPECT_EQ(clip.values.size(), static_cast<std::size_t>(clip.num_frames) *
                                      static_cast<std::size_t>(clip.num_channels));
    EXPECT_EQ(clip.frame_lines.size(), static_cast<std::size_t>(clip.num_frames));
    // The bytes of the file, but a wrong "Frames:" count says how many frame lines there are.
    std::string want = clip.text;
    if (clip.declared_frames != clip.num_frames) {
      want.replace(clip.frames_count.begin, clip.frames_count.end - clip.frames_count.begin,
                   std::to_string(clip.num_frames));
    }
    const std::string out = Write(clip, clip.values);
    EXPECT_TRUE(out == want) << "round trip differs, sizes " << out.size() << " vs " << want.size();
    // Joints are in depth-first order: parent index below the child's.
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
      EXPECT_LT(clip.joints[j].parent, static_cast<int>(j));
    }
  }
}

// Facts from ../shared/mocap/SOURCES.md (frames, joints, channel histograms), checked exactly.
struct Facts {
  const char* file;
  int declared_frames;
  int num_frames;
  int joints;
  int end_sites;
  int channels;
  double frame_time;
  const char* eol;
};

class BvhFacts : public ::testing::TestWithParam<Facts> {};

TEST_P(BvhFacts, MatchSourcesMd) {
  const Facts& f = GetParam();
  const Clip clip = LoadMocap(f.file);
  EXPECT_EQ(clip.declared_frames, f.declared_frames);
  EXPECT_EQ(clip.num_frames, f.num_frames);
  EXPECT_EQ(static_cast<int>(clip.joints.size()), f.joints);
  int end_sites = 0;
  for (const Joint& j : clip.joints) end_sites += j.has_end_site ? 1 : 0;
  EXPECT_EQ(end_sites, f.end_sites);
  EXPECT_EQ(clip.num_channels, f.channels);
  EXPECT_EQ(clip.frame_time, f.frame_time);  // exact: same decimal, same rounding
  EXPECT_EQ(clip.eol, f.eol);
  EXPECT_EQ(clip.warnings.empty(), f.declared_frames == f.num_frames);
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, BvhFacts,
    ::testing::Values(
        // 1x6ch + 30x3ch = 96
        Facts{"cmu_01_03_climb_swing.bvh", 4511, 4511, 31, 7, 96, .0083333, "\n"},
        // declares 3069, has 3070 lines; 1x6ch + 20x3ch = 66
        Facts{"assimp_boxing_toes.bvh", 3069, 3070, 21, 5, 66, 0.010000, "\n"},
        // 75x6ch = 450, CRLF
        Facts{"lafan1_resolved_geno_stance.bvh", 2, 2, 75, 21, 450, 0.016667, "\r\n"},
        // 144x6ch + 29x3ch = 951
        Facts{"makehuman_tpose_zup.bvh", 1, 1, 173, 49, 951, 0.041667, "\n"},
        // 23.976 fps frame time must not be rounded
        Facts{"pybvh_full_precision_frame_time.bvh", 3, 3, 2, 1, 9, 0.0417083750417, "\n"},
        Facts{"pybvh_rotation_first_root.bvh", 4, 4, 4, 2, 15, 0.04, "\n"},
        // CRLF, no final newline; 1x6ch + 22x3ch = 72
        Facts{"pybvh_test2_yxz_crlf.bvh", 61, 61, 23, 5, 72, 0.008333, "\r\n"},
        // 1x6ch + 54x3ch = 168
        Facts{"mixamorig_test_freebvh.bvh", 69, 69, 55, 15, 168, 0.0333333, "\n"},
        Facts{"mocapbank_test_crlf.bvh", 455, 455, 19, 5, 60, 0.033333, "\r\n"},
        Facts{"opencollar_sl_kneel.bvh", 89, 89, 19, 5, 60, 0.1000000, "\n"}));

TEST(BvhCorpus, BoxingToesExtraLineIsAFrameWithAWarning) {
  const Clip clip = LoadMocap("assimp_boxing_toes.bvh");
  ASSERT_EQ(clip.warnings.size(), 1u);
  EXPECT_EQ(clip.warnings[0],
            "'Frames:' declares 3069 frames, but 3070 frame lines follow; all 3070 are kept (an "
            "output says 'Frames: 3070')");
  // Written, even unchanged, the count is the lines': "Frames:    3069" becomes "Frames:    3070",
  // every other byte kept.
  const std::string declared = clip.text.substr(clip.frames_count.begin, 4);
  EXPECT_EQ(declared, "3069");
  const std::string out = Write(clip, clip.values);
  ASSERT_EQ(out.size(), clip.text.size());
  EXPECT_EQ(out.substr(clip.frames_count.begin, 4), "3070");
  EXPECT_EQ(out.substr(0, clip.frames_count.begin), clip.text.substr(0, clip.frames_count.begin));
  EXPECT_EQ(out.substr(clip.frames_count.end), clip.text.substr(clip.frames_count.end));
  EXPECT_EQ(WriteRows(clip, FrameRows{}).str(), out);
  const Clip back = Parse(out, "out.bvh");
  EXPECT_TRUE(back.warnings.empty());
  EXPECT_EQ(back.declared_frames, 3070);
  // First frame line (line 130): "-6.101614    91.753342    50.165031    1.327254 ...".
  EXPECT_EQ(clip.Frame(0)[0], -6.101614);
  EXPECT_EQ(clip.Frame(0)[1], 91.753342);
  EXPECT_EQ(clip.Frame(1)[1], 91.753334);
  // Last frame line ends "... -1.277767    " + "\n": trailing spaces are inside the line span.
  const LineSpan last = clip.frame_lines.back();
  EXPECT_EQ(clip.text.substr(last.end), "\n");
  EXPECT_EQ(clip.values.back(), -1.277767);
}

TEST(BvhCorpus, ParsedValuesAndLayout) {
  {
    // MSVC 3-digit exponents; line 120 is frame 0.
    const Clip clip = LoadMocap("bvhtoolbox_walk01_root_offset.bvh");
    EXPECT_EQ(clip.Frame(0)[0], -9.23872e-7);
    EXPECT_EQ(clip.Frame(0)[1], 103.511);
    EXPECT_EQ(clip.Frame(0)[2], -4.17233e-7);
    EXPECT_EQ(clip.Frame(0)[11], 1.61026e-5);
    EXPECT_EQ(clip.joints[0].offset, Vec3(0, 103.511, 0));  // non-zero ROOT OFFSET
  }
  {
    // The ROOT lists rotations before positions.
    const Clip clip = LoadMocap("pybvh_rotation_first_root.bvh");
    const std::vector<Channel> root = {Channel::kZrot, Channel::kXrot, Channel::kYrot,
                                       Channel::kXpos, Channel::kYpos, Channel::kZpos};
    EXPECT_EQ(clip.joints[0].channels, root);
    EXPECT_EQ(clip.joints[1].name, "Spine");
    EXPECT_EQ(clip.joints[1].first_channel, 6);
    EXPECT_EQ(clip.joints[1].line, 6);
    EXPECT_EQ(clip.joints[1].offset, Vec3(0, 10, 0));
    EXPECT_EQ(clip.Frame(3)[14], 10.5);
    EXPECT_EQ(clip.Frame(0)[4], 50.0);
  }
  {
    const Clip clip = LoadMocap("cmu_01_03_climb_swing.bvh");
    EXPECT_EQ(clip.joints[0].name, "Hips");
    EXPECT_EQ(clip.FindJoint("LHipJoint"), 1);
    EXPECT_EQ(clip.FindJoint("NoSuchJoint"), -1);
    EXPECT_EQ(clip.Frame(0)[0], -0.8085);  // line 188: "-0.8085 17.8049 18.3516 0 0 0 ..."
    EXPECT_EQ(clip.Frame(0)[2], 18.3516);
    EXPECT_EQ(clip.Frame(0)[9], -17.0);
    EXPECT_EQ(clip.values.back(), -0.8148);
    EXPECT_EQ(clip.FindJoint("mixamorig:Hips"), -1);
  }
  {
    const Clip clip = LoadMocap("mixamorig_test_freebvh.bvh");
    EXPECT_EQ(clip.joints[0].name, "mixamorig:Hips");
    EXPECT_EQ(clip.joints[1].offset, Vec3(0.0, 9.9235, -1.2273));  // tab-separated OFFSET
  }
}

// Change one value, write, re-parse: only that value and that line differ; CRLF is kept.
TEST(BvhWrite, OneEditedValueChangesOnlyItsToken) {
  const Clip clip = LoadMocap("mocapbank_test_crlf.bvh");
  ASSERT_EQ(clip.eol, "\r\n");
  const int frame = 10;
  const int channel = 5;
  std::vector<double> values = clip.values;
  const std::size_t index = static_cast<std::size_t>(frame * clip.num_channels + channel);
  values[index] = 12.345;
  const std::string out = Write(clip, values);

  const Clip back = Parse(out, "edited.bvh");
  ASSERT_EQ(back.values.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    ASSERT_EQ(back.values[i], i == index ? 12.345 : clip.values[i]) << "value " << i;
  }

  const auto old_lines = SplitLines(clip.text);
  const auto new_lines = SplitLines(out);
  ASSERT_EQ(old_lines.size(), new_lines.size());
  const LineSpan span = clip.frame_lines[frame];
  const std::size_t edited_line = static_cast<std::size_t>(
      std::count(clip.text.begin(), clip.text.begin() + static_cast<long>(span.begin), '\n'));
  for (std::size_t i = 0; i < old_lines.size(); ++i) {
    if (i != edited_line) {
      EXPECT_EQ(old_lines[i], new_lines[i]) << "line " << i + 1;
    }
  }
  // The edited line: the same text with token 5 replaced, separators and CRLF kept.
  std::string expected(old_lines[edited_line]);
  std::size_t pos = 0;
  for (int t = 0; t <= channel; ++t) {
    pos = expected.find_first_not_of(" \t", pos);
    if (t < channel) pos = expected.find_first_of(" \t", pos);
  }
  const std::size_t stop = expected.find_first_of(" \t\r", pos);
  expected.replace(pos, stop - pos, "12.345");
  EXPECT_EQ(new_lines[edited_line], expected);
  EXPECT_TRUE(new_lines[edited_line].ends_with("\r\n"));
}

TEST(BvhWrite, ChangedNumbersUseShortestRoundTrip) {
  const std::string text =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.5\n1.000 \t 2.000   3.000  \n4 5 6";
  const Clip clip = Parse(text, "t.bvh");
  std::vector<double> v = clip.values;
  v[1] = 0.1 + 0.2;  // 0.30000000000000004: needs 17 digits
  v[2] = -0.0;       // sign of zero is kept
  v[3] = 1e-300;
  EXPECT_EQ(Write(clip, v),
            "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\n"
            "MOTION\nFrames: 2\nFrame Time: 0.5\n1.000 \t 0.30000000000000004   -0  \n1e-300 5 6");
  // Writing a value equal to the parsed one keeps the original text ("1.000", not "1").
  v = clip.values;
  v[0] = 1.0;
  EXPECT_EQ(Write(clip, v), text);
}

// Hand-written file with every tolerated oddity at once.
TEST(BvhParse, UntidyFormatting) {
  const std::string text =
      "\xEF\xBB\xBF"  // UTF-8 BOM
      "HIERARCHY\r\n"
      "ROOT Hips  \r\n"
      "{\r\n"
      "\tOFFSET\t+1.5 .25 -3e-007\r\n"
      "\tCHANNELS 6 Zrotation Xrotation Yrotation Xposition Yposition Zposition \r\n"
      "\r\n"
      "\tJOINT Left Up Leg\r\n"  // names may contain spaces (3ds Max Biped)
      "\t{\r\n"
      "\t\tOFFSET 1 2 3\r\n"
      "\t\tCHANNELS 1 Yrotation\r\n"
      "\t\tEnd Site\r\n"
      "\t\t{\r\n"
      "\t\t\tOFFSET 0 -4 0\r\n"
      "\t\t}\r\n"
      "\t}\r\n"
      "\tJOINT NoChannels\r\n"
      "\t{\r\n"
      "\t\tOFFSET 0 0 0\r\n"
      "\t}\r\n"
      "}\r\n"
      "ROOT Prop\r\n"  // a second ROOT
      "{\r\n"
      "  OFFSET 0 0 0\r\n"
      "  CHANNELS 2 Xrotation Xposition\r\n"
      "}\r\n"
      "MOTION\r\n"
      "Frames:\t2\r\n"
      "Frame Time:\t.0083333  \r\n"
      "\r\n"
      "1 2 3 4 5 6 7 8 9  \r\n"
      "  \r\n"
      "+1E+2\t-.5 1.5e-007 0 -0.000000 6 7 8 9";  // no final newline
  const Clip clip = Parse(text, "untidy.bvh");
  ASSERT_EQ(clip.joints.size(), 4u);
  EXPECT_EQ(clip.eol, "\r\n");
  EXPECT_EQ(clip.joints[0].name, "Hips");
  EXPECT_EQ(clip.joints[0].offset, Vec3(1.5, 0.25, -3e-7));
  EXPECT_EQ(clip.joints[0].line, 2);
  EXPECT_EQ(clip.joints[1].name, "Left Up Leg");
  EXPECT_EQ(clip.joints[1].parent, 0);
  EXPECT_EQ(clip.joints[1].first_channel, 6);
  EXPECT_EQ(clip.joints[1].channels, std::vector<Channel>{Channel::kYrot});
  EXPECT_TRUE(clip.joints[1].has_end_site);
  EXPECT_EQ(clip.joints[1].end_site_offset, Vec3(0, -4, 0));
  EXPECT_EQ(clip.joints[2].name, "NoChannels");
  EXPECT_EQ(clip.joints[2].parent, 0);
  EXPECT_TRUE(clip.joints[2].channels.empty());
  EXPECT_EQ(clip.joints[2].first_channel, 7);
  EXPECT_EQ(clip.joints[3].name, "Prop");
  EXPECT_EQ(clip.joints[3].parent, kNoParent);
  EXPECT_EQ(clip.joints[3].first_channel, 7);
  EXPECT_EQ(clip.joints[3].line, 21);
  EXPECT_EQ(clip.num_channels, 9);
  EXPECT_EQ(clip.frame_time, 0.0083333);
  ASSERT_EQ(clip.num_frames, 2);
  EXPECT_TRUE(clip.warnings.empty());
  const std::vector<double> expected = {1,   2,    3,      4, 5,    6, 7, 8, 9,
                                        100, -0.5, 1.5e-7, 0, -0.0, 6, 7, 8, 9};
  ASSERT_EQ(clip.values, expected);
  EXPECT_TRUE(std::signbit(clip.values[13]));  // "-0.000000" is negative zero
  // Line spans exclude the line ending but keep trailing spaces.
  EXPECT_EQ(clip.text.substr(clip.frame_lines[0].begin,
                             clip.frame_lines[0].end - clip.frame_lines[0].begin),
            "1 2 3 4 5 6 7 8 9  ");
  EXPECT_EQ(clip.frame_lines[1].end, clip.text.size());
  EXPECT_EQ(Write(clip, clip.values), text);
}

TEST(BvhParse, LfFileAndEmptyMotion) {
  const Clip clip = Parse(
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n}\nMOTION\nFrames: 0\n"
      "Frame Time: 1\n",
      "empty.bvh");
  EXPECT_EQ(clip.eol, "\n");
  EXPECT_EQ(clip.num_frames, 0);
  EXPECT_TRUE(clip.values.empty());
  EXPECT_EQ(clip.source, "empty.bvh");
}

TEST(BvhChannels, NamesAndAxes) {
  EXPECT_EQ(ChannelName(Channel::kXpos), "Xposition");
  EXPECT_EQ(ChannelName(Channel::kZrot), "Zrotation");
  EXPECT_EQ(AxisOf(Channel::kYpos), 1);
  EXPECT_EQ(AxisOf(Channel::kZrot), 2);
  EXPECT_TRUE(IsRotation(Channel::kXrot));
  EXPECT_FALSE(IsRotation(Channel::kZpos));
}

TEST(BvhReadFile, MissingFileIsAnIoError) {
  const std::string path = MocapDir().string() + "/no_such_clip.bvh";
  try {
    load::ReadClip(path);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": error: cannot open for reading: No such file or directory");
  }
}

TEST(BvhReadFile, DirectoryIsAnIoError) {
  try {
    load::ReadClip(MocapDir().string());
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

TEST(BvhReadFile, ErrorsNameThePath) {
  const std::string path = ::testing::TempDir() + "mwarp_bvh_bad.bvh";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fputs("HIERARCHY\nROOT A\n{\n  OFFSET 0 0\n}\n", f);
  std::fclose(f);
  try {
    load::ReadClip(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(std::string(e.what()),
              path + ":5:1: error: expected an OFFSET coordinate, found '}'");
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace mwarp::bvh
