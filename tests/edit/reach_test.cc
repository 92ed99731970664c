// Issue 20: whole-body reach. A hand goal at the floor in front of a walking figure is beyond the
// arm, collar and chest; layer 2's body reach lowers and pitches the hips while the legs keep the
// feet where the capture has them. Judged by an independent FK of the edited values on every
// frame of the key's window, on the shared walks and the project's own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "contacts/contacts.h"
#include "edit/edit.h"
#include "support/clips.h"
#include "support/constraints.h"

namespace mwarp::edit {
namespace {

using constraints::ConstraintSet;
using constraints::Effector;
using figure::Role;
using testing::Loaded;
using testing::MakeConstraint;

// The bound for a planted foot: no more than 2e-3 of the leg per frame within a stance.
// A planted foot is held at every frame of the window, so its whole drift must stay below it.
constexpr double kFootSlide = 2e-3;

// The right wrist at the floor a quarter of the height in front of the hips: the lower ankle's
// height at the key's frame, horizontally hips + 0.25 height x the chest's forward.
ConstraintSet HandToFloor(const Loaded& l, int frame, int k) {
  skeleton::Pose pose;
  skeleton::ComputePose(l.skeleton, l.clip.Frame(frame), &pose);
  const figure::BodyMeasures& b = l.figure.measures();
  auto at = [&](Role r) { return pose.p_world[static_cast<std::size_t>(l.roles[r])]; };
  const Mat3 chest = pose.world_R_joint[static_cast<std::size_t>(l.roles[Role::kChest])];
  Vec3 fwd = chest * l.figure.anatomy().chest_forward();
  fwd = (fwd - fwd.dot(b.up) * b.up).normalized();
  const double floor = std::min(at(Role::kLeftAnkle).dot(b.up), at(Role::kRightAnkle).dot(b.up));
  Vec3 target = at(Role::kHips) + 0.25 * b.height * fwd;
  target += (floor - target.dot(b.up)) * b.up;
  ConstraintSet set;
  set.constraints.push_back(MakeConstraint(0, frame, Effector::kRightHand, target, false, k));
  return set;
}

TEST(BodyReach, AHandGoalAtTheFloorIsMetByCrouchingWithTheFeetKept) {
  const std::vector<std::string> walks = {"cmu_02_01_walk.bvh", "cmu_131_01_walk_3dsmax.bvh",
                                          "cmu_02_02_walk_daz.bvh",
                                          "bvhtoolbox_walk01_root_offset.bvh"};
  for (const std::string& name : walks) {
    SCOPED_TRACE(name);
    const Loaded l = testing::Shared(name);
    const int m = l.clip.num_frames / 2;
    const int k = std::min(30, l.clip.num_frames / 4);
    const ConstraintSet set = HandToFloor(l, m, k);

    // Without the body the goal is out of reach: the arm and the chest alone fall short.
    EditOptions arm_only;
    arm_only.body_reach = false;
    const EditResult before = Edit(l.figure, set, arm_only);
    EXPECT_FALSE(before.report.constraint_records[0].met);

    const EditResult after = Edit(l.figure, set, EditOptions{});
    const report::ConstraintRecord& r = after.report.constraint_records[0];
    EXPECT_TRUE(r.met) << r.status << " error " << r.error;
    EXPECT_NE(std::find(r.adjustments.begin(), r.adjustments.end(), "legs"), r.adjustments.end());
    // What may be warned: the legs' speed where they keep the feet under the moving hips (a
    // nearly straight stance leg bends fast as the hips start to drop) and limits held; never
    // a foot the legs could not keep.
    for (const std::string& w : r.warnings) {
      EXPECT_EQ(w.find("moves by up to"), std::string::npos) << w;
    }
    std::vector<std::string> legs;
    for (const Role role : {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle, Role::kRightHip,
                            Role::kRightKnee, Role::kRightAnkle}) {
      legs.push_back(l.skeleton.joint(l.roles[role]).name + " turns");
    }
    for (const report::FrameRecord& fr : after.report.frame_records) {
      for (const std::string& w : fr.warnings) {
        EXPECT_TRUE(std::any_of(legs.begin(), legs.end(),
                                [&](const std::string& j) { return w.starts_with(j); }))
            << fr.frame << ": " << w;
      }
    }

    // Independent FK of the written values: the wrist at its target (the report's tolerance),
    // the planted ankles (contacts.h) where the capture has them on every frame of the window,
    // the hips lowered. A foot in the air goes with the hips.
    const contacts::Result found = contacts::Find(l.figure, contacts::Options{});
    const std::vector<std::uint8_t> planted[2] = {
        contacts::Mask(found, contacts::Part::kLeftFoot, l.clip.num_frames),
        contacts::Mask(found, contacts::Part::kRightFoot, l.clip.num_frames)};
    const figure::BodyMeasures& b = l.figure.measures();
    const auto nc = static_cast<std::size_t>(l.clip.num_channels);
    skeleton::Pose orig, edit;
    const auto wrist = static_cast<std::size_t>(l.roles[Role::kRightWrist]);
    const auto hips = static_cast<std::size_t>(l.roles[Role::kHips]);
    for (int f = std::max(0, m - k); f <= std::min(l.clip.num_frames - 1, m + k); ++f) {
      skeleton::ComputePose(l.skeleton, l.clip.Frame(f), &orig);
      skeleton::ComputePose(
          l.skeleton,
          std::span<const double>(after.values).subspan(static_cast<std::size_t>(f) * nc, nc),
          &edit);
      for (const Role ankle : {Role::kLeftAnkle, Role::kRightAnkle}) {
        if (!planted[ankle == Role::kLeftAnkle ? 0 : 1][static_cast<std::size_t>(f)]) continue;
        const auto j = static_cast<std::size_t>(l.roles[ankle]);
        const double leg = b.upper_leg[ankle == Role::kLeftAnkle ? 0 : 1] +
                           b.lower_leg[ankle == Role::kLeftAnkle ? 0 : 1];
        EXPECT_LE((edit.p_world[j] - orig.p_world[j]).norm(), kFootSlide * leg)
            << "frame " << f << " " << l.skeleton.joint(static_cast<int>(j)).name;
      }
      if (f == m) {
        EXPECT_LE((edit.p_world[wrist] - set.constraints[0].target).norm(), r.position_tolerance);
        EXPECT_LT(edit.p_world[hips].dot(b.up), orig.p_world[hips].dot(b.up));
      }
    }
  }
}

}  // namespace
}  // namespace mwarp::edit
