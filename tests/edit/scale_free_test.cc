// Scale-free constraint files (constraints.h: "units": "height", "time", "k_seconds",
// "relative_to"): one file applied to clips of different units, frame rates and naming
// conventions, resolved as the header says and solved exactly; the resolved file that
// `mwarp check --json` prints gives the very same edit.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "constraints/constraints.h"
#include "edit/edit.h"
#include "figure/roles.h"
#include "io/io.h"
#include "skeleton/skeleton.h"
#include "support/clips.h"
#include "support/paths.h"

namespace mwarp::edit {
namespace {

const std::string kLibraryFile = testing::SourcePath("examples/constraints/library_reach.json");

// Three conventions: the CMU skeleton in its own unit (about 5.6 cm) at 120 fps, a Daz rig in
// metres at 120 fps, a Bandai rig in centimetres at 30 fps; and the project's walk in centimetres
// at 30 fps and in metres at 120 fps (scripts/make_walk.cc --metres --fps 120).
const std::vector<std::string> kClips = {
    testing::MocapPath("cmu_02_01_walk.bvh").string(),
    testing::MocapPath("cmu_60_12_salsa_daz_meters.bvh").string(),
    testing::MocapPath("bandai1_kick_normal_001.bvh").string(),
    testing::SourcePath("data/walk.bvh").string(),
    testing::SourcePath("data/walk_m120.bvh").string(),
};

Request Library(const std::string& clip, const std::string& constraints_text) {
  Request r;
  r.clip = &testing::ClipAt(clip);
  r.clip_name = clip;
  r.constraints = constraints::Parse(constraints_text, "library_reach.json");
  return r;
}

// The file's times become the nearest frames, its radii in seconds whole frames, its lengths
// fractions of the figure's height (figure::Measure at frame 0, what `mwarp info` prints); every
// goal is then met on every clip.
TEST(ScaleFree, OneFileOnThreeConventions) {
  const std::string text = io::ReadWholeFile(kLibraryFile);
  for (const std::string& path : kClips) {
    SCOPED_TRACE(path);
    const testing::Loaded c(path);
    const double height = figure::Measure(c.skeleton, c.roles, c.clip.Frame(0)).height;
    const Outcome o = edit::Run(Library(path, text));
    EXPECT_EQ(o.exit, ExitCode::kOk);
    const auto& records = o.record.constraint_records;
    ASSERT_EQ(records.size(), 3u);
    const double ft = c.clip.frame_time;
    // The file: keys at 0.8, 1.6 and 2.4 s; k 0.4 s by default, 0.6 s for the head.
    const double times[] = {0.8, 1.6, 2.4};
    const double k_seconds[] = {0.4, 0.6, 0.4};
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(records[i].frame, std::lround(times[i] / ft)) << i;
      EXPECT_EQ(records[i].k, std::lround(k_seconds[i] / ft)) << i;
      EXPECT_TRUE(records[i].met) << i;
    }
    // Offsets: 8 % and 2 % of the height upwards from the captured wrist and ankle.
    skeleton::Pose pose;
    const std::pair<std::size_t, figure::Role> offsets[] = {{0, figure::Role::kRightWrist},
                                                            {2, figure::Role::kLeftAnkle}};
    const double up[] = {0.08, 0, 0.02};
    for (const auto& [i, role] : offsets) {
      skeleton::ComputePose(c.skeleton, c.clip.Frame(records[i].frame), &pose);
      const Vec3 captured = pose.p_world[static_cast<std::size_t>(c.roles[role])];
      // The offset is resolved exactly (a product and a sum of doubles): 1e-12 of the height.
      EXPECT_LT((records[i].target - captured - Vec3(0, up[i] * height, 0)).norm(), 1e-12 * height)
          << i;
    }
  }
}

// The metre-scale 120 fps walk is the centimetre 30 fps walk in other units and at another rate:
// the same file gives the same pose at each key (the solver sees the same captured pose at the
// same time), in metres. The windows differ in frames but not in seconds, and the hinge and
// neutral the solver measures come from differently sampled motion, so the keys' joint angles
// agree to 0.05 degree, not to the bit.
TEST(ScaleFree, MetresAt120FpsIsTheSameEdit) {
  const std::string text = io::ReadWholeFile(kLibraryFile);
  Request cm = Library(testing::SourcePath("data/walk.bvh").string(), text);
  Request m = Library(testing::SourcePath("data/walk_m120.bvh").string(), text);
  cm.keep_values = m.keep_values = true;
  const Outcome a = edit::Run(cm);
  const Outcome b = edit::Run(m);
  const testing::Loaded walk = testing::Walk();
  const std::size_t nc = static_cast<std::size_t>(walk.clip.num_channels);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& ra = a.record.constraint_records[i];
    const auto& rb = b.record.constraint_records[i];
    EXPECT_EQ(rb.frame, 4 * ra.frame);
    // The metre file's root positions are written to 1e-6 m ("%.6f"), the centimetre file's to
    // 1e-8 m: the wrists agree to that rounding (at most sqrt(3) x 5e-7 m).
    EXPECT_LT((rb.achieved - ra.achieved / 100).norm(), 1e-6) << i;
    double worst = 0;
    for (std::size_t ch = 3; ch < nc; ++ch) {  // rotations (the root's position is in other units)
      worst = std::max(worst, std::abs(a.values[static_cast<std::size_t>(ra.frame) * nc + ch] -
                                       b.values[static_cast<std::size_t>(rb.frame) * nc + ch]));
    }
    EXPECT_LT(worst, 0.05) << "constraint " << i;
  }
}

