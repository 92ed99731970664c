// `mwarp terrain`'s job (terrain/terrain.h Run) on the shared walks and the project's
// planted walk, over a 10-degree slope, steps of 9 % of the figure's height and a bumpy height map:
// the measures, on FK of the written bytes (bvh::Parse of the output, a skeleton of its
// own).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "figure/anatomy.h"
#include "figure/limits.h"
#include "support/clips.h"
#include "support/human_clips.h"
#include "terrain/terrain.h"

namespace mwarp::terrain {
namespace {

using figure::Role;
using testing::Loaded;

// The walks of ../shared/mocap (SOURCES.md; it has no run) and data/walk_planted.bvh.
std::vector<std::string> Walks() {
  return {testing::SourcePath("data/walk_planted.bvh").string(),
          testing::MocapPath("cmu_02_01_walk.bvh").string(),
          testing::MocapPath("cmu_02_02_walk_daz.bvh").string(),
          testing::MocapPath("cmu_131_01_walk_3dsmax.bvh").string(),
          testing::MocapPath("bvhtoolbox_walk01_root_offset.bvh").string()};
}

// The horizontal direction the clip travels (first root to last), unit, in (u, v).
std::array<double, 2> Heading(const Loaded& l, const ground::Axes& a) {
  skeleton::Pose p0, p1;
  skeleton::ComputePose(l.skeleton, l.clip.Frame(0), &p0);
  skeleton::ComputePose(l.skeleton, l.clip.Frame(l.clip.num_frames - 1), &p1);
  const Vec3 d = p1.p_world[0] - p0.p_world[0];
  const double n = std::hypot(d[a.u], d[a.v]);
  return {d[a.u] / n, d[a.v] / n};
}

enum class Kind { kSlope, kSteps, kBumps };
const char* Name(Kind k) {
  return k == Kind::kSlope ? "slope" : k == Kind::kSteps ? "steps" : "bumps";
}

// The test's terrains, in the clip's own units, rising along its heading from its first contact.
ground::Terrain Make(Kind kind, const Loaded& l, const contacts::Result& found) {
  const ground::Axes a = ground::AxesFor(found.ground.up);
  const std::array<double, 2> h = Heading(l, a);
  const double height = found.figure_height, g = found.ground.height;
  const Vec3 start = found.contacts.front().position;
  ground::Terrain t;
  t.direction[0] = h[0];
  t.direction[1] = h[1];
  t.origin[0] = start[a.u];
  t.origin[1] = start[a.v];
  t.height = g;
  if (kind == Kind::kSlope) {
    t.form = ground::Form::kSlope;
    t.slope = std::tan(10 * kDegToRad);
  } else if (kind == Kind::kSteps) {
    t.form = ground::Form::kSteps;
    t.origin[0] += h[0] * 0.15 * height;  // the first edge a little ahead of the first plant
    t.origin[1] += h[1] * 0.15 * height;
    t.rise = 0.09 * height;
    t.run = 0.35 * height;
    t.count = 1000;
  } else {
    // Bumps: a 64 x 64 map over the clip's ground, cell 5 % of the height, 16-bit values of
    // height 3 % x (1 + sin x sin) (a project-made map, as examples/terrain's).
    t.form = ground::Form::kHeightMap;
    t.map.width = t.map.height = 64;
    t.map.max_value = 65535;
    t.cell_size = 0.05 * height;
    t.origin[0] = start[a.u] - 32 * t.cell_size;
    t.origin[1] = start[a.v] - 32 * t.cell_size;
    for (int j = 0; j < 64; ++j) {
      for (int i = 0; i < 64; ++i) {
        t.map.values.push_back(static_cast<std::uint16_t>(
            std::round(30000 * (1 + std::sin(i * 2 * kPi / 9.0) * std::sin(j * 2 * kPi / 11.0)))));
      }
    }
    t.height_scale = 0.03 * height / 30000;
    t.height_offset = g;
  }
  return t;
}

// The bounds on a walk over new ground, shares of the leg (thigh + shin): a planted foot
// slides at most kSlidePerFrame per frame within a stance, a swing foot keeps its captured
// clearance within kClearance, and a stance's sole stands on the new ground as it stood on the
// old within kClearance (the detector's contact frames are held to 1e-3 above).
constexpr double kSlidePerFrame = 2e-3;
constexpr double kClearance = 1e-2;

// A stance of the captured clip, found here from the foot's points alone (not contacts::Find).
struct Stance {
  int side = 0;
  int start = 0, end = 0;  // frames, inclusive
  bool toe_only = false;   // heel up on every frame
};

// Per side, the frames whose sole (the foot's lowest point: ankle, toes, End Sites) lies within
// 3 % of the figure's height H of its own level (the 10th percentile of the sole within 1.5 s:
// each stance is judged against its own floor, capture floors tilt) and whose lowest point moves
// slower than 0.25 H per second (half the detector's speed: clear stance frames only); runs apart
// by at most 0.25 s with the sole down in between and the ankle moved by less than 0.1 H (not a
// step) are one stance (a stance the detector may split); runs shorter than 0.05 s are dropped.
// Heel up: the ankle more than 3 % of H above its flat-foot height over the stance's level (the
// side's 10th percentile over stance frames).
std::vector<Stance> CapturedStances(const Loaded& l, const std::vector<skeleton::Pose>& poses,
                                    const Vec3& up, double height) {
  const int n = l.clip.num_frames;
  const double dt = l.clip.frame_time;
  const int w = std::max(1, static_cast<int>(std::lround(1.0 / 30 / dt)));
  const int window = static_cast<int>(std::lround(1.5 / dt));
  const int join = static_cast<int>(std::floor(0.25 / dt));
  const int shortest = static_cast<int>(std::ceil(0.05 / dt - 1e-9));
  std::vector<Stance> out;
  for (int s = 0; s < 2; ++s) {
    const int ankle = l.roles[s == 0 ? Role::kLeftAnkle : Role::kRightAnkle];
    std::vector<std::vector<Vec3>> points(U(n));
    std::vector<double> sole(U(n)), above(U(n));
    std::vector<int> lowest(U(n));
    for (int f = 0; f < n; ++f) {
      points[U(f)] = contacts::FootPoints(l.skeleton, ankle, poses[U(f)]);
      lowest[U(f)] = 0;
      for (std::size_t i = 0; i < points[U(f)].size(); ++i) {
        if (up.dot(points[U(f)][i]) < up.dot(points[U(f)][U(lowest[U(f)])])) {
          lowest[U(f)] = static_cast<int>(i);
        }
      }
      sole[U(f)] = up.dot(points[U(f)][U(lowest[U(f)])]);
    }
    std::vector<double> level(U(n));
    std::vector<bool> down(U(n)), low(U(n));
    for (int f = 0; f < n; ++f) {
      std::vector<double> near(sole.begin() + std::max(0, f - window),
                               sole.begin() + std::min(n - 1, f + window) + 1);
      const auto k =
          static_cast<std::ptrdiff_t>(std::lround(0.1 * static_cast<double>(near.size() - 1)));
      std::nth_element(near.begin(), near.begin() + k, near.end());
      level[U(f)] = near[U(k)];
      const int a = std::max(0, f - w), b = std::min(n - 1, f + w);
      const std::size_t i = U(lowest[U(f)]);
      const double speed = (points[U(b)][i] - points[U(a)][i]).norm() / ((b - a) * dt);
      low[U(f)] = sole[U(f)] - level[U(f)] <= 0.03 * height;
      down[U(f)] = low[U(f)] && speed <= 0.25 * height;
      above[U(f)] = up.dot(poses[U(f)].p_world[U(ankle)]) - level[U(f)];
    }
    std::vector<Stance> side;
    for (int f = 0; f < n; ++f) {
      if (!down[U(f)]) continue;
      if (!side.empty() && f - side.back().end - 1 <= join) {
        const Vec3 travel =
            poses[U(f)].p_world[U(ankle)] - poses[U(side.back().end)].p_world[U(ankle)];
        bool joined = (travel - up.dot(travel) * up).norm() <= 0.1 * height;
        for (int g = side.back().end + 1; g < f; ++g) joined = joined && low[U(g)];
        if (joined) {
          side.back().end = f;
          continue;
        }
      }
      side.push_back({s, f, f, false});
    }
    std::vector<double> flat;
    for (const Stance& st : side) {
      for (int f = st.start; f <= st.end; ++f) flat.push_back(above[U(f)]);
    }
    if (flat.empty()) continue;
    std::sort(flat.begin(), flat.end());
    const double heel =
        flat[U(std::lround(0.1 * static_cast<double>(flat.size() - 1)))] + 0.03 * height;
    for (Stance& st : side) {
      if (st.end - st.start + 1 < shortest) continue;
      st.toe_only = true;
      for (int f = st.start; f <= st.end; ++f) st.toe_only = st.toe_only && above[U(f)] > heel;
      out.push_back(st);
    }
  }
  return out;
}

struct Walked {
  Loaded in;
  Outcome out;
  bvh::Clip written;
  std::unique_ptr<skeleton::Skeleton> skeleton;
  std::vector<skeleton::Pose> before, after;
};

void Check(const std::string& path, Kind kind) {
  SCOPED_TRACE(path + " over " + Name(kind));
  Walked r{Loaded(path), {}, {}, nullptr, {}, {}};
  const contacts::Result found = contacts::Find(r.in.figure, contacts::Options{});
  const ground::Terrain ground = Make(kind, r.in, found);
  Request request;
  request.clip = &r.in.clip;
  request.ground = ground;
  // A foot kept level on a 10-degree slope would put its toe 2.6 cm (of a 15 cm foot) into the
  // ground: the measures are of feet that take the ground's normal.
  request.plan.align_feet = true;
  r.out = terrain::Run(request);
  ASSERT_FALSE(r.out.plan.identity);
  // An independent reading of the written bytes.
  r.written = bvh::Parse(r.out.bvh.str(), "written.bvh");
  r.skeleton =
      std::make_unique<skeleton::Skeleton>(r.written, skeleton::DetectPositionPolicy(r.written));
  const int n = r.in.clip.num_frames;
  r.before.resize(U(n));
  r.after.resize(U(n));
  for (int f = 0; f < n; ++f) {
    skeleton::ComputePose(r.in.skeleton, r.in.clip.Frame(f), &r.before[U(f)]);
    skeleton::ComputePose(*r.skeleton, r.written.Frame(f), &r.after[U(f)]);
  }
  const ground::Axes axes = ground::AxesFor(found.ground.up);
  const Vec3 up = found.ground.up;
  const figure::BodyMeasures m = figure::Measure(r.in.skeleton, r.in.roles, r.in.clip.Frame(0));
  const int ankle[2] = {r.in.roles[Role::kLeftAnkle], r.in.roles[Role::kRightAnkle]};
  double worst_plant = 0, worst_slide = 0, worst_below = 0;
  // 1. Contacts: at every frame of a span the foot stands on the new ground as it stood on the
  // old (the point of the foot nearest its captured clearance is at it, within 1e-3 x leg), and
  // its sole (the captured lowest point: the heel or ankle, the toes once the heel lifts) slides
  // at most kSlidePerFrame x leg per frame.
  auto horizontal = [&](const Vec3& v) { return Vec3(v - up.dot(v) * up); };
  int limited = 0;
  for (const ContactReport& report : r.out.contacts) {
    const contacts::Contact& c = report.contact;
    const int s = report.goal.side;
    const double leg = m.upper_leg[s] + m.lower_leg[s];
    // A contact a joint limit held short is reported so (terrain/terrain.h ContactReport: not met,
    // with the joints held); the others meet the measures.
    if (!report.met) {
      ++limited;
      EXPECT_FALSE(report.limited.empty()) << contacts::PartName(c.part) << " at " << c.start;
      continue;
    }
    for (int f = c.start; f <= c.end; ++f) {
      const std::vector<Vec3> was = contacts::FootPoints(r.in.skeleton, ankle[s], r.before[U(f)]);
      const std::vector<Vec3> now = contacts::FootPoints(*r.skeleton, ankle[s], r.after[U(f)]);
      double touch = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < was.size(); ++i) {
        touch = std::min(touch, (up.dot(now[i]) - ground::HeightUnder(ground, axes, now[i])) -
                                    (up.dot(was[i]) - found.ground.height));
      }
      worst_plant = std::max(worst_plant, std::abs(touch) / leg);
      EXPECT_LE(std::abs(touch), 1e-3 * leg) << contacts::PartName(c.part) << " frame " << f;
      std::size_t low = 0;  // the captured sole: the foot's lowest point
      for (std::size_t i = 0; i < was.size(); ++i) {
        if (up.dot(was[i]) < up.dot(was[low])) low = i;
      }
      if (f > c.start) {
        const std::vector<Vec3> then =
            contacts::FootPoints(*r.skeleton, ankle[s], r.after[U(f - 1)]);
        const double slide = horizontal(now[low] - then[low]).norm() / leg;
        worst_slide = std::max(worst_slide, slide);
        EXPECT_LE(slide, kSlidePerFrame) << contacts::PartName(c.part) << " frame " << f;
      }
    }
  }
  // 2. No foot point (ankle, toes, their End Sites) sinks into the terrain beyond the capture's
  // own sinking into its ground.
  for (int s = 0; s < 2; ++s) {
    const double leg = m.upper_leg[s] + m.lower_leg[s];
    std::vector<int> foot = {ankle[s]};
    for (std::size_t i = 0; i < foot.size(); ++i) {
      for (int c : r.in.skeleton.joint(foot[i]).children) foot.push_back(c);
    }
    for (int f = 0; f < n; ++f) {
      for (int j : foot) {
        std::vector<std::pair<Vec3, Vec3>> points = {
            {r.before[U(f)].p_world[U(j)], r.after[U(f)].p_world[U(j)]}};
        if (r.in.skeleton.joint(j).has_end_site) {
          points.push_back(
              {r.before[U(f)].EndSite(r.in.skeleton, j), r.after[U(f)].EndSite(*r.skeleton, j)});
        }
        for (const auto& [old_p, new_p] : points) {
          const double was = std::min(0.0, up.dot(old_p) - found.ground.height);
          const double now = up.dot(new_p) - ground::HeightUnder(ground, axes, new_p);
          worst_below = std::max(worst_below, (was - now) / leg);
          EXPECT_GE(now, was - 1e-3 * leg)
              << "joint " << r.in.skeleton.joint(j).name << " frame " << f << " contact "
              << r.out.plan.feet[s][U(f)].contact << " deficit " << (was - now) / leg;
        }
      }
    }
  }
  // 3. Joint speeds: within 3x the capture's plus the terrain's ask (the hips' and the feet's
  // planned vertical speeds).
  // The terrain's ask: how fast the plan moves the hips and each point of the feet (the ankle
  // target's displacement, and the points turned with the foot's orientation goal) beyond the
  // capture.
  double ask = 0;
  auto displacement = [&](int s, int f, const Vec3& point) {
    const FootGoal& g = r.out.plan.feet[s][U(f)];
    const Vec3 a = r.before[U(f)].p_world[U(ankle[s])];
    const Mat3 turn = g.orientation ? Mat3(g.orientation->toRotationMatrix() *
                                           r.before[U(f)].world_R_joint[U(ankle[s])].transpose())
                                    : Mat3::Identity();
    return Vec3(g.position - a + (turn - Mat3::Identity()) * (point - a));
  };
  for (int f = 1; f < n; ++f) {
    ask = std::max(ask, std::abs(r.out.plan.root_offset[U(f)] - r.out.plan.root_offset[U(f - 1)]));
    for (int s = 0; s < 2; ++s) {
      const std::vector<Vec3> now = contacts::FootPoints(r.in.skeleton, ankle[s], r.before[U(f)]);
      const std::vector<Vec3> then =
          contacts::FootPoints(r.in.skeleton, ankle[s], r.before[U(f - 1)]);
      for (std::size_t i = 0; i < now.size(); ++i) {
        ask = std::max(ask, (displacement(s, f, now[i]) - displacement(s, f - 1, then[i])).norm());
      }
    }
  }
  for (int j = 0; j < r.in.skeleton.size(); ++j) {
    double was = 0, now = 0;
    for (int f = 1; f < n; ++f) {
      was = std::max(was, (r.before[U(f)].p_world[U(j)] - r.before[U(f - 1)].p_world[U(j)]).norm());
      now = std::max(now, (r.after[U(f)].p_world[U(j)] - r.after[U(f - 1)].p_world[U(j)]).norm());
    }
    EXPECT_LE(now, 3 * was + ask) << r.in.skeleton.joint(j).name;
  }
  // 4. No new limit violations (ik's definitions, widened by the captured frame; the edit's
  // 0.5-degree tolerance plus rounding).
  const figure::Anatomy anatomy(r.in.skeleton, r.in.roles, r.in.clip.Frame(0), r.in.clip.values);
  const figure::JointLimits limits = figure::DefaultJointLimits();
  int breaks = 0;
  for (int f = 0; f < n; ++f) {
    for (const figure::LimitViolation& v :
         figure::CheckLimits(limits, anatomy.Measure(r.before[U(f)], limits),
                             anatomy.Measure(r.after[U(f)], limits), 0.5 * kDegToRad + 1e-9)) {
      if (++breaks <= 5)
        ADD_FAILURE() << "frame " << f << " " << v.angle << " by " << v.excess * kRadToDeg
                      << " deg";
    }
  }
  EXPECT_EQ(breaks, 0);
  // 5. Stances (found on the capture, above): within each, the foot's lowest point does not
  // slide, and the foot stands on the new ground as it stood on the old; toe-only stances too.
  const std::vector<Stance> stances = CapturedStances(r.in, r.before, up, found.figure_height);
  std::vector<std::vector<bool>> in_stance(2, std::vector<bool>(U(n), false));
  double worst_stance_slide = 0, worst_sole = 0, worst_toe_sole = 0, worst_clearance = 0;
  int stance_slides = 0, toe_only = 0;
  for (const Stance& st : stances) {
    const double leg = m.upper_leg[st.side] + m.lower_leg[st.side];
    toe_only += st.toe_only ? 1 : 0;
    for (int f = st.start; f <= st.end; ++f) {
      in_stance[U(st.side)][U(f)] = true;
      const std::vector<Vec3> was =
          contacts::FootPoints(r.in.skeleton, ankle[st.side], r.before[U(f)]);
      const std::vector<Vec3> now =
          contacts::FootPoints(*r.skeleton, ankle[st.side], r.after[U(f)]);
      std::size_t low = 0;
      for (std::size_t i = 0; i < was.size(); ++i) {
        if (up.dot(was[i]) < up.dot(was[low])) low = i;
      }
      // The foot rests on the new ground as on the old: the point nearest its captured
      // clearance is at it (a rigid foot on a bump touches with one point, not with all).
      double sole = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < was.size(); ++i) {
        sole = std::min(sole, ((up.dot(now[i]) - ground::HeightUnder(ground, axes, now[i])) -
                               (up.dot(was[i]) - found.ground.height)) /
                                  leg);
      }
      worst_sole = std::max(worst_sole, std::abs(sole));
      if (st.toe_only) worst_toe_sole = std::max(worst_toe_sole, std::abs(sole));
      EXPECT_LE(std::abs(sole), kClearance)
          << "stance " << st.start << ".." << st.end << " side " << st.side << " frame " << f
          << (st.toe_only ? " (toe only)" : "");
      if (f == st.start) continue;
      const std::vector<Vec3> then =
          contacts::FootPoints(*r.skeleton, ankle[st.side], r.after[U(f - 1)]);
      const double slide = horizontal(now[low] - then[low]).norm() / leg;
      worst_stance_slide = std::max(worst_stance_slide, slide);
      if (slide > kSlidePerFrame && ++stance_slides <= 5) {
        ADD_FAILURE() << "stance " << st.start << ".." << st.end << " side " << st.side
                      << " slides " << slide << " x leg at frame " << f;
      }
    }
  }
  EXPECT_EQ(stance_slides, 0);
  // 6. Swing clearance: outside the stances every point of the foot keeps its captured height
  // above the ground (the old ground's plane before, the terrain under it after).
  int shortfalls = 0;
  for (int s = 0; s < 2; ++s) {
    const double leg = m.upper_leg[s] + m.lower_leg[s];
    for (int f = 0; f < n; ++f) {
      if (in_stance[U(s)][U(f)]) continue;
      const std::vector<Vec3> was = contacts::FootPoints(r.in.skeleton, ankle[s], r.before[U(f)]);
      const std::vector<Vec3> now = contacts::FootPoints(*r.skeleton, ankle[s], r.after[U(f)]);
      for (std::size_t i = 0; i < was.size(); ++i) {
        const double lost = ((up.dot(was[i]) - found.ground.height) -
                             (up.dot(now[i]) - ground::HeightUnder(ground, axes, now[i]))) /
                            leg;
        worst_clearance = std::max(worst_clearance, lost);
        if (lost > kClearance && ++shortfalls <= 5) {
          ADD_FAILURE() << "side " << s << " frame " << f << " point " << i << " lost " << lost
                        << " x leg of its clearance";
        }
      }
    }
  }
  EXPECT_EQ(shortfalls, 0);
  // 7. Every key met, or reported with its reason.
  int unmet = 0;
  double worst_miss = 0;
  std::string misses;
  for (const report::ConstraintRecord& rec : r.out.edit.record.constraint_records) {
    if (rec.met) continue;
    ++unmet;
    // Reported with its reason: the joints a limit held.
    EXPECT_FALSE(rec.clamped.empty()) << rec.effector << " at " << rec.frame << ": " << rec.status;
    const int s = rec.effector == "right_foot" ? 1 : 0;
    const double miss = rec.error / (m.upper_leg[s] + m.lower_leg[s]);
    if (miss > worst_miss) {
      worst_miss = miss;
      misses = rec.effector + " at " + std::to_string(rec.frame);
      for (const std::string& j : rec.clamped) misses += " " + j;
    }
  }
  // At most one contact in ten held short by a limit.
  EXPECT_LE(limited * 10, static_cast<int>(r.out.contacts.size()));
  std::printf(
      "%-36s %-6s plant %.2e  slide %.2e  below %.2e (x leg), %d limited; stances %zu (%d toe "
      "only): slide %.2e sole %.2e toe sole %.2e; swing clearance lost %.2e; unmet %d worst "
      "%.2e (%s); %s\n",
      std::filesystem::path(path).filename().string().c_str(), Name(kind), worst_plant, worst_slide,
      worst_below, limited, stances.size(), toe_only, worst_stance_slide, worst_sole,
      worst_toe_sole, worst_clearance, unmet, worst_miss, misses.c_str(), r.out.summary.c_str());
}

