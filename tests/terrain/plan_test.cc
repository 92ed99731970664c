#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "support/clips.h"
#include "terrain/terrain.h"

namespace mwarp::terrain {
namespace {

using testing::Loaded;

ground::Terrain Slope(double angle_deg, double height) {
  ground::Terrain t;
  t.form = ground::Form::kSlope;
  t.direction[0] = 0;
  t.direction[1] = 1;  // rising along +Z from z = 0
  t.slope = std::tan(angle_deg * kDegToRad);
  t.height = height;
  return t;
}

ground::Terrain Flat(double height) {
  ground::Terrain t;
  t.form = ground::Form::kBox;  // a box with top == height everywhere: flat
  t.height = height;
  t.top = height;
  return t;
}

struct Case {
  Loaded clip;
  contacts::Result found;
  explicit Case(const std::string& path) : clip(path), found(contacts::Find(clip.figure, {})) {}
  Plan Run(const ground::Terrain& t, const Options& o = {}) const {
    return MakePlan(clip.figure, found, t, o);
  }
};

TEST(Retarget, FlatTerrainAtTheClipsGroundChangesNothing) {
  for (const std::string& path : {testing::SourcePath("data/walk_planted.bvh").string(),
                                  testing::MocapPath("cmu_02_01_walk.bvh").string(),
                                  testing::MocapPath("cmu_131_01_walk_3dsmax.bvh").string()}) {
    SCOPED_TRACE(path);
    const Case c(path);
    const Plan p = c.Run(Flat(c.found.ground.height));
    EXPECT_TRUE(p.identity);
    for (const ContactGoal& g : p.contacts) EXPECT_EQ(g.rise, 0.0);
    for (double o : p.root_offset) EXPECT_EQ(o, 0.0);
    // A flat terrain 1 unit higher is not nothing.
    EXPECT_FALSE(c.Run(Flat(c.found.ground.height + 1)).identity);
  }
}

TEST(Retarget, SlopeRaisesEachPlantByTheGroundUnderIt) {
  const Case c(testing::SourcePath("data/walk_planted.bvh").string());
  const double g = c.found.ground.height;
  const Plan p = c.Run(Slope(10, g));
  ASSERT_FALSE(p.identity);
  ASSERT_EQ(p.contacts.size(), c.found.contacts.size());  // no toes on this rig
  const double tan10 = std::tan(10 * kDegToRad);
  const int n = c.clip.clip.num_frames;
  skeleton::Pose pose;
  for (const ContactGoal& goal : p.contacts) {
    const contacts::Contact& k = c.found.contacts[static_cast<std::size_t>(goal.contact)];
    // Hand-worked: the slope rises tan(10 deg) per unit of z from z = 0 at the old ground.
    // The level foot's toe, 15 cm ahead of the ankle, sets the rise on a slope up along +Z.
    EXPECT_GE(goal.rise, tan10 * k.position.z() - 1e-9);
    EXPECT_NEAR(goal.rise, tan10 * (k.position.z() + 15), 1e-3);
    EXPECT_NEAR((goal.target - (k.position + goal.rise * Vec3::UnitY())).norm(), 0, 1e-12);
    EXPECT_NEAR(goal.normal.dot(Vec3(0, std::cos(10 * kDegToRad), -std::sin(10 * kDegToRad))), 1,
                1e-12);
    for (int f = k.start; f <= k.end; ++f) {
      const FootGoal& fg = p.feet[goal.side][static_cast<std::size_t>(f)];
      // Planted: horizontally at the plant (no sliding; the plan holds the sole, here the toe's
      // End Site, so the ankle moves with the rounding of the file's six decimals of the foot's
      // angles, 1e-6), vertically the captured height plus the rise.
      skeleton::ComputePose(c.clip.skeleton, c.clip.clip.Frame(f), &pose);
      const Vec3 captured = pose.p_world[static_cast<std::size_t>(
          c.clip.roles[goal.side == 0 ? figure::Role::kLeftAnkle : figure::Role::kRightAnkle])];
      EXPECT_NEAR(fg.position.x(), goal.target.x(), 1e-6) << "frame " << f;
      EXPECT_NEAR(fg.position.z(), goal.target.z(), 1e-6) << "frame " << f;
      // (Each frame's rise is its own foot's; this walk's feet are level to the rounding of the
      // file's six decimals, so it is the calm frame's within 1e-6.)
      EXPECT_NEAR(fg.position.y(), captured.y() + goal.rise, 1e-6) << "frame " << f;
      EXPECT_FALSE(fg.orientation.has_value());
    }
  }
  // Swing feet keep their captured clearance above the new ground (this walk's plants are
  // exact, so the blend lowers no foot: the clearance is kept to the rounding of the file's
  // six decimals, 1e-5).
  for (int side = 0; side < 2; ++side) {
    for (int f = 0; f < n; ++f) {
      if (p.feet[side][static_cast<std::size_t>(f)].contact >= 0) continue;  // planted
      skeleton::ComputePose(c.clip.skeleton, c.clip.clip.Frame(f), &pose);
      const int ankle =
          c.clip.roles[side == 0 ? figure::Role::kLeftAnkle : figure::Role::kRightAnkle];
      const double captured = pose.p_world[static_cast<std::size_t>(ankle)].y() - g;
      const Vec3 t = p.feet[side][static_cast<std::size_t>(f)].position;
      EXPECT_GE(t.y() - ground::HeightUnder(Slope(10, g), p.axes, t), captured - 1e-5)
          << "side " << side << " frame " << f;
    }
  }
  // With --align-feet the planted feet turn by 10 degrees about X.
  Options align;
  align.align_feet = true;
  const Plan q = c.Run(Slope(10, g), align);
  const FootGoal& fg = q.feet[0][5];
  ASSERT_TRUE(fg.orientation.has_value());
  EXPECT_NEAR((fg.orientation->toRotationMatrix() * Vec3::UnitY())
                  .dot(Vec3(0, std::cos(10 * kDegToRad), -std::sin(10 * kDegToRad))),
              1, 1e-6);
}

TEST(Retarget, HipsKeepTheLegsInReachAndMoveSmoothly) {
  for (const std::string& path : {testing::SourcePath("data/walk_planted.bvh").string(),
                                  testing::MocapPath("cmu_02_01_walk.bvh").string()}) {
    SCOPED_TRACE(path);
    const Case c(path);
    const double height = c.found.figure_height;
    const double g = c.found.ground.height;
    // Steps of 9 % of the figure's height, one per 30 % of it.
    ground::Terrain steps;
    steps.form = ground::Form::kSteps;
    steps.direction[0] = 0;
    steps.direction[1] = 1;
    steps.origin[1] = c.found.contacts.front().position.z() + 0.1 * height;
    steps.rise = 0.09 * height;
    steps.run = 0.3 * height;
    steps.count = 100;
    steps.height = g;
    const Plan p = c.Run(steps);
    const figure::BodyMeasures m =
        figure::Measure(c.clip.skeleton, c.clip.roles, c.clip.clip.Frame(0));
    skeleton::Pose pose;
    const int n = c.clip.clip.num_frames;
    double worst_jerk = 0, worst_speed = 0;
    for (int f = 0; f < n; ++f) {
      skeleton::ComputePose(c.clip.skeleton, c.clip.clip.Frame(f), &pose);
      for (int side = 0; side < 2; ++side) {
        const int hip = c.clip.roles[side == 0 ? figure::Role::kLeftHip : figure::Role::kRightHip];
        const int ankle =
            c.clip.roles[side == 0 ? figure::Role::kLeftAnkle : figure::Role::kRightAnkle];
        const Vec3 hp = pose.p_world[static_cast<std::size_t>(hip)] +
                        p.root_offset[static_cast<std::size_t>(f)] * Vec3::UnitY();
        const double captured = (pose.p_world[static_cast<std::size_t>(ankle)] -
                                 pose.p_world[static_cast<std::size_t>(hip)])
                                    .norm();
        const double length = m.upper_leg[side] + m.lower_leg[side];
        const double reach = std::max(captured, kMaxReachShare * length);
        EXPECT_LE((p.feet[side][static_cast<std::size_t>(f)].position - hp).norm(),
                  reach * (1 + 1e-9))
            << "side " << side << " frame " << f;
      }
      if (f >= 1 && f + 1 < n) {
        const std::size_t i = static_cast<std::size_t>(f);
        worst_jerk = std::max(worst_jerk, std::abs(p.root_offset[i + 1] - 2 * p.root_offset[i] +
                                                   p.root_offset[i - 1]));
        worst_speed = std::max(worst_speed, std::abs(p.root_offset[i + 1] - p.root_offset[i]) /
                                                c.clip.clip.frame_time);
      }
    }
    // These steps are steep for a walk's stride (a foot climbs 2-3 steps per stride), so the
    // hips climb ~0.2 figure heights per second and bob down at double support to keep the back
    // leg in reach: measured 0.43 (planted walk) and 0.49 (CMU 02_01) heights per second.
    EXPECT_LT(worst_speed, 0.6 * height) << worst_speed;
    // No jump in that speed: its change per frame stays below a tenth of a step's rise
    // (measured 0.59 of 1.43 on the planted walk at 30 fps, 0.058 of 0.23 on CMU at 120 fps).
    EXPECT_LT(worst_jerk, 0.1 * steps.rise) << worst_jerk;
  }
}

}  // namespace
}  // namespace mwarp::terrain