// `mwarp check --json` prints the file resolved on one clip (constraints::ToJson): editing with it
// gives the same bytes as editing with the library file.
TEST(ScaleFree, TheResolvedFileGivesTheSameBytes) {
  const std::string text = io::ReadWholeFile(kLibraryFile);
  for (const std::string& path : kClips) {
    SCOPED_TRACE(path);
    const testing::Loaded c(path);
    constraints::ConstraintSet set = constraints::Parse(text, "library_reach.json");
    constraints::ResolveOnClip(ScaleOf(c.figure), &set);
    const std::string resolved = constraints::ToJson(set);
    EXPECT_EQ(resolved.find("time"), std::string::npos) << resolved;
    EXPECT_EQ(edit::Run(Library(path, text)).bvh.str(),
              edit::Run(Library(path, resolved)).bvh.str());
  }
}

// relative_to: the target is the named joint's captured world position at the key plus the
// position, in world axes (here in height units).
TEST(ScaleFree, PositionRelativeToAnotherJoint) {
  const testing::Loaded c = testing::Shared("cmu_02_01_walk.bvh");
  const double height = figure::Measure(c.skeleton, c.roles, c.clip.Frame(0)).height;
  const std::string text = R"({"version": 1, "units": "height", "constraints": [
      {"frame": 100, "effector": "right_hand", "position": [0.05, 0.1, 0.1], "relative_to": "head"},
      {"frame": 200, "effector": "left_hand", "position": [0, 0, 0.1], "relative_to": "chest"},
      {"frame": 250, "effector": "left_foot", "position": [0, -0.2, 0.05], "relative_to": "left_knee"},
      {"frame": 300, "effector": "right_foot", "position": [0, -0.45, 0], "relative_to": "root"}]})";
  const Outcome o = edit::Run(Library(c.clip.source, text));
  skeleton::Pose pose;
  const std::pair<int, int> refs[] = {{c.roles[figure::Role::kHead], 100},
                                      {c.roles[figure::Role::kChest], 200},
                                      {c.roles[figure::Role::kLeftKnee], 250},
                                      {0, 300}};
  const Vec3 positions[] = {{0.05, 0.1, 0.1}, {0, 0, 0.1}, {0, -0.2, 0.05}, {0, -0.45, 0}};
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& r = o.record.constraint_records[i];
    skeleton::ComputePose(c.skeleton, c.clip.Frame(refs[i].second), &pose);
    const Vec3 want = pose.p_world[static_cast<std::size_t>(refs[i].first)] + positions[i] * height;
    EXPECT_LT((r.target - want).norm(), 1e-12 * height) << i;
    EXPECT_TRUE(r.met) << i << " " << r.status;
  }
}

// Hand-worked resolution: 30 fps, a height of 2 units.
TEST(ScaleFree, ResolveOnClipByHand) {
  constraints::ConstraintSet set = constraints::Parse(
      R"({"version": 1, "units": "height", "defaults": {"k_seconds": 0.25},
          "constraints": [
            {"time": 0.5, "effector": "right_hand", "offset": [0.5, 0, -0.25], "elbow": [1, 1, 1]},
            {"time": 0.05, "effector": "left_hand", "offset": [0, 0, 0], "k_seconds": 1},
            {"frame": 7, "effector": "head", "offset": [0, 0, 0], "k": 3}]})",
      "hand.json");
  constraints::ResolveOnClip({30, 1.0 / 30, 2.0}, &set);
  const auto& c = set.constraints;
  EXPECT_EQ(c[0].frame, 15);
  EXPECT_EQ(c[0].k, 8);  // 0.25 s = 7.5 frames: halves round away from zero
  EXPECT_EQ(c[0].target, Vec3(1, 0, -0.5));
  EXPECT_EQ(*c[0].elbow, Vec3(2, 2, 2));
  EXPECT_EQ(c[1].frame, 2);  // 1.5 frames
  EXPECT_EQ(c[1].k, 30);
  EXPECT_EQ(c[2].frame, 7);
  EXPECT_EQ(c[2].k, 3);
  EXPECT_EQ(set.units, constraints::Units::kFile);
  // Idempotent: a second resolution changes nothing.
  const std::string once = constraints::ToJson(set);
  constraints::ResolveOnClip({30, 1.0 / 30, 2.0}, &set);
  EXPECT_EQ(constraints::ToJson(set), once);
}

TEST(ScaleFree, ErrorsNameThePathAndTheClip) {
  auto message = [](const std::string& text, constraints::ClipScale scale) {
    constraints::ConstraintSet set = constraints::Parse(text, "f.json");
    try {
      constraints::ResolveOnClip(scale, &set);
    } catch (const InputError& e) {
      return e.message();
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(R"({"version": 1, "constraints": [
                {"frame": 1, "effector": "head", "offset": [0, 0, 0]},
                {"time": 5, "effector": "head", "offset": [0, 0, 0]}]})",
                    {150, 1.0 / 30, 170}),
            "constraints[1].time = 5 s is frame 150, outside [0, 149] (the clip has 150 frames, "
            "5.000 s)");
  EXPECT_EQ(message(R"({"version": 1, "units": "height", "constraints": []})", {0, 1.0 / 30, 0}),
            "units: \"height\" needs the figure's height, and this clip has none (no frames)");
}

}  // namespace
}  // namespace mwarp::edit
