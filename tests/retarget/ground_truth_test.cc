// The ground truth: cmu_05_20_dance_mb and cmu_05_20_dance_daz are one captured take on two
// rigs, frame-aligned. Each is retargeted onto the other's skeleton (the target given is the other
// file's HIERARCHY plus its frame 0, never its motion) and compared with the other file by the
// independent FK of retarget_support.h: MPJPE / height after root alignment against the baseline
// (the source's joint positions scaled by height), limb directions against the two files' own
// disagreement, root path, wrists and ankles, foot slide on contact frames against the source's,
// penetration of the other file's ground, limits, joint speeds. The figures are printed (the
// README's table is this output).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "figure/roles.h"
#include "retarget/retarget.h"
#include "retarget_support.h"
#include "skeleton/skeleton.h"
#include "support/clips.h"

namespace mwarp::retarget {
namespace {

using figure::Role;
using testing::AngleDeg;
using testing::Fk;
using testing::Mean;

constexpr int kUp = 1;  // both files are Y-up (SOURCES.md)

// The aims.
constexpr double kMpjpeOfBaseline = 0.6;     // MPJPE <= 0.6 x the baseline's
constexpr double kDirectionMarginDeg = 3.0;  // within 3 deg of the files' own disagreement
constexpr double kSlideOfSource = 1.2;       // slide on contact frames <= 1.2 x the source's
constexpr double kPenetrationP95 = 0.005;    // of the height
constexpr double kSpeedOfSource = 3.0;       // joint speeds <= 3 x the source's (scaled)
// The report's measures against this FK, relative to the height: both read the same written
// numbers, so they differ by rounding and by how a percentile interpolates (p95 over ~2000 values).
constexpr double kReportRel = 1e-3;

struct Side {
  bvh::Clip clip;
  figure::RoleMap roles;
  std::vector<Fk> fk;
  double height = 0;
};

Side Load(bvh::Clip clip) {
  Side s;
  s.clip = std::move(clip);
  const skeleton::Skeleton sk(s.clip, skeleton::DetectPositionPolicy(s.clip));
  s.roles = figure::DetectRoles(sk);
  s.fk = testing::AllFrames(s.clip);
  s.height = testing::RestHeight(s.clip, kUp);
  return s;
}

Vec3 At(const Side& s, int f, Role r) {
  return s.fk[static_cast<std::size_t>(f)].joint[static_cast<std::size_t>(s.roles[r])];
}

// The ten segments: upper and lower arms and legs, spine, neck.
const std::array<std::pair<Role, Role>, 10> kSegments = {{{Role::kLeftShoulder, Role::kLeftElbow},
                                                          {Role::kLeftElbow, Role::kLeftWrist},
                                                          {Role::kRightShoulder, Role::kRightElbow},
                                                          {Role::kRightElbow, Role::kRightWrist},
                                                          {Role::kLeftHip, Role::kLeftKnee},
                                                          {Role::kLeftKnee, Role::kLeftAnkle},
                                                          {Role::kRightHip, Role::kRightKnee},
                                                          {Role::kRightKnee, Role::kRightAnkle},
                                                          {Role::kHips, Role::kChest},
                                                          {Role::kNeck, Role::kHead}}};

// MPJPE / height of `a` (scaled by k about its hips) against `b`, both root-aligned at the hips,
// over the 18 roles.
double Mpjpe(const Side& a, double k, const Side& b) {
  std::vector<double> e;
  for (int f = 0; f < b.clip.num_frames; ++f) {
    for (int r = 0; r < figure::kNumRoles; ++r) {
      const Role role = static_cast<Role>(r);
      const Vec3 pa = k * (At(a, f, role) - At(a, f, Role::kHips));
      const Vec3 pb = At(b, f, role) - At(b, f, Role::kHips);
      e.push_back((pa - pb).norm() / b.height);
    }
  }
  return Mean(e);
}

double Directions(const Side& a, const Side& b) {
  std::vector<double> e;
  for (int f = 0; f < b.clip.num_frames; ++f) {
    for (const auto& [from, to] : kSegments) {
      e.push_back(AngleDeg(At(a, f, to) - At(a, f, from), At(b, f, to) - At(b, f, from)));
    }
  }
  return Mean(e);
}

// Mean world distance / height of the roles `rs` of `a` (scaled by k) against `b`.
double World(const Side& a, double k, const Side& b, std::initializer_list<Role> rs) {
  std::vector<double> e;
  for (int f = 0; f < b.clip.num_frames; ++f) {
    for (Role r : rs) e.push_back((k * At(a, f, r) - At(b, f, r)).norm() / b.height);
  }
  return Mean(e);
}

// Horizontal ankle moves over the frames flagged in `contact` (frame f against f - 1).
double Slide(const Side& s, Role ankle, const std::vector<std::uint8_t>& contact, double k) {
  std::vector<double> e;
  for (int f = 1; f < s.clip.num_frames; ++f) {
    if (!contact[static_cast<std::size_t>(f)] || !contact[static_cast<std::size_t>(f - 1)])
      continue;
    Vec3 d = At(s, f, ankle) - At(s, f - 1, ankle);
    d[kUp] = 0;
    e.push_back(k * d.norm());
  }
  return Mean(e);
}

// p95 over frames and feet of the depth below `ground`, / height.
double Penetration(const Side& s, double ground) {
  std::vector<double> d;
  for (Role a : {Role::kLeftAnkle, Role::kRightAnkle}) {
    const std::vector<int> foot = testing::Below(s.clip, s.roles[a]);
    for (const Fk& fk : s.fk) d.push_back(std::max(0.0, ground - testing::FootLow(fk, foot, kUp)));
  }
  return testing::Percentile(d, 0.95) / s.height;
}

// The largest ratio over the roles of a's largest frame-to-frame speed to b's (scaled by k).
double SpeedRatio(const Side& a, const Side& b, double k) {
  double worst = 0;
  for (int r = 0; r < figure::kNumRoles; ++r) {
    double va = 0, vb = 0;
    for (int f = 1; f < a.clip.num_frames; ++f) {
      const Role role = static_cast<Role>(r);
      va = std::max(va, (At(a, f, role) - At(a, f - 1, role)).norm());
      vb = std::max(vb, k * (At(b, f, role) - At(b, f - 1, role)).norm());
    }
    worst = std::max(worst, va / vb);
  }
  return worst;
}

void Check(const std::string& source_name, const std::string& other_name) {
  const Side source = Load(mwarp::testing::LoadMocap(source_name));
  const Side other = Load(mwarp::testing::LoadMocap(other_name));
  const bvh::Clip target = testing::TargetOf(other.clip, other_name);
  Request r;
  r.source = &source.clip;
  r.target = &target;
  r.source_name = source_name;
  r.target_name = other_name;
  r.output_name = "out.bvh";
  r.report = ReportFormat::kJson;
  const Outcome out = retarget::Run(r);
  EXPECT_EQ(out.exit, ExitCode::kOk) << out.summary_line;
  const Side got = Load(bvh::Parse(out.bvh, "out.bvh"));
  ASSERT_EQ(got.clip.num_frames, other.clip.num_frames);
  const double k = other.height / source.height;

  const double mpjpe = Mpjpe(got, 1.0, other), base = Mpjpe(source, k, other);
  const double dir = Directions(got, other), dir_files = Directions(source, other);
  const double root = World(got, 1.0, other, {Role::kHips});
  const double root_base = World(source, k, other, {Role::kHips});
  const std::initializer_list<Role> ends = {Role::kLeftWrist, Role::kRightWrist, Role::kLeftAnkle,
                                            Role::kRightAnkle};
  const double ends_got = World(got, 1.0, other, ends), ends_base = World(source, k, other, ends);
  double slide = 0, slide_source = 0;
  for (const FootSeries& foot : out.feet) {
    const Role ankle = foot.effector == "left_foot" ? Role::kLeftAnkle : Role::kRightAnkle;
    slide += Slide(got, ankle, foot.contact, 1.0) / 2;
    slide_source += Slide(source, ankle, foot.contact, out.map.scale_horizontal) / 2;
  }
  // The target's ground as the report gives it (the source's, scaled), and the source's.
  const nlohmann::json report = nlohmann::json::parse(out.report);
  const double ground = report["ground"]["target"].get<double>();
  const double pen = Penetration(got, ground);
  const double pen_source = Penetration(source, report["ground"]["source"].get<double>());
  const double speed = SpeedRatio(got, source, k);
  std::printf(
      "%s -> %s\n"
      "  MPJPE/height          %.4f   (baseline %.4f, ratio %.2f)\n"
      "  limb directions       %.2f deg (files' own %.2f deg)\n"
      "  root path / height    %.4f   (baseline %.4f)\n"
      "  wrists+ankles / height %.4f  (baseline %.4f)\n"
      "  slide on contacts     %.4g   (source scaled %.4g, ratio %.2f)\n"
      "  penetration p95/height %.4f  (the source's own %.4f)\n"
      "  limit violations      %d, speed ratio %.2f\n  %s\n",
      source_name.c_str(), other_name.c_str(), mpjpe, base, mpjpe / base, dir, dir_files, root,
      root_base, ends_got, ends_base, slide, slide_source, slide / slide_source, pen, pen_source,
      out.summary.limit_violations, speed, out.summary_line.c_str());
  EXPECT_LE(mpjpe, kMpjpeOfBaseline * base);
  EXPECT_LE(dir, dir_files + kDirectionMarginDeg);
  EXPECT_LE(slide, kSlideOfSource * slide_source);
  EXPECT_LE(pen, kPenetrationP95);
  EXPECT_EQ(out.summary.limit_violations, 0);
  EXPECT_LE(speed, kSpeedOfSource);
  // The report against this FK: its penetration p95 (file units) and its per-frame foot heights.
  EXPECT_NEAR(out.summary.penetration_p95 / got.height, pen, kReportRel);
  for (const FootSeries& foot : out.feet) {
    const Role ankle = foot.effector == "left_foot" ? Role::kLeftAnkle : Role::kRightAnkle;
    const std::vector<int> below = testing::Below(got.clip, got.roles[ankle]);
    for (int f = 0; f < got.clip.num_frames; ++f) {
      const double h = testing::FootLow(got.fk[static_cast<std::size_t>(f)], below, kUp) - ground;
      ASSERT_NEAR(foot.height[static_cast<std::size_t>(f)], h, kReportRel * got.height)
          << foot.effector << " frame " << f;
    }
  }
}

TEST(RetargetGroundTruth, MotionBuilderOntoDaz) {
  Check("cmu_05_20_dance_mb.bvh", "cmu_05_20_dance_daz.bvh");
}

TEST(RetargetGroundTruth, DazOntoMotionBuilder) {
  Check("cmu_05_20_dance_daz.bvh", "cmu_05_20_dance_mb.bvh");
}

}  // namespace
}  // namespace mwarp::retarget
