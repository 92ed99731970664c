#include "contacts/contacts.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/io.h"
#include "support/clips.h"

namespace mwarp::contacts {
namespace {

using testing::Loaded;

// The shared clips that walk (SOURCES.md): a plain walk, the same subject in Daz naming, a
// start-walk-stop, and a 24 fps walk in cm with a root OFFSET. The corpus has no run.
const char* const kWalks[] = {"cmu_02_01_walk.bvh", "cmu_02_02_walk_daz.bvh",
                              "cmu_131_01_walk_3dsmax.bvh", "bvhtoolbox_walk01_root_offset.bvh"};
// Dances and other clips on the ground: contacts must be sane, whatever their pattern.
const char* const kOthers[] = {"cmu_05_02_dance_pirouette.bvh",
                               "cmu_05_20_dance_mb.bvh",
                               "cmu_05_20_dance_daz.bvh",
                               "cmu_60_12_salsa_daz_meters.bvh",
                               "threejs_pirouette_2016.bvh",
                               "cmu_01_01_jumps.bvh",
                               "cmu_06_14_basketball_dribble_shoot.bvh",
                               "assimp_boxing_toes.bvh"};

Result FindIn(const Loaded& l, const Options& o = {}) { return Find(l.figure, o); }

// Per frame, whether side s (0 left, 1 right) has its foot or its toe down.
std::vector<std::uint8_t> SideMask(const Result& r, int side, int n) {
  std::vector<std::uint8_t> m = Mask(r, side == 0 ? Part::kLeftFoot : Part::kRightFoot, n);
  const std::vector<std::uint8_t> toe = Mask(r, side == 0 ? Part::kLeftToe : Part::kRightToe, n);
  for (int f = 0; f < n; ++f) m[static_cast<std::size_t>(f)] |= toe[static_cast<std::size_t>(f)];
  return m;
}

TEST(Contacts, PlantedWalkAgreesWithTheGeneratorsGroundTruth) {
  const Loaded walk(testing::SourcePath("data/walk_planted.bvh").string());
  const nlohmann::json truth = nlohmann::json::parse(
      io::ReadWholeFile(testing::SourcePath("data/walk_planted.contacts.json").string()));
  const int n = walk.clip.num_frames;
  const Result r = FindIn(walk);
  EXPECT_EQ(r.ground.up_label, "+Y");
  // The generator's ground is y = 0; the written file rounds angles to 1e-6 degrees, which moves
  // a 158 cm figure's feet by ~1e-5 cm.
  EXPECT_NEAR(r.ground.height, truth["ground_height"].get<double>(), 1e-4);
  for (const Part part : {Part::kLeftFoot, Part::kRightFoot}) {
    std::vector<std::uint8_t> expected(static_cast<std::size_t>(n), 0);
    for (const auto& c : truth["contacts"]) {
      if (c["effector"] != PartName(part)) continue;
      for (int f = c["start"].get<int>(); f <= c["end"].get<int>(); ++f) {
        expected[static_cast<std::size_t>(f)] = 1;
      }
    }
    const std::vector<std::uint8_t> found = Mask(r, part, n);
    int agree = 0;
    for (int f = 0; f < n; ++f)
      agree += found[static_cast<std::size_t>(f)] == expected[static_cast<std::size_t>(f)];
    const double share = static_cast<double>(agree) / n;
    RecordProperty(std::string(PartName(part)) + "_agreement", std::to_string(share));
    EXPECT_GE(share, 0.95) << PartName(part) << ": " << agree << " of " << n << " frames agree";
  }
  // Every planted position the detector reports is the generator's plant (the calm frame is a
  // stance frame, where the ankle does not move).
  for (const Contact& c : r.contacts) {
    bool matched = false;
    for (const auto& t : truth["contacts"]) {
      const Vec3 p(t["position"][0].get<double>(), t["position"][1].get<double>(),
                   t["position"][2].get<double>());
      matched = matched || (t["effector"] == PartName(c.part) && (p - c.position).norm() < 1e-3);
    }
    EXPECT_TRUE(matched) << PartName(c.part) << " " << c.start << ".." << c.end << " at "
                         << c.position.transpose();
  }
}

TEST(Contacts, WalksAlternateFeetWithAPlausibleStanceShare) {
  for (const char* name : kWalks) {
    SCOPED_TRACE(name);
    const Loaded l = testing::Shared(name);
    const Result r = FindIn(l);
    const int n = l.clip.num_frames;
    const std::vector<std::uint8_t> side[2] = {SideMask(r, 0, n), SideMask(r, 1, n)};
    int both_up = 0;
    for (int s = 0; s < 2; ++s) {
      int down = 0, lifts = 0;
      for (int f = 0; f < n; ++f) {
        down += side[s][static_cast<std::size_t>(f)];
        lifts += f > 0 && side[s][static_cast<std::size_t>(f - 1)] &&
                 !side[s][static_cast<std::size_t>(f)];
      }
      // Walking stance is about 60 % of the gait cycle per foot; start-stop clips stand longer.
      // The floor bound is lower: a rig without toe joints (the Daz walk) counts the ankle's
      // contact only, which ends at heel-off.
      const double share = static_cast<double>(down) / n;
      EXPECT_GE(share, 0.3) << "side " << s;
      EXPECT_LE(share, 0.9) << "side " << s;
      EXPECT_GE(lifts, 1) << "side " << s << " never lifts";
    }
    for (int f = 0; f < n; ++f) {
      both_up += !side[0][static_cast<std::size_t>(f)] && !side[1][static_cast<std::size_t>(f)];
    }
    // A walk has no flight phase: at most frames one foot is down. The allowance covers the
    // frames between heel-off and the other heel's strike where a rig without toes has neither
    // part down (the Daz walk: 17 %).
    EXPECT_LE(static_cast<double>(both_up) / n, 0.2) << both_up << " of " << n;
    // Alternation: while one side swings (a gap between two of its contacts), the other is down
    // for at least half of the gap (the toeless Daz rig: 57 % in its longest swing, as its
    // ankle contact ends at heel-off).
    for (int s = 0; s < 2; ++s) {
      for (int f = 1; f < n; ++f) {
        if (side[s][static_cast<std::size_t>(f - 1)] && !side[s][static_cast<std::size_t>(f)]) {
          int g = f, other = 0;
          while (g < n && !side[s][static_cast<std::size_t>(g)])
            other += side[1 - s][static_cast<std::size_t>(g++)];
          if (g < n && (g - f) * l.clip.frame_time >= 0.2) {  // a swing, not a shuffle
            EXPECT_GE(other, static_cast<int>(0.5 * (g - f)))
                << "side " << s << " swings " << f << ".." << g - 1;
          }
        }
      }
    }
  }
}

TEST(Contacts, NoContactWhileTheFootIsHighOrFast) {
  std::vector<std::string> names(std::begin(kWalks), std::end(kWalks));
  names.insert(names.end(), std::begin(kOthers), std::end(kOthers));
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const Loaded l = testing::Shared(name);
    const Result r = FindIn(l);
    EXPECT_FALSE(r.contacts.empty());
    const double height = r.figure_height;
    skeleton::Pose pose, before, after;
    for (const Contact& c : r.contacts) {
      EXPECT_LE(c.start, c.end);
      for (int f = c.start; f <= c.end; ++f) {
        skeleton::ComputePose(l.skeleton, l.clip.Frame(f), &pose);
        const Vec3 p = pose.p_world[static_cast<std::size_t>(c.joint)];
        // "High": a tenth of the figure's height above its resting level (a lifted foot in a
        // walk clears ~5 %, a kick or a jump far more); the detector's own bound is 3 %.
        EXPECT_LE(
            r.ground.up.dot(p) - r.rest[static_cast<int>(c.part)][static_cast<std::size_t>(f)],
            0.1 * height)
            << PartName(c.part) << " frame " << f;
        // Speed over 1/15 s, centred (at 120 fps a one-frame difference is mostly marker jitter).
        const int w = std::max(1, static_cast<int>(std::lround(1.0 / 30 / l.clip.frame_time)));
        const int a = std::max(0, f - w), b = std::min(l.clip.num_frames - 1, f + w);
        if (b > a) {
          skeleton::ComputePose(l.skeleton, l.clip.Frame(a), &before);
          skeleton::ComputePose(l.skeleton, l.clip.Frame(b), &after);
          const double speed = (after.p_world[static_cast<std::size_t>(c.joint)] -
                                before.p_world[static_cast<std::size_t>(c.joint)])
                                   .norm() /
                               ((b - a) * l.clip.frame_time);
          // "Fast": 1.5 figure heights per second (a swinging foot moves 2-4 heights per second;
          // the detector's own bound is 0.5, over its own window; a pivoting foot in the Daz
          // dance's turn carries single-frame marker jumps of 7 units, up to 1.44 here).
          EXPECT_LE(speed, 1.5 * height) << PartName(c.part) << " frame " << f;
        }
      }
      // The planted pose is the part's FK at the calm frame.
      skeleton::ComputePose(l.skeleton, l.clip.Frame(c.calm_frame), &pose);
      EXPECT_LE((pose.p_world[static_cast<std::size_t>(c.joint)] - c.position).norm(),
                1e-12 * height);
      EXPECT_GE(c.calm_frame, c.start);
      EXPECT_LE(c.calm_frame, c.end);
    }
  }
}

TEST(Contacts, ThresholdsScaleWithTheFigureAndTheFrameRate) {
  // The same take in CMU units and in Daz's inches-like units gives contacts at the same frames
  // within a few frames: the thresholds follow the figure's height.
  const Result mb = FindIn(testing::Shared("cmu_05_20_dance_mb.bvh"));
  const Result daz = FindIn(testing::Shared("cmu_05_20_dance_daz.bvh"));
  EXPECT_NEAR(mb.height_threshold / mb.figure_height, daz.height_threshold / daz.figure_height,
              1e-15);
  int close = 0, feet = 0;
  for (const Contact& a : mb.contacts) {
    if (a.part != Part::kLeftFoot && a.part != Part::kRightFoot) continue;  // Daz has no toes
    ++feet;
    for (const Contact& b : daz.contacts) {
      close += a.part == b.part && std::abs(a.start - b.start) <= 6 && std::abs(a.end - b.end) <= 6;
    }
  }
  EXPECT_GE(close, feet * 3 / 4) << mb.contacts.size() << " vs " << daz.contacts.size();
}

TEST(Contacts, ToesOnlyWhereTheRigHasThem) {
  const Loaded planted(testing::SourcePath("data/walk_planted.bvh").string());
  EXPECT_EQ(FindIn(planted).parts.size(), 2u);  // ankles end in End Sites
  const Result cmu = FindIn(testing::Shared("cmu_02_01_walk.bvh"));
  EXPECT_EQ(cmu.parts.size(), 4u);  // LeftToeBase, RightToeBase
}

TEST(Contacts, OptionsAreValidated) {
  const Loaded l(testing::SourcePath("data/walk_planted.bvh").string());
  Options o;
  EXPECT_EQ(o.Validate(), "");
  o.height_share = 0;
  EXPECT_NE(o.Validate(), "");
  EXPECT_THROW(FindIn(l, o), InputError);
  o = Options{};
  o.speed_share = std::nan("");
  EXPECT_NE(o.Validate(), "");
  o = Options{};
  o.max_gap = -1;
  EXPECT_NE(o.Validate(), "");
  // A stricter speed finds no more contact frames than the default.
  Options strict;
  strict.speed_share = 0.05;
  const int n = l.clip.num_frames;
  int loose_frames = 0, strict_frames = 0;
  for (const Part p : {Part::kLeftFoot, Part::kRightFoot}) {
    for (auto v : Mask(FindIn(l), p, n)) loose_frames += v;
    for (auto v : Mask(FindIn(l, strict), p, n)) strict_frames += v;
  }
  EXPECT_LE(strict_frames, loose_frames);
}

}  // namespace
}  // namespace mwarp::contacts