TEST(TerrainJob, WalksOverASlope) {
  for (const std::string& p : Walks()) Check(p, Kind::kSlope);
}
TEST(TerrainJob, WalksUpSteps) {
  for (const std::string& p : Walks()) Check(p, Kind::kSteps);
}
TEST(TerrainJob, WalksOverBumps) {
  for (const std::string& p : Walks()) Check(p, Kind::kBumps);
}

// Every shared human clip whose feet touch the ground: the job runs over a 10-degree slope, writes
// a clip of the same structure, and every contact is met or names the limit that held it. The two
// clips too short for a contact of 0.05 s (the 1-frame MakeHuman T-pose, the 2-frame Geno stance)
// have no contacts: with nothing to plant they are named, not run.
TEST(TerrainJob, RunsOnEverySharedHumanClip) {
  int clips = 0;
  for (const testing::LoadedClip& c : testing::HumanClips()) {
    SCOPED_TRACE(c.name);
    const contacts::Result found = contacts::Find(*c.figure, {});
    if (c.clip.num_frames * c.clip.frame_time < 0.05) {
      EXPECT_TRUE(found.contacts.empty());
      continue;
    }
    ++clips;
    Request request;
    request.clip = &c.clip;
    request.ground.form = ground::Form::kSlope;
    request.ground.slope = std::tan(10 * kDegToRad);
    request.ground.height = found.ground.height;
    const Outcome o = terrain::Run(request);
    const bvh::Clip written = bvh::Parse(o.bvh.str(), "written.bvh");
    EXPECT_EQ(written.num_frames, c.clip.num_frames);
    EXPECT_EQ(written.num_channels, c.clip.num_channels);
    for (const ContactReport& r : o.contacts) {
      EXPECT_TRUE(r.met || !r.limited.empty())
          << contacts::PartName(r.contact.part) << " at " << r.contact.start;
    }
  }
  EXPECT_EQ(clips, static_cast<int>(testing::kExpectedHumanClips) - 2);
}

TEST(TerrainJob, FlatTerrainAtTheClipsGroundWritesTheInputBytes) {
  for (const std::string& p : Walks()) {
    SCOPED_TRACE(p);
    const Loaded l(p);
    const contacts::Result found = contacts::Find(l.figure, {});
    Request request;
    request.clip = &l.clip;
    request.ground.form = ground::Form::kBox;
    request.ground.top = request.ground.height = found.ground.height;
    const Outcome o = terrain::Run(request);
    EXPECT_TRUE(o.plan.identity);
    EXPECT_EQ(o.bvh.str(), l.clip.text);
  }
}

}  // namespace
}  // namespace mwarp::terrain
