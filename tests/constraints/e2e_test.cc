// Constraint files through the mwarp binary on the shared clips: figure axes on Y-up and Z-up
// clips (the same file gives the same motion relative to the figure), targets far beyond their
// chain's reach (a file in the wrong unit), and keys past a clip's end (--out-of-range, the
// manifest's "out_of_range", the folder form). Truth is computed here: forward kinematics of the
// written files and the figure's axes from its own hips and shoulders, with the up axis of each
// clip as ../shared/mocap/SOURCES.md gives it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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
using figure::Role;
using nlohmann::json;

// A written position of a met constraint is within 1e-6 x its chain's length (edit.h) of the
// target: 1e-6 x the figure's height bounds it on every clip.
constexpr double kShareOfHeight = 1e-6;
// A met orientation is within 1e-4 degrees (edit.h kOrientationToleranceDeg).
constexpr double kOrientationRad = 1e-4 * kDegToRad;

struct Result {
  int rc = -1;
  std::string out, err;
};

// A file in this test's own folder: CTest runs the cases of this binary as separate processes
// at once, so a shared folder would let one case read another's stdout.txt.
fs::path Temp(const std::string& name) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(::testing::TempDir()) / "mwarp_constraints_e2e" /
                       (std::string(test->test_suite_name()) + "." + test->name());
  fs::create_directories(dir);
  return dir / name;
}

void WriteFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

Result Mwarp(const std::string& args) {
  const fs::path out = Temp("stdout.txt"), err = Temp("stderr.txt");
  const std::string cmd =
      std::string(MWARP_BIN) + " " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Result r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = io::ReadWholeFile(out.string());
  r.err = io::ReadWholeFile(err.string());
  return r;
}

std::string Quoted(const fs::path& p) {
  std::string q(1, '\'');
  q += p.string();
  q += '\'';
  return q;
}

struct Posed {
  bvh::Clip clip;
  skeleton::Skeleton skeleton;
  figure::RoleMap roles;
  explicit Posed(const fs::path& path)
      : clip(load::ReadClip(path.string())),
        skeleton(clip, skeleton::DetectPositionPolicy(clip)),
        roles(figure::DetectRoles(skeleton)) {}
  skeleton::Pose At(int frame) const {
    skeleton::Pose pose;
    skeleton::ComputePose(skeleton, clip.Frame(frame), &pose);
    return pose;
  }
  Vec3 P(const skeleton::Pose& pose, Role r) const {
    return pose.p_world[static_cast<std::size_t>(roles[r])];
  }
  Mat3 R(const skeleton::Pose& pose, Role r) const {
    return pose.world_R_joint[static_cast<std::size_t>(roles[r])];
  }
};

// The figure's left, up and forward at a pose (the test's own reading of the definition).
struct Axes {
  Vec3 left, up, forward;
};
Axes FigureAxes(const Posed& c, const skeleton::Pose& pose, const Vec3& up) {
  const Vec3 across = (c.P(pose, Role::kLeftHip) - c.P(pose, Role::kRightHip)) +
                      (c.P(pose, Role::kLeftShoulder) - c.P(pose, Role::kRightShoulder));
  const Vec3 left = (across - across.dot(up) * up).normalized();
  return {left, up, left.cross(up)};
}

double Angle(const Mat3& a, const Mat3& b) { return Eigen::AngleAxisd(a.transpose() * b).angle(); }

struct AxesCase {
  std::string clip;
  Vec3 up;  // SOURCES.md
  int hand_frame, head_frame;
};

