// `mwarp pose --json` against an FK written here from the BVH definition alone (not skeleton.h):
// for every joint, parent_T_joint = translate(OFFSET, with the position channels added to it or
// replacing it as the clip's position policy says) x the rotation channels' axis rotations in
// their listed order; world = parent world x local. Every shared clip, a spread of frames.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "figure/roles.h"
#include "io/io.h"
#include "load/load.h"
#include "skeleton/skeleton.h"
#include "support/paths.h"

namespace mwarp {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct World {
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Matrix3d> r;
};

World IndependentFk(const bvh::Clip& clip, const skeleton::PositionPolicy& policy, int f) {
  World w;
  const std::size_t nc = static_cast<std::size_t>(clip.num_channels);
  const double* v = clip.values.data() + static_cast<std::size_t>(f) * nc;
  for (const bvh::Joint& j : clip.joints) {
    const bool root = j.parent == kNoParent;
    const skeleton::PositionMode mode = root ? policy.root : policy.others;
    Eigen::Vector3d t = j.offset;
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (std::size_t i = 0; i < j.channels.size(); ++i) {
      const bvh::Channel c = j.channels[i];
      const double x = v[static_cast<std::size_t>(j.first_channel) + i];
      const int axis = bvh::AxisOf(c);
      if (bvh::IsRotation(c)) {
        r = r * Eigen::AngleAxisd(x * M_PI / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
      } else {
        t[axis] = mode == skeleton::PositionMode::kReplace ? x : t[axis] + x;
      }
    }
    if (root) {
      w.p.push_back(t);
      w.r.push_back(r);
    } else {
      const auto p = static_cast<std::size_t>(j.parent);
      w.p.push_back(w.p[p] + w.r[p] * t);
      w.r.push_back(w.r[p] * r);
    }
  }
  return w;
}

json RunPose(const std::string& args, const fs::path& out) {
  const std::string cmd =
      std::string(MWARP_BIN) + " pose -q --json " + args + " > '" + out.string() + "'";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  return json::parse(io::ReadWholeFile(out.string()));
}

TEST(Pose, AgreesWithAnIndependentFkOnEverySharedClip) {
  const fs::path out = fs::path(::testing::TempDir()) / "mwarp_pose_test.json";
  int clips = 0;
  for (const fs::path& path : testing::AllMocapFiles()) {
    const bvh::Clip clip = load::ReadClip(path.string());
    if (clip.num_frames == 0) continue;
    const skeleton::PositionPolicy policy = skeleton::DetectPositionPolicy(clip);
    const skeleton::Skeleton skel(clip, policy);
    const figure::RoleMap map = figure::DetectRoles(skel);
    double height = 1.0;  // a figure's height where roles allow, else the file unit
    if (map.Missing().empty()) height = figure::Measure(skel, map, clip.Frame(0)).height;
    // Ten frames from the middle of the clip (a trajectory is one call), every joint.
    const int first = (clip.num_frames - 1) / 2;
    const int last = std::min(clip.num_frames - 1, first + 9);
    const json j = RunPose("--frames " + std::to_string(first) + ":" + std::to_string(last) + " '" +
                               path.string() + "'",
                           out);
    ASSERT_EQ(j["frames"].size(), static_cast<std::size_t>(last - first + 1)) << path;
    for (int f = first; f <= last; ++f) {
      const World w = IndependentFk(clip, policy, f);
      const json& frame = j["frames"][static_cast<std::size_t>(f - first)];
      ASSERT_EQ(frame["frame"], f);
      const json& joints = frame["joints"];
      ASSERT_EQ(joints.size(), clip.joints.size()) << path;
      for (std::size_t i = 0; i < clip.joints.size(); ++i) {
        const json& row = joints[i];
        ASSERT_EQ(row["joint"], clip.joints[i].name);
        const Eigen::Vector3d p(row["position"][0], row["position"][1], row["position"][2]);
        const Eigen::Quaterniond q(row["quaternion"][0], row["quaternion"][1], row["quaternion"][2],
                                   row["quaternion"][3]);
        // Both are double-precision products of the same few dozen rotations: they agree to
        // rounding, far below 1e-9 of the figure.
        EXPECT_LT((p - w.p[i]).norm(), 1e-9 * height) << path << " frame " << f << " " << row;
        EXPECT_LT(Eigen::AngleAxisd(q.toRotationMatrix().transpose() * w.r[i]).angle(), 1e-9)
            << path << " frame " << f << " " << row;
        EXPECT_GE(q.w(), 0.0);
      }
    }
    ++clips;
  }
  EXPECT_GE(clips, 25);
}

// --time picks the nearest frame; --effectors names the effectors' joints; --csv is one table.
TEST(Pose, TimeEffectorsAndCsv) {
  const fs::path out = fs::path(::testing::TempDir()) / "mwarp_pose_test2.json";
  const std::string walk = testing::SourcePath("data/walk.bvh").string();
  const json by_time = RunPose("--time 0.1 --effectors '" + walk + "'", out);  // 30 fps: frame 3
  ASSERT_EQ(by_time["frames"].size(), 1u);
  EXPECT_EQ(by_time["frames"][0]["frame"], 3);
  const json& rows = by_time["frames"][0]["joints"];
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0]["effector"], "left_hand");
  EXPECT_EQ(rows[0]["joint"], "lWrist");
  EXPECT_EQ(rows[5]["effector"], "root");
  const json by_frame = RunPose("--frame 3 --joints lWrist '" + walk + "'", out);
  EXPECT_EQ(by_frame["frames"][0]["joints"][0]["position"], rows[0]["position"]);
  const std::string cmd =
      std::string(MWARP_BIN) + " pose --csv --frames 2:4 '" + walk + "' > '" + out.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string csv = io::ReadWholeFile(out.string());
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "frame,time,effector,joint,x,y,z,qw,qx,qy,qz,order,euler0_deg,euler1_deg,euler2_deg");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 19);  // header + 3 frames x 19 joints
}

}  // namespace
}  // namespace mwarp
