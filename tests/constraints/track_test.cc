// Constraint tracks (constraints.h): "frames": [a, b] with "positions" or "hold": parsed into one
// key per frame, with the file's paths in messages.
#include <gtest/gtest.h>

#include <string>

#include "constraints/constraints.h"
#include "core/error.h"
#include "support/clips.h"

namespace mwarp::constraints {
namespace {

TEST(Tracks, ExpandIntoOneKeyPerFrameInFileOrder) {
  const ConstraintSet set = Parse(R"({"version": 1, "defaults": {"k": 7}, "constraints": [
      {"frame": 3, "effector": "head", "offset": [0, 1, 0]},
      {"frames": [10, 12], "effector": "left_foot", "positions": [[1, 2, 3], [4, 5, 6], [7, 8, 9]],
       "k": 4},
      {"frames": [10, 11], "effector": "right_foot", "hold": true},
      {"frame": 5, "effector": "right_hand", "hold": true}]})",
                                  "t.json");
  ASSERT_EQ(set.constraints.size(), 1u + 3u + 2u + 1u);
  for (std::size_t i = 0; i < set.constraints.size(); ++i) {
    EXPECT_EQ(set.constraints[i].index, static_cast<int>(i));
  }
  const Constraint& head = set.constraints[0];
  EXPECT_EQ(head.entry, 0);
  EXPECT_FALSE(head.track_offset);
  for (int i = 0; i < 3; ++i) {
    const Constraint& c = set.constraints[static_cast<std::size_t>(1 + i)];
    EXPECT_EQ(c.entry, 1);
    EXPECT_EQ(c.frame, 10 + i);
    EXPECT_EQ(c.track_offset, i);
    EXPECT_EQ(c.effector, Effector::kLeftFoot);
    EXPECT_FALSE(c.is_offset);
    EXPECT_FALSE(c.hold);
    EXPECT_EQ(c.target, Vec3(1 + 3 * i, 2 + 3 * i, 3 + 3 * i));
    EXPECT_EQ(c.k, 4);
    EXPECT_TRUE(c.k_given);
  }
  for (int i = 0; i < 2; ++i) {
    const Constraint& c = set.constraints[static_cast<std::size_t>(4 + i)];
    EXPECT_EQ(c.entry, 2);
    EXPECT_EQ(c.frame, 10 + i);
    EXPECT_TRUE(c.hold);
    EXPECT_EQ(c.k, 7);  // the file's default
    EXPECT_FALSE(c.k_given);
  }
  const Constraint& hand = set.constraints[6];
  EXPECT_EQ(hand.entry, 3);
  EXPECT_TRUE(hand.hold);
  EXPECT_EQ(PathOf(hand, "frame"), "constraints[3].frame");
  EXPECT_EQ(PathOf(set.constraints[2], "frame"), "constraints[1].frames (frame 11)");
  EXPECT_EQ(PathOf(set.constraints[2]), "constraints[1] (frame 11)");
}

TEST(Tracks, ErrorsNameTheTracksPath) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"version": 1, "constraints": [{"frames": [5, 3], "effector": "head", "hold": true}]})",
       "constraints[0].frames: expected [a, b] with a <= b, found [5, 3]"},
      {R"({"version": 1, "constraints": [{"frames": [5], "effector": "head", "hold": true}]})",
       "constraints[0].frames: expected an array of two frames [a, b], found an array of 1"},
      {R"({"version": 1, "constraints": [{"frames": [0, -1], "effector": "head", "hold": true}]})",
       "constraints[0].frames[1]: expected an integer >= 0, found -1"},
      {R"({"version": 1, "constraints": [{"frames": [0, 2], "effector": "head",
          "positions": [[0, 0, 0], [1, 1, 1]]}]})",
       "constraints[0].positions: expected 3 positions (frames 0 to 2), found 2"},
      {R"({"version": 1, "constraints": [{"frames": [0, 1], "effector": "head",
          "positions": [[0, 0, 0], [1, 1]]}]})",
       "constraints[0].positions[1]: expected 3 numbers, found 2"},
      {R"({"version": 1, "constraints": [{"frames": [0, 0], "effector": "head",
          "positions": [[0, 0, 0]], "hold": true}]})",
       "constraints[0]: expected exactly one of positions and hold, found both"},
      {R"({"version": 1, "constraints": [{"frames": [0, 0], "effector": "head"}]})",
       "constraints[0]: expected exactly one of positions and hold, found neither"},
      {R"({"version": 1, "constraints": [{"frames": [0, 0], "effector": "head", "hold": false}]})",
       "constraints[0].hold: expected true, found false"},
      {R"({"version": 1, "constraints": [{"frames": [0, 0], "effector": "root", "hold": true}]})",
       "constraints[0].hold: not allowed on root (it moves the body)"},
      {R"({"version": 1, "constraints": [{"frames": [0, 0], "effector": "head", "hold": true,
          "frame": 3}]})",
       "constraints[0].frame: unknown key"},
      {R"({"version": 1, "constraints": [{"frame": 0, "effector": "head", "hold": true,
          "offset": [0, 0, 0]}]})",
       "constraints[0].offset: not allowed with hold"},
  };
  for (const auto& [text, message] : cases) {
    try {
      Parse(text, "t.json");
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos)
          << e.what() << "\n  expected: " << message;
    }
  }
}

TEST(Tracks, ClipChecksNameTheTrackAndItsFrame) {
  ConstraintSet set = Parse(R"({"version": 1, "constraints": [
      {"frame": 1, "effector": "head", "offset": [0, 0, 0]},
      {"frames": [148, 151], "effector": "left_foot", "hold": true}]})",
                            "t.json");
  const testing::Loaded walk = testing::Walk();  // 150 frames
  ResolveOnClip({walk.clip.num_frames, walk.clip.frame_time, 170}, &set);
  try {
    CheckAgainstClip(set, walk.clip.num_frames, walk.roles, walk.skeleton);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "constraints[1].frames (frame 150) = 150 is outside [0, 149] (the clip has 150 "
                  "frames)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mwarp::constraints