TEST(FigureAxes, SameMotionRelativeToTheFigureOnYUpAndZUpClips) {
  const AxesCase cases[] = {
      {"cmu_02_01_walk.bvh", Vec3::UnitY(), 150, 250},
      {"pybvh_test1_zup_mixed_orders.bvh", Vec3::UnitZ(), 30, 55},
      {"cmu_05_20_dance_daz.bvh", Vec3::UnitY(), 300, 600},
  };
  const Vec3 hand(0.03, 0.08, 0.04), foot(0.01, 0.03, 0.02);  // figure axes, heights
  for (const AxesCase& ac : cases) {
    SCOPED_TRACE(ac.clip);
    const fs::path clip = testing::MocapPath(ac.clip);
    const json file = {{"version", 1},
                       {"units", "height"},
                       {"axes", "figure"},
                       {"constraints",
                        {{{"frame", ac.hand_frame},
                          {"effector", "right_hand"},
                          {"offset", {hand.x(), hand.y(), hand.z()}},
                          {"orientation", "keep"},
                          {"k", 10}},
                         {{"frame", ac.head_frame},
                          {"effector", "head"},
                          {"orientation", {{"rotate_deg", {0, 25, 0}}}},
                          {"k", 10}},
                         {{"frame", ac.hand_frame},
                          {"effector", "left_foot"},
                          {"offset", {foot.x(), foot.y(), foot.z()}},
                          {"k", 10}}}}};
    const fs::path constraints = Temp("figure_axes.json");
    const fs::path out = Temp("figure_axes.bvh"), report = Temp("figure_axes.report.json");
    WriteFile(constraints, file.dump());
    const Result r = Mwarp("edit -q " + Quoted(clip) + " " + Quoted(constraints) + " -o " +
                           Quoted(out) + " --report " + Quoted(report));
    ASSERT_EQ(r.rc, 0) << r.err;
    const json rep = json::parse(io::ReadWholeFile(report.string()));
    ASSERT_EQ(rep["summary"]["met"], 3) << rep["summary"].dump();

    const Posed before(clip), after(out);
    const double height =
        figure::Measure(before.skeleton, before.roles, before.clip.Frame(0)).height;
    const skeleton::Pose b = before.At(ac.hand_frame), a = after.At(ac.hand_frame);
    const Axes axes = FigureAxes(before, b, ac.up);
    auto in_world = [&](const Vec3& v) {
      return height * (v.x() * axes.left + v.y() * axes.up + v.z() * axes.forward);
    };
    const Vec3 hand_moved = after.P(a, Role::kRightWrist) - before.P(b, Role::kRightWrist);
    EXPECT_LE((hand_moved - in_world(hand)).norm(), kShareOfHeight * height)
        << "hand moved " << hand_moved.transpose() << ", expected " << in_world(hand).transpose();
    // Rises along the clip's up: 0.08 of the height, whatever the clip's axes.
    EXPECT_NEAR(hand_moved.dot(ac.up), 0.08 * height, kShareOfHeight * height);
    EXPECT_LE(Angle(after.R(a, Role::kRightWrist), before.R(b, Role::kRightWrist)),
              kOrientationRad);
    const Vec3 foot_moved = after.P(a, Role::kLeftAnkle) - before.P(b, Role::kLeftAnkle);
    EXPECT_LE((foot_moved - in_world(foot)).norm(), kShareOfHeight * height)
        << "foot moved " << foot_moved.transpose() << ", expected " << in_world(foot).transpose();
    // The head turns 25 degrees about the clip's up axis.
    const skeleton::Pose hb = before.At(ac.head_frame), ha = after.At(ac.head_frame);
    const Mat3 turned =
        Eigen::AngleAxisd(25 * kDegToRad, ac.up).toRotationMatrix() * before.R(hb, Role::kHead);
    EXPECT_LE(Angle(after.R(ha, Role::kHead), turned), kOrientationRad);
  }
}

TEST(FigureAxes, ForwardIsWhereAWalkGoes) {
  // The walk's root travels along the figure's forward, not its back or side: the axes' signs.
  const Posed walk(testing::MocapPath("cmu_02_01_walk.bvh"));
  const skeleton::Pose p0 = walk.At(100), p1 = walk.At(200), mid = walk.At(150);
  const Axes axes = FigureAxes(walk, mid, Vec3::UnitY());
  const Vec3 travel = p1.p_world[0] - p0.p_world[0];
  EXPECT_GT(travel.dot(axes.forward), 0.8 * travel.norm());
}

TEST(FigureAxes, CheckPrintsTheAxesItUsed) {
  const fs::path clip = testing::MocapPath("pybvh_test1_zup_mixed_orders.bvh");
  const fs::path library = testing::SourcePath("examples/constraints/library_reach.json");
  const Result r = Mwarp("check " + Quoted(clip) + " " + Quoted(library));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("axes figure (file +X = the figure's left, +Y = the clip's up axis +Z"),
            std::string::npos)
      << r.out;
  // The hand's offset, resolved: along world +Z (the clip's up), 8 % of its height.
  const fs::path file = Temp("up_axes.json");
  WriteFile(file, R"({"version": 1, "units": "height", "constraints": [
    {"frame": 10, "effector": "right_hand", "offset": [0, 0.5, 0]}]})");
  const Result up = Mwarp("check " + Quoted(clip) + " " + Quoted(file));
  ASSERT_EQ(up.rc, 0) << up.err;
  EXPECT_NE(up.out.find("axes up (file +Y = the clip's up axis +Z)"), std::string::npos) << up.out;
  EXPECT_NE(up.out.find("right_hand at frame 10, k 20, offset 0 0 32.4533\n"), std::string::npos)
      << up.out;  // 0.5 x the height 64.9065 along world +Z
}

