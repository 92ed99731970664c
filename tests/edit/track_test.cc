// Constraint tracks through the whole edit (constraints.h "frames", "positions", "hold"): every
// covered frame is as exact as a key, checked by FK of the written file, and the motion stays
// smooth (joint speeds, frame by frame).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "edit/edit.h"
#include "support/clips.h"
#include "support/tolerances.h"

namespace mwarp::edit {
namespace {

using figure::Role;

std::string Vec(const Vec3& v) {
  std::string s = "[";
  s += std::to_string(v.x());
  s += ", ";
  s += std::to_string(v.y());
  s += ", ";
  s += std::to_string(v.z());
  s += "]";
  return s;
}

struct Edited {
  bvh::Clip clip;
  skeleton::Skeleton skeleton;
  Edited(const Outcome& o, const std::string& name)
      : clip(bvh::Parse(o.bvh.str(), name)), skeleton(clip, skeleton::DetectPositionPolicy(clip)) {}
  Vec3 At(int joint, int frame) const {
    skeleton::Pose pose;
    skeleton::ComputePose(skeleton, clip.Frame(frame), &pose);
    return pose.p_world[static_cast<std::size_t>(joint)];
  }
};

// Largest change of any rotation channel from one frame to the next (degrees), over [a, b].
double MaxChannelStep(const bvh::Clip& clip, int a, int b) {
  double worst = 0;
  for (int f = a; f < b; ++f) {
    for (const bvh::Joint& j : clip.joints) {
      for (std::size_t i = 0; i < j.channels.size(); ++i) {
        if (!bvh::IsRotation(j.channels[i])) continue;
        const std::size_t c = static_cast<std::size_t>(j.first_channel) + i;
        worst = std::max(worst, std::abs(clip.Frame(f + 1)[c] - clip.Frame(f)[c]));
      }
    }
  }
  return worst;
}

TEST(Tracks, HoldKeepsPlantedFeetWhileTheHipsGoDown) {
  const testing::Loaded walk(testing::SourcePath("data/walk_planted.bvh").string());
  const std::string text = R"({"version": 1, "constraints": [
      {"frame": 40, "effector": "root", "offset": [0, -6, 0], "k": 25},
      {"frames": [15, 65], "effector": "left_foot", "hold": true, "k": 10},
      {"frames": [15, 65], "effector": "right_foot", "hold": true, "k": 10}]})";
  Request r;
  r.clip = &walk.clip;
  r.clip_name = walk.clip.source;
  r.constraints = constraints::Parse(text, "hold.json");
  const Outcome o = edit::Run(r);
  for (const std::string& m : UnmetMessages(o)) ADD_FAILURE() << m;
  ASSERT_EQ(o.exit, ExitCode::kOk);
  EXPECT_EQ(o.record.constraint_records.size(), 1u + 2u * 51u);
  const Edited out(o, "hold.bvh");
  const int ankle[2] = {walk.roles[Role::kLeftAnkle], walk.roles[Role::kRightAnkle]};
  const figure::BodyMeasures m = figure::Measure(walk.skeleton, walk.roles, walk.clip.Frame(0));
  skeleton::Pose captured;
  for (int f = 15; f <= 65; ++f) {
    skeleton::ComputePose(walk.skeleton, walk.clip.Frame(f), &captured);
    for (int s = 0; s < 2; ++s) {
      const double leg = m.upper_leg[s] + m.lower_leg[s];
      // Written with 6 decimals: 1e-6 degrees over a leg of 85 cm is ~1.5e-6 cm; the bound is
      // issue 3's kPositionRel plus that rounding.
      EXPECT_LE((out.At(ankle[s], f) - captured.p_world[static_cast<std::size_t>(ankle[s])]).norm(),
                testing::kPositionRel * leg + 1e-5)
          << "side " << s << " frame " << f;
    }
  }
  // The hips did go down: the root at frame 40 is 6 lower.
  EXPECT_NEAR(
      out.At(0, 40).y() -
          [&] {
            skeleton::ComputePose(walk.skeleton, walk.clip.Frame(40), &captured);
            return captured.p_world[0].y();
          }(),
      -6, 1e-5);
  // Smooth: no channel moves more per frame than 3x the capture's largest step.
  EXPECT_LE(MaxChannelStep(out.clip, 0, walk.clip.num_frames - 1),
            3 * MaxChannelStep(walk.clip, 0, walk.clip.num_frames - 1));
}

TEST(Tracks, PositionsAreExactAtEveryFrameAndSmooth) {
  const testing::Loaded walk(testing::SourcePath("data/walk_planted.bvh").string());
  const int ankle = walk.roles[Role::kRightAnkle];
  const int a = 30, b = 60;
  std::vector<Vec3> targets;
  std::string positions;
  skeleton::Pose pose;
  for (int f = a; f <= b; ++f) {
    skeleton::ComputePose(walk.skeleton, walk.clip.Frame(f), &pose);
    // A bump of 4 cm up and 2 cm aside, smooth in time.
    const double x = std::sin(kPi * (f - a) / (b - a));
    targets.push_back(pose.p_world[static_cast<std::size_t>(ankle)] + Vec3(2 * x, 4 * x, 0));
    if (f > a) positions += ", ";
    positions += Vec(targets.back());
  }
  const std::string text = R"({"version": 1, "constraints": [{"frames": [30, 60],
      "effector": "right_foot", "k": 12, "positions": [)" +
                           positions + "]}]}";
  Request r;
  r.clip = &walk.clip;
  r.clip_name = walk.clip.source;
  r.constraints = constraints::Parse(text, "track.json");
  const Outcome o = edit::Run(r);
  ASSERT_EQ(o.exit, ExitCode::kOk);
  const Edited out(o, "track.bvh");
  const figure::BodyMeasures m = figure::Measure(walk.skeleton, walk.roles, walk.clip.Frame(0));
  const double leg = m.upper_leg[1] + m.lower_leg[1];
  for (int f = a; f <= b; ++f) {
    // The targets were written with std::to_string's 6 decimals (1e-6 cm) and the clip too.
    EXPECT_LE((out.At(ankle, f) - targets[static_cast<std::size_t>(f - a)]).norm(),
              testing::kPositionRel * leg + 1e-5)
        << "frame " << f;
  }
  // Outside the track's window the clip is untouched; inside, it fades in and out smoothly.
  for (int f : {0, a - 13, b + 13, walk.clip.num_frames - 1}) {
    EXPECT_EQ(out.clip.text.substr(out.clip.frame_lines[static_cast<std::size_t>(f)].begin,
                                   out.clip.frame_lines[static_cast<std::size_t>(f)].end -
                                       out.clip.frame_lines[static_cast<std::size_t>(f)].begin),
              walk.clip.text.substr(walk.clip.frame_lines[static_cast<std::size_t>(f)].begin,
                                    walk.clip.frame_lines[static_cast<std::size_t>(f)].end -
                                        walk.clip.frame_lines[static_cast<std::size_t>(f)].begin))
        << "frame " << f;
  }
  EXPECT_LE(MaxChannelStep(out.clip, 0, walk.clip.num_frames - 1),
            3 * MaxChannelStep(walk.clip, 0, walk.clip.num_frames - 1));
}

}  // namespace
}  // namespace mwarp::edit
