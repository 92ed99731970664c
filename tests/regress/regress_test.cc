// Byte-for-byte regression of `mwarp edit` on every shared human clip: seeded constraint sets
// (hands, feet, head, root, several effectors at one frame, orientations, elbows, dense keys,
// the swivel and soft-reach options) run through the mwarp binary, and the SHA-256 of the edited
// BVH and of its JSON report, with the exit code, compared with the figures stored in
// tests/regress/expected/<clip>.txt. A refactor keeps every byte; an intended change of output
// rewrites them (MWARP_REGRESS_RECORD=1 ctest -R '^Regress\.'; review the diff of the BVHs).
//
// The constraint sets come from std::mt19937_64 (its output is fixed by the C++ standard) through
// this file's own mapping to numbers, so they are the same on every machine and library. The run
// reads the clip by its name from ../shared/mocap and the constraints from standard input, so no
// temporary path reaches the report.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bvh/bvh.h"
#include "figure/roles.h"
#include "hash/sha256.h"
#include "io/io.h"
#include "load/load.h"
#include "skeleton/skeleton.h"
#include "support/paths.h"

namespace mwarp {
namespace {

namespace fs = std::filesystem;
using figure::Role;
using nlohmann::json;

constexpr int kSeedsPerClip = 12;

const fs::path kExpected = testing::SourcePath("tests/regress/expected");

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double Uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  int Int(int lo, int hi) {  // [lo, hi]
    return lo + static_cast<int>(g_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  Vec3 Direction() {  // unit, uniform on the sphere (rejection from the cube)
    for (;;) {
      const double x = Uniform(-1, 1);
      const double y = Uniform(-1, 1);
      const double z = Uniform(-1, 1);
      const Vec3 v(x, y, z);
      const double n = v.norm();
      if (n > 0.1 && n <= 1.0) return v / n;
    }
  }

 private:
  std::mt19937_64 g_;
};

json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json QuatJson(const Mat3& r) {
  const Quat q(r);
  return {{"quaternion", json::array({q.w(), q.x(), q.y(), q.z()})}};
}

struct Clip {
  std::string name;
  bvh::Clip clip;
  skeleton::Skeleton skeleton;
  figure::RoleMap roles;
  figure::BodyMeasures body;
  explicit Clip(const fs::path& path)
      : name(path.filename().string()),
        clip(load::ReadClip(path.string())),
        skeleton(clip, skeleton::DetectPositionPolicy(clip)),
        roles(figure::DetectRoles(skeleton)),
        body(figure::Measure(skeleton, roles, clip.Frame(0))) {}
  bool Has(std::initializer_list<Role> rs) const {
    return std::all_of(rs.begin(), rs.end(), [&](Role r) { return roles[r] >= 0; });
  }
  bool Arms() const {
    return Has({Role::kChest, Role::kLeftCollar, Role::kLeftShoulder, Role::kLeftElbow,
                Role::kLeftWrist, Role::kRightCollar, Role::kRightShoulder, Role::kRightElbow,
                Role::kRightWrist});
  }
  bool Legs() const {
    return Has({Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle, Role::kRightHip,
                Role::kRightKnee, Role::kRightAnkle});
  }
  bool Head() const { return Has({Role::kChest, Role::kNeck, Role::kHead}); }
};

// The human clips: those whose arms map (as tests/support/human_clips.h), sorted by name.
std::vector<std::string> ClipNames() {
  std::vector<std::string> out;
  for (const fs::path& path : testing::AllMocapFiles()) {
    if (Clip(path).Arms()) out.push_back(path.filename().string());
  }
  return out;
}

// One seeded case: the constraint file and the command-line options.
struct Case {
  json file;
  std::vector<std::string> args;
};

// FNV-1a of the clip's name: a seed that differs per clip and is the same everywhere.
std::uint64_t NameHash(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const char ch : s) h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001b3ull;
  return h;
}

Case MakeCase(const Clip& c, int seed) {
  Rng rng(NameHash(c.name) + static_cast<std::uint64_t>(seed) * std::uint64_t{0x9E3779B97F4A7C15});
  const int n = c.clip.num_frames;
  const double arm = c.body.upper_arm[1] + c.body.lower_arm[1];
  const double leg = c.body.upper_leg[1] + c.body.lower_leg[1];
  json cs = json::array();
  std::set<std::pair<std::string, int>> used;  // (effector, frame): at most one each
  skeleton::Pose pose;
  auto add = [&](const std::string& effector, int frame, json fields) {
    if (!used.insert({effector, frame}).second) return;
    fields["frame"] = frame;
    fields["effector"] = effector;
    cs.push_back(std::move(fields));
  };
  auto pose_at = [&](int frame) { skeleton::ComputePose(c.skeleton, c.clip.Frame(frame), &pose); };
  auto R = [&](Role r) { return pose.world_R_joint[static_cast<std::size_t>(c.roles[r])]; };
  auto P = [&](Role r) { return pose.p_world[static_cast<std::size_t>(c.roles[r])]; };
  auto hand = [&](int frame, int k, bool extras) {
    const bool right = rng.Uniform() < 0.5;
    const double reach = rng.Uniform(0.02, 0.25);
    json f = {{"offset", Vec(reach * arm * rng.Direction())}, {"k", k}};
    if (extras) {
      pose_at(frame);
      const double angle = rng.Uniform(0, 0.8);
      const Mat3 turn = Eigen::AngleAxisd(angle, rng.Direction()).toRotationMatrix();
      f["orientation"] = QuatJson(turn * R(right ? Role::kRightWrist : Role::kLeftWrist));
      f["elbow"] =
          Vec(P(right ? Role::kRightElbow : Role::kLeftElbow) + 0.2 * arm * rng.Direction());
    }
    add(right ? "right_hand" : "left_hand", frame, f);
  };
  auto foot = [&](int frame, int k) {
    const Vec3 d = rng.Uniform() < 0.5 ? -c.body.up : rng.Direction();
    const std::string effector = rng.Uniform() < 0.5 ? "right_foot" : "left_foot";
    const double reach = rng.Uniform(0.02, 0.2);
    add(effector, frame, {{"offset", Vec(reach * leg * d)}, {"k", k}});
  };
  auto head = [&](int frame, int k) {
    pose_at(frame);
    const double angle = rng.Uniform(0, 0.5);
    const Mat3 turn = Eigen::AngleAxisd(angle, rng.Direction()).toRotationMatrix();
    const double reach = rng.Uniform(0.0, 0.08);
    add("head", frame,
        {{"offset", Vec(reach * arm * rng.Direction())},
         {"orientation", QuatJson(turn * R(Role::kHead))},
         {"k", k}});
  };
  auto root = [&](int frame, int k) {
    const double reach = rng.Uniform(0.0, 0.1);
    add("root", frame, {{"offset", Vec(reach * leg * rng.Direction())}, {"k", k}});
  };
  // Every draw is its own statement: the order in which a call's arguments (or an operator's
  // operands) are evaluated is unspecified, and gcc and clang differ.
  auto frame = [&] { return rng.Int(0, n - 1); };
  auto radius = [&] { return rng.Int(0, 25); };
  auto hand_at = [&](bool extras) {
    const int f = frame();
    hand(f, radius(), extras);
  };
  switch (seed % 8) {
    case 0:
      hand_at(false);
      break;
    case 1: {  // both hands at one frame
      const int f = frame(), k = radius();
      add("right_hand", f, {{"offset", Vec(0.1 * arm * rng.Direction())}, {"k", k}});
      add("left_hand", f, {{"offset", Vec(0.1 * arm * rng.Direction())}, {"k", k}});
      break;
    }
    case 2:
      if (c.Legs()) {
        const int f = frame();
        foot(f, radius());
      }
      hand_at(false);
      break;
    case 3:
      if (c.Head()) {
        const int f = frame();
        head(f, radius());
      }
      hand_at(false);
      break;
    case 4: {
      const int f = frame();
      root(f, radius());
    }
      hand_at(true);
      break;
    case 5: {  // several effectors at one frame, in file order
      const int f = frame(), k = radius();
      root(f, k);
      hand(f, k, true);
      hand(f, k, false);
      if (c.Legs()) foot(f, k);
      if (c.Head()) head(f, k);
      break;
    }
    case 6:
      hand_at(true);
      break;
    case 7: {  // dense keys: a hand along a line, a key every 2 frames
      const int f0 = rng.Int(0, std::max(0, n - 13));
      const Vec3 d = rng.Direction();
      const std::string e = rng.Uniform() < 0.5 ? "right_hand" : "left_hand";
      for (int i = 0; i <= 12 && f0 + i < n; i += 2) {
        add(e, f0 + i, {{"offset", Vec((0.01 * i) * arm * d)}, {"k", 2}});
      }
      break;
    }
  }
  Case out;
  out.file = {{"version", 1}, {"constraints", cs}};
  if (seed % 3 == 1) out.args = {"--swivel", seed % 2 ? "table" : "relative"};
  if (seed % 5 == 4) out.args.insert(out.args.end(), {"--soft-reach", "0.05"});
  return out;
}

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

// One run: "<exit> <sha256 of the BVH> <sha256 of the report>".
std::string RunCase(const std::string& clip, const Case& c, const fs::path& dir) {
  const fs::path constraints = dir / "c.json";
  std::ofstream(constraints) << c.file.dump(1) << '\n';
  std::vector<std::string> words = {"cd",
                                    testing::MocapDir().string(),
                                    "&&",
                                    MWARP_BIN,
                                    "edit",
                                    clip,
                                    "-",
                                    "-o",
                                    (dir / "out.bvh").string(),
                                    "--report",
                                    (dir / "out.json").string(),
                                    "-q"};
  words.insert(words.end(), c.args.begin(), c.args.end());
  std::string cmd;
  for (const std::string& w : words) {
    cmd += ' ';
    cmd += w == "&&" ? w : Quote(w);
  }
  cmd.append(" < ").append(Quote(constraints.string()));
  cmd.append(" 2> ").append(Quote((dir / "err.txt").string()));
  const int status = std::system(cmd.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code != 0 && code != 4) {
    return "exit " + std::to_string(code) + ": " + io::ReadWholeFile((dir / "err.txt").string());
  }
  const std::string bvh = io::ReadWholeFile((dir / "out.bvh").string());
  const std::string report = io::ReadWholeFile((dir / "out.json").string());
  return std::to_string(code) + " " + hash::Sha256Hex(bvh) + " " + hash::Sha256Hex(report);
}

class Regress : public ::testing::TestWithParam<std::string> {};

TEST_P(Regress, EditOutputsAreByteIdenticalToTheStoredOnes) {
  const std::string name = GetParam();
  const Clip clip(testing::MocapPath(name));
  const fs::path dir =
      fs::temp_directory_path() / ("mwarp_regress_" + std::to_string(::getpid()) + "_" + name);
  fs::create_directories(dir);
  std::ostringstream got;
  for (int seed = 0; seed < kSeedsPerClip; ++seed) {
    got << seed << ' ' << RunCase(name, MakeCase(clip, seed), dir) << '\n';
  }
  fs::remove_all(dir);
  const fs::path expected = kExpected / (name + ".txt");
  if (const char* record = std::getenv("MWARP_REGRESS_RECORD"); record && *record == '1') {
    fs::create_directories(kExpected);
    std::ofstream(expected) << got.str();
    return;
  }
  EXPECT_EQ(got.str(), io::ReadWholeFile(expected.string()))
      << "the edits of " << name << " changed (seed exit sha256(bvh) sha256(report) per line)";
}

INSTANTIATE_TEST_SUITE_P(SharedClips, Regress, ::testing::ValuesIn(ClipNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string s = fs::path(p.param).stem().string();
                           for (char& ch : s) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return s;
                         });

}  // namespace
}  // namespace mwarp