TEST(FigureAxes, AnAbsolutePositionInFigureAxesIsAnError) {
  const fs::path file = Temp("figure_position.json");
  WriteFile(file, R"({"version": 1, "axes": "figure", "constraints": [
    {"frame": 10, "effector": "right_hand", "position": [0, 50, 0]}]})");
  const Result r = Mwarp("check " + Quoted(testing::MocapPath("pybvh_test1_zup_mixed_orders.bvh")) +
                         " " + Quoted(file));
  EXPECT_EQ(r.rc, 3);
  EXPECT_NE(r.err.find("constraints[0].position: an absolute position in axes \"figure\""),
            std::string::npos)
      << r.err;
}

TEST(FarTargets, CentimetreOffsetsOnAMetreClipAreNamed) {
  const fs::path clip = testing::MocapPath("cmu_60_12_salsa_daz_meters.bvh");
  const fs::path file = testing::SourcePath("examples/constraints/reach_and_wave.json");
  const Result check = Mwarp("check " + Quoted(clip) + " " + Quoted(file));
  EXPECT_EQ(check.rc, 0) << check.err;
  EXPECT_NE(check.err.find("constraints[0] (right_hand at frame 40): offset 60.6 is 51.3\u00d7 the "
                           "figure height 1.18"),
            std::string::npos)
      << check.err;
  EXPECT_NE(check.err.find("is the file in centimetres (the clip looks like metres)?"),
            std::string::npos)
      << check.err;
  const Result strict = Mwarp("check --far-targets error " + Quoted(clip) + " " + Quoted(file));
  EXPECT_EQ(strict.rc, 3) << strict.err;
  EXPECT_NE(strict.err.find("centimetres"), std::string::npos) << strict.err;
  EXPECT_EQ(strict.out, "");

  const fs::path out = Temp("far.bvh");
  fs::remove(out);
  const Result edit = Mwarp("edit " + Quoted(clip) + " " + Quoted(file) + " -o " + Quoted(out));
  EXPECT_EQ(edit.rc, 4) << edit.err;  // written, the goals unmet
  EXPECT_NE(edit.err.find("is the file in centimetres"), std::string::npos) << edit.err;
  fs::remove(out);
  const Result refused =
      Mwarp("edit --far-targets error " + Quoted(clip) + " " + Quoted(file) + " -o " + Quoted(out));
  EXPECT_EQ(refused.rc, 3) << refused.err;
  EXPECT_FALSE(fs::exists(out));
  // The same file on the centimetre clip it was written for: no warning.
  const Result fits =
      Mwarp("check " + Quoted(testing::SourcePath("data/walk.bvh")) + " " + Quoted(file));
  EXPECT_EQ(fits.rc, 0) << fits.err;
  EXPECT_EQ(fits.err.find("warning"), std::string::npos) << fits.err;
}

// A file keyed in seconds past the end of the 2.5 s pybvh clip (75 frames at 30 fps).
constexpr const char* kLateKeys = R"({"version": 1, "units": "height", "constraints": [
  {"time": 1.0, "effector": "right_hand", "offset": [0, 0.05, 0], "k": 5},
  {"time": 3.0, "effector": "right_hand", "offset": [0, 0.05, 0], "k": 5},
  {"time": 3.5, "effector": "left_hand", "offset": [0, 0.05, 0], "k": 5},
  {"time": 2.9, "effector": "right_hand", "offset": [0, 0.04, 0], "k": 5}]})";

