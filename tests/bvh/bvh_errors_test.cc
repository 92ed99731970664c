// bvh::Parse on bad input: every error has the right line, column and message.
//
// Columns are 1-based byte columns (a tab is one column), counted by hand from the texts below.
#include <gtest/gtest.h>

#include <string>

#include "bvh/bvh.h"
#include "core/error.h"

namespace mwarp::bvh {
namespace {

// A valid clip; the cases below edit it. Line numbers on the right.
const std::string kGood =
    "HIERARCHY\n"                                                                 // 1
    "ROOT Hips\n"                                                                 // 2
    "{\n"                                                                         // 3
    "  OFFSET 0 0 0\n"                                                            // 4
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"  // 5
    "  JOINT Chest\n"                                                             // 6
    "  {\n"                                                                       // 7
    "    OFFSET 0 5 0\n"                                                          // 8
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"                              // 9
    "    End Site\n"                                                              // 10
    "    {\n"                                                                     // 11
    "      OFFSET 0 3 0\n"                                                        // 12
    "    }\n"                                                                     // 13
    "  }\n"                                                                       // 14
    "}\n"                                                                         // 15
    "MOTION\n"                                                                    // 16
    "Frames: 2\n"                                                                 // 17
    "Frame Time: 0.0333333\n"                                                     // 18
    "0 1 2 3 4 5 6 7 8\n"                                                         // 19
    "0 1 2 3 4 5 6 7 8\n";                                                        // 20

// kGood with the first occurrence of `from` replaced by `to`.
std::string Edit(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const std::size_t pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' not in kGood";
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

// kGood up to and including the line ending of `line` (1-based).
std::string UpToLine(int line) {
  std::size_t pos = 0;
  for (int i = 0; i < line; ++i) pos = kGood.find('\n', pos) + 1;
  return kGood.substr(0, pos);
}

void ExpectError(const std::string& text, int line, int column, const std::string& message) {
  try {
    Parse(text, "bad.bvh");
    ADD_FAILURE() << "parsed without error; expected " << line << ":" << column << ": " << message;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.bvh");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    EXPECT_EQ(e.message(), message);
    EXPECT_EQ(std::string(e.what()), "bad.bvh:" + std::to_string(line) + ":" +
                                         std::to_string(column) + ": error: " + message);
  }
}

TEST(BvhErrors, GoodBaseParses) {
  const Clip clip = Parse(kGood, "good.bvh");
  EXPECT_EQ(clip.num_frames, 2);
  EXPECT_EQ(clip.num_channels, 9);
}

TEST(BvhErrors, TruncatedFile) {
  ExpectError("", 1, 1, "expected HIERARCHY, found end of file");
  ExpectError(UpToLine(9), 10, 1,
              "truncated file: expected '}' to close joint 'Chest' (opened on line 6), found end "
              "of file");
  ExpectError(UpToLine(11), 12, 1,
              "truncated file: expected '}' to close the End Site of joint 'Chest' (opened on "
              "line 10), found end of file");
  ExpectError(UpToLine(15), 16, 1, "truncated file: expected MOTION, found end of file");
  ExpectError(UpToLine(16), 17, 1, "truncated file: expected 'Frames:', found end of file");
  ExpectError(UpToLine(16) + "Frames:", 17, 8,
              "truncated file: expected a frame count after 'Frames:', found end of file");
  ExpectError(UpToLine(17), 18, 1, "truncated file: expected 'Frame Time:', found end of file");
  ExpectError(UpToLine(17) + "Frame Time: ", 18, 13,
              "truncated file: expected a frame time after 'Frame Time:', found end of file");
  ExpectError(UpToLine(3) + "  OFFSET 1", 4, 11,
              "truncated file: expected an OFFSET coordinate, found end of file");
  ExpectError(UpToLine(2), 3, 1, "truncated file: expected '{' after ROOT Hips, found end of file");
  // Fewer frame lines than declared: reported at the end of the file.
  ExpectError(UpToLine(19), 20, 1,
              "truncated file: 'Frames:' declares 2 frames, found 1 frame lines");
  // The same without a final newline: the end of file is after the last character of line 19.
  std::string no_newline = UpToLine(19);
  no_newline.pop_back();
  ExpectError(no_newline, 19, 18,
              "truncated file: 'Frames:' declares 2 frames, found 1 frame lines");
}

TEST(BvhErrors, UnknownKeyword) {
  ExpectError(Edit("HIERARCHY", "HIERARCHIE"), 1, 1, "expected HIERARCHY, found 'HIERARCHIE'");
  ExpectError(Edit("    End Site", "    Ende Site"), 10, 5,
              "unknown keyword 'Ende' in joint 'Chest': expected OFFSET, CHANNELS, JOINT, End "
              "Site or '}'");
  ExpectError(Edit("    End Site", "    End Sight"), 10, 9,
              "expected 'Site' after 'End', found 'Sight'");
  ExpectError(Edit("MOTION", "MOTIONS"), 16, 1, "expected ROOT or MOTION, found 'MOTIONS'");
  ExpectError(Edit("ROOT Hips", "JOINT Hips"), 2, 1, "expected ROOT, found 'JOINT'");
  ExpectError(Edit("Frames: 2", "Frame: 2"), 17, 1, "expected 'Frames:', found 'Frame:'");
  ExpectError(Edit("Frame Time:", "Frame Tim:"), 18, 7, "expected 'Frame Time:', found 'Tim:'");
  ExpectError(Edit("  JOINT Chest\n  {", "  JOINT Chest\n  OFFSET"), 7, 3,
              "expected '{' after JOINT Chest, found 'OFFSET'");
  ExpectError(Edit("      OFFSET 0 3 0\n", ""), 12, 5,
              "expected OFFSET in the End Site of joint 'Chest' before '}'");
  ExpectError(Edit("    OFFSET 0 5 0\n", "    OFFSET 0 5 0\n    OFFSET 0 5 0\n"), 9, 5,
              "second OFFSET in joint 'Chest'");
  ExpectError(Edit("      OFFSET 0 3 0\n", "      OFFSET 0 3 0\n      CHANNELS 1 Xrotation\n"), 13,
              7, "an End Site has no CHANNELS");
  ExpectError(Edit("  }\n}\n", "  }\n"), 15, 1,
              "expected '}' to close joint 'Hips' (opened on line 2), found 'MOTION'");
  ExpectError(Edit("JOINT Chest", "JOINT"), 6, 8,
              "expected a joint name after JOINT, found end of line");
  ExpectError(Edit("Frame Time: 0.0333333", "Frame Time: 0.0333333 0 1"), 18, 23,
              "expected end of line after the frame time, found '0'");
}

TEST(BvhErrors, ChannelsLine) {
  // More names than the count.
  ExpectError(Edit("CHANNELS 3 Zrotation", "CHANNELS 2 Zrotation"), 9, 14,
              "CHANNELS declares 2 channels, but 3 channel names follow");
  // Fewer names than the count: the next line's keyword is not a channel name.
  ExpectError(Edit("CHANNELS 3 Zrotation", "CHANNELS 4 Zrotation"), 9, 14,
              "CHANNELS declares 4 channels, but 3 channel names follow (then 'End')");
  ExpectError(Edit("Zrotation Xrotation Yrotation\n    End", "Zrotation Xrot Yrotation\n    End"),
              9, 26,
              "unknown channel name 'Xrot': expected Xposition, Yposition, Zposition, Xrotation, "
              "Yrotation or Zrotation");
  ExpectError(
      Edit("Zrotation Xrotation Yrotation\n    End", "Zrotation Xrotation Zrotation\n    End"), 9,
      36, "channel 'Zrotation' listed twice in joint 'Chest'");
  ExpectError(Edit("CHANNELS 3", "CHANNELS three"), 9, 14,
              "expected a channel count after CHANNELS (a non-negative integer), found 'three'");
  ExpectError(Edit("CHANNELS 3", "CHANNELS -3"), 9, 14,
              "expected a channel count after CHANNELS (a non-negative integer), found '-3'");
  ExpectError(Edit("    CHANNELS 3 Zrotation Xrotation Yrotation\n",
                   "    CHANNELS 3 Zrotation Xrotation Yrotation\n    CHANNELS 1 Xposition\n"),
              10, 5, "second CHANNELS in joint 'Chest'");
}

TEST(BvhErrors, MotionLineValueCount) {
  // Too few: reported at the end of the line, where the next value was expected.
  ExpectError(Edit("0 1 2 3 4 5 6 7 8\n", "0 1 2 3 4 5 6 7\n"), 19, 16,
              "expected 9 channel values, found 8");
  // Too many: reported at the first extra value.
  ExpectError(Edit("0 1 2 3 4 5 6 7 8\n", "0 1 2 3 4 5 6 7 8 9 10\n"), 19, 19,
              "expected 9 channel values, found 11");
  // CRLF does not count as a value, and the column ignores the CR.
  ExpectError(Edit("0 1 2 3 4 5 6 7 8\n", "0 1 2 3 4 5 6 7\r\n"), 19, 16,
              "expected 9 channel values, found 8");
  // A short junk line after the frames (as in some OpenCollar files).
  ExpectError(kGood + "0 0\n", 21, 4, "expected 9 channel values, found 2");
}

TEST(BvhErrors, NotANumber) {
  ExpectError(Edit("0 1 2 3 4", "0 1 2 x3 4"), 19, 7,
              "expected a channel value (a number), found 'x3'");
  ExpectError(Edit("0 1 2 3 4", "0 1 2 1.5.2 4"), 19, 7,
              "expected a channel value (a number), found '1.5.2'");
  ExpectError(Edit("0 1 2 3 4", "0 1 2 0x10 4"), 19, 7,
              "expected a channel value (a number), found '0x10'");
  ExpectError(Edit("0 1 2 3 4", "0 1 2 1e 4"), 19, 7,
              "expected a channel value (a number), found '1e'");
  ExpectError(Edit("0 1 2 3 4", "0 1 2 +-3 4"), 19, 7,
              "expected a channel value (a number), found '+-3'");
  ExpectError(Edit("0 1 2 3 4", "0 1 2 3,5 4"), 19, 7,
              "expected a channel value (a number), found '3,5'");
  ExpectError(Edit("OFFSET 0 5 0", "OFFSET 0 five 0"), 8, 14,
              "expected an OFFSET coordinate, found 'five'");
}

TEST(BvhErrors, NanInfAndOverflow) {
  for (const char* bad : {"nan", "NaN", "-nan", "inf", "-inf", "Infinity", "+inf"}) {
    ExpectError(Edit("0 1 2 3 4", std::string("0 1 2 ") + bad + " 4"), 19, 7,
                "expected a channel value (a finite number), found '" + std::string(bad) + "'");
  }
  ExpectError(Edit("0 1 2 3 4", "0 1 2 1e999 4"), 19, 7,
              "number '1e999' is out of the range of a double");
  ExpectError(Edit("0 1 2 3 4", "0 1 2 -1e-999 4"), 19, 7,
              "number '-1e-999' is out of the range of a double");
  ExpectError(Edit("OFFSET 0 5 0", "OFFSET 0 inf 0"), 8, 14,
              "expected an OFFSET coordinate (a finite number), found 'inf'");
  ExpectError(Edit("Frame Time: 0.0333333", "Frame Time: nan"), 18, 13,
              "expected a frame time in seconds (a finite number), found 'nan'");
}

TEST(BvhErrors, FrameTimeNotPositive) {
  ExpectError(Edit("Frame Time: 0.0333333", "Frame Time: 0"), 18, 13,
              "frame time must be > 0 seconds, found '0'");
  ExpectError(Edit("Frame Time: 0.0333333", "Frame Time: -0.0333333"), 18, 13,
              "frame time must be > 0 seconds, found '-0.0333333'");
  ExpectError(Edit("Frame Time: 0.0333333", "Frame Time: -0.0"), 18, 13,
              "frame time must be > 0 seconds, found '-0.0'");
}

TEST(BvhErrors, DuplicateJointName) {
  ExpectError(Edit("JOINT Chest", "JOINT Hips"), 6, 9,
              "duplicate joint name 'Hips' (first defined on line 2)");
}

TEST(BvhErrors, FrameCount) {
  // A huge claim with two lines: an error at the end of the file, and no allocation from it
  // (allocating 2e9 frames of 9 doubles would need 144 GB and throw std::bad_alloc instead).
  ExpectError(Edit("Frames: 2", "Frames: 2000000000"), 21, 1,
              "truncated file: 'Frames:' declares 2000000000 frames, found 2 frame lines");
  ExpectError(Edit("Frames: 2", "Frames: 99999999999"), 17, 9,
              "frame count '99999999999' is too large (at most 2147483647)");
  ExpectError(Edit("Frames: 2", "Frames: -1"), 17, 9,
              "expected a frame count after 'Frames:' (a non-negative integer), found '-1'");
  ExpectError(Edit("Frames: 2", "Frames: 2.5"), 17, 9,
              "expected a frame count after 'Frames:' (a non-negative integer), found '2.5'");
  // More lines than declared: accepted, all kept, with a warning.
  const Clip clip = Parse(Edit("Frames: 2", "Frames: 1"), "more.bvh");
  EXPECT_EQ(clip.declared_frames, 1);
  EXPECT_EQ(clip.num_frames, 2);
  ASSERT_EQ(clip.warnings.size(), 1u);
  EXPECT_EQ(clip.warnings[0],
            "'Frames:' declares 1 frames, but 2 frame lines follow; all 2 are kept (an output says "
            "'Frames: 2')");
}

std::string Nested(int depth) {
  std::string s = "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\n";  // J0 on line 2
  for (int i = 1; i < depth; ++i) s += "JOINT J" + std::to_string(i) + "\n{\nOFFSET 0 0 0\n";
  for (int i = 0; i < depth; ++i) s += "}\n";
  return s + "MOTION\nFrames: 0\nFrame Time: 1\n";
}

// A joint name past kMaxNameBytes (a hostile 100 MB name cost `info` a minute and gigabytes): an
// input error at the name, the message quoting only its start.
TEST(BvhErrors, JointNameLength) {
  std::string ok = Nested(2);
  ok.replace(ok.find("JOINT J1"), 8, "JOINT " + std::string(kMaxNameBytes, 'n'));
  EXPECT_EQ(Parse(ok, "long.bvh").joints[1].name.size(), kMaxNameBytes);
  std::string bad = Nested(2);
  bad.replace(bad.find("JOINT J1"), 8, "JOINT " + std::string(kMaxNameBytes + 1, 'n'));
  ExpectError(bad, 5, 7,
              "expected a joint name of at most 4096 bytes after JOINT, found 4097 bytes: '" +
                  std::string(40, 'n') + "...'");
}

TEST(BvhErrors, NestingDepth) {
  // kMaxDepth levels are fine.
  const Clip clip = Parse(Nested(kMaxDepth), "deep.bvh");
  ASSERT_EQ(clip.joints.size(), static_cast<std::size_t>(kMaxDepth));
  EXPECT_EQ(clip.joints.back().parent, kMaxDepth - 2);
  // 100,000 levels: no stack overflow; the error is at joint J1000 (level 1001), line 2 + 3 * 1000.
  ExpectError(Nested(100000), 3002, 1, "joints nested deeper than 1000 levels");
  // An End Site one level too deep counts as a level.
  std::string end_site = Nested(kMaxDepth);
  end_site.replace(end_site.find("}\n"), 2, "End Site\n{\nOFFSET 0 0 0\n}\n}\n");
  ExpectError(end_site, 2 + 3 * kMaxDepth, 1, "joints nested deeper than 1000 levels");
}

TEST(BvhErrors, BomAndCrlfKeepColumns) {
  // The byte order mark is not a column.
  ExpectError("\xEF\xBB\xBFHIERARCHX\r\n", 1, 1, "expected HIERARCHY, found 'HIERARCHX'");
  std::string crlf;
  for (char c : Edit("0 1 2 3 4", "0 1 2 q 4")) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  ExpectError(crlf, 19, 7, "expected a channel value (a number), found 'q'");
}

}  // namespace
}  // namespace mwarp::bvh