TEST(OutOfRange, ErrorSkipOrClampKeysPastTheClipsEnd) {
  const fs::path clip = testing::MocapPath("pybvh_test1_zup_mixed_orders.bvh");
  const fs::path file = Temp("late_keys.json");
  WriteFile(file, kLateKeys);
  const fs::path out = Temp("late.bvh"), report = Temp("late.report.json");
  const std::string files =
      Quoted(clip) + " " + Quoted(file) + " -o " + Quoted(out) + " --report " + Quoted(report);
  fs::remove(out);
  const Result error = Mwarp("edit " + files);
  EXPECT_EQ(error.rc, 3);
  EXPECT_NE(error.err.find("constraints[1].time = 3 s is frame 90, outside [0, 74]"),
            std::string::npos)
      << error.err;
  EXPECT_FALSE(fs::exists(out));

  const Result skip = Mwarp("edit -q --out-of-range skip " + files);
  ASSERT_EQ(skip.rc, 0) << skip.err;
  json rep = json::parse(io::ReadWholeFile(report.string()));
  EXPECT_EQ(rep["summary"]["constraints"], 1);
  ASSERT_EQ(rep["out_of_range"].size(), 3u) << rep["out_of_range"].dump();
  const json first = rep["out_of_range"][0];
  EXPECT_EQ(first["constraint"], "constraints[1]");
  EXPECT_EQ(first["effector"], "right_hand");
  EXPECT_EQ(first["frame"], 90);
  EXPECT_EQ(first["time"], 3.0);
  EXPECT_EQ(first["action"], "skipped");
  EXPECT_FALSE(first.contains("to"));
  EXPECT_EQ(rep["out_of_range"][2]["constraint"], "constraints[3]");

  const Result clamp = Mwarp("edit -q --out-of-range clamp " + files);
  ASSERT_EQ(clamp.rc, 0) << clamp.err;
  rep = json::parse(io::ReadWholeFile(report.string()));
  EXPECT_EQ(rep["summary"]["constraints"], 3);
  ASSERT_EQ(rep["out_of_range"].size(), 3u);
  EXPECT_EQ(rep["out_of_range"][0]["action"], "clamped");
  EXPECT_EQ(rep["out_of_range"][0]["to"], 74);
  EXPECT_EQ(rep["out_of_range"][1]["action"], "clamped");  // left hand: its own last frame
  EXPECT_EQ(rep["out_of_range"][2]["constraint"], "constraints[3]");
  EXPECT_EQ(rep["out_of_range"][2]["action"], "skipped");  // right hand's last frame is taken
  EXPECT_EQ(rep["constraints"][1]["frame"], 74);
  EXPECT_EQ(rep["constraints"][1]["warnings"][0],
            "clamped to frame 74 from frame 90 (3 s) past the clip's end");

  const Result checked = Mwarp("check --out-of-range skip " + Quoted(clip) + " " + Quoted(file));
  EXPECT_EQ(checked.rc, 0) << checked.err;
  EXPECT_NE(checked.err.find("constraints[2] (left_hand at frame 105, 3.5 s) is past the clip's "
                             "end (frame 74): skipped"),
            std::string::npos)
      << checked.err;
}

TEST(OutOfRange, ManifestKeyAndFolderForm) {
  const fs::path dir = Temp("batch");
  fs::remove_all(dir);
  fs::create_directories(dir / "clips");
  fs::copy_file(testing::MocapPath("pybvh_test1_zup_mixed_orders.bvh"), dir / "clips/short.bvh");
  WriteFile(dir / "late.json", kLateKeys);
  WriteFile(dir / "manifest.jsonl",
            R"({"clip": "clips/short.bvh", "constraints": "late.json", "output": "out/a.bvh",)"
            R"( "report": "out/a.report.json", "out_of_range": "skip"})"
            "\n"
            R"({"clip": "clips/short.bvh", "constraints": "late.json", "output": "out/b.bvh",)"
            R"( "report": "out/b.report.json"})"
            "\n");
  const Result m = Mwarp("batch -q --jobs 1 " + Quoted(dir / "manifest.jsonl"));
  EXPECT_EQ(m.rc, 8) << m.err;  // the job without out_of_range fails, the other is written
  ASSERT_TRUE(fs::exists(dir / "out/a.report.json"));
  EXPECT_FALSE(fs::exists(dir / "out/b.bvh"));
  const json a = json::parse(io::ReadWholeFile((dir / "out/a.report.json").string()));
  EXPECT_EQ(a["out_of_range"].size(), 3u);

  const Result folder =
      Mwarp("batch -q --jobs 1 --clips " + Quoted(dir / "clips") + " --constraints " +
            Quoted(dir / "late.json") + " --out " + Quoted(dir / "edited") + " --reports " +
            Quoted(dir / "reports") + " --out-of-range clamp");
  EXPECT_EQ(folder.rc, 0) << folder.err;
  const json f = json::parse(io::ReadWholeFile((dir / "reports/short.report.json").string()));
  EXPECT_EQ(f["out_of_range"][0]["action"], "clamped");
}

}  // namespace
}  // namespace mwarp
