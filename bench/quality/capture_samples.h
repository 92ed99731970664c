// Capture-reconstruction samples of the arms (swivel_train.cc, capture_reconstruction.cc): the
// hand keyed at frame f where the capture has it at f + h, for h = 1/12 s, 0.25, 0.5 and 1 s.
//
// The body of frame f + h is carried onto frame f's hips (the rigid motion taking the hips of
// f + h onto those of f), so a walk's or a turn's travel is not asked of the arm; the goal is the
// carried wrist (position and world orientation) and the truth the carried elbow. Frames f every
// 1/12 s, both arms, the 19 shared human clips that have arms and more than a few frames.
//
// Subjects: clips of one performer (CMU subject, dataset, or unknown origin) form one group.
// Training subjects are the CMU subjects 01, 02, 05 and 06 (8 clips, three rigs); every other
// group is held out: the built-in coefficients (swivel_model_coefficients.h) are fitted on the
// training subjects only, so figures on held-out clips are out of sample.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "core/types.h"
#include "figure/anatomy.h"
#include "figure/figure.h"
#include "figure/roles.h"
#include "ik/arm.h"
#include "load/load.h"

namespace mwarp::capture {

struct ClipSpec {
  const char* name;
  const char* group;
  bool train;
};
inline constexpr ClipSpec kClips[] = {
    {"cmu_01_01_jumps", "cmu01", true},
    {"cmu_01_03_climb_swing", "cmu01", true},
    {"cmu_02_01_walk", "cmu02", true},
    {"cmu_02_02_walk_daz", "cmu02", true},
    {"cmu_05_02_dance_pirouette", "cmu05", true},
    {"cmu_05_20_dance_daz", "cmu05", true},
    {"cmu_05_20_dance_mb", "cmu05", true},
    {"threejs_pirouette_2016", "cmu05", true},  // SOURCES.md: likely CMU subject 05
    {"cmu_06_14_basketball_dribble_shoot", "cmu06", true},
    {"cmu_10_01_soccer_kick_cs", "cmu10", false},
    {"cmu_60_12_salsa_daz_meters", "cmu60", false},
    {"cmu_131_01_walk_3dsmax", "cmu131", false},
    {"bandai1_kick_normal_001", "bandai", false},
    {"bandai2_raise_up_right_hand_normal_001", "bandai", false},
    {"bandai2_wave_right_hand_normal_001", "bandai", false},
    {"assimp_boxing_toes", "boxing", false},
    {"mocapbank_test_crlf", "mocapbank", false},
    {"bvhtoolbox_walk01_root_offset", "bvhtoolbox", false},
    {"mixamorig_test_freebvh", "mixamo", false},
};
inline constexpr int kNumClips = static_cast<int>(std::size(kClips));
inline constexpr double kHorizons[] = {1.0 / 12.0, 0.25, 0.5, 1.0};
inline constexpr const char* kHorizonNames[] = {"1/12 s", "0.25 s", "0.5 s", "1 s"};
inline constexpr int kNumHorizons = 4;

// Group index of every clip (order of first appearance in kClips) and the group names.
inline std::vector<std::string> GroupNames() {
  std::vector<std::string> names;
  for (const ClipSpec& c : kClips)
    if (std::find(names.begin(), names.end(), c.group) == names.end()) names.push_back(c.group);
  return names;
}
inline int GroupOf(int clip) {
  const std::vector<std::string> names = GroupNames();
  return static_cast<int>(std::find(names.begin(), names.end(), kClips[clip].group) -
                          names.begin());
}

// One keyed arm: frame f prepared for the solver, the goal and the truth (carried from f + h).
struct ArmSample {
  int clip = 0, horizon = 0, frame = 0;
  figure::Side side = figure::Side::kRight;
  ik::ArmFrame af;
  Vec3 goal_wrist = Vec3::Zero();      // the captured wrist of f + h, carried
  Mat3 goal_hand = Mat3::Identity();   // the captured hand orientation of f + h, carried
  Vec3 truth_elbow = Vec3::Zero();     // the captured elbow of f + h, carried
  Vec3 truth_shoulder = Vec3::Zero();  // the captured shoulder of f + h, carried
  double arm = 0.0;                    // upper + lower arm, file units
};

// Calls visit(const figure::Figure&, const ik::ArmSolver&, const bvh::Clip&, const ArmSample&)
// for every sample of clip `ci`.
template <typename Visit>
void ForEachArmSample(int ci, Visit&& visit) {
  const bvh::Clip clip =
      load::ReadClip(std::string(MWARP_SHARED_MOCAP_DIR) + "/" + kClips[ci].name + ".bvh");
  const figure::Figure fig(clip, figure::Spec{});
  const auto& poses = fig.CapturedPoses();
  const std::size_t hips = U(fig.anatomy().hips_joint());
  const double fps = 1.0 / clip.frame_time;
  const int step = std::max(1, static_cast<int>(std::lround(fps / 12.0)));
  for (figure::Side side : {figure::Side::kLeft, figure::Side::kRight}) {
    const ik::ArmSolver solver(fig, side);
    const auto& ch = solver.chain();
    for (int hi = 0; hi < kNumHorizons; ++hi) {
      const int dh = std::max(1, static_cast<int>(std::lround(kHorizons[hi] * fps)));
      for (int f = 0; f + dh < clip.num_frames; f += step) {
        const auto& p0 = poses[U(f)];
        const auto& p1 = poses[U(f + dh)];
        const Mat3 rt = p0.world_R_joint[hips] * p1.world_R_joint[hips].transpose();
        auto carry = [&](const Vec3& x) {
          return Vec3(p0.p_world[hips] + rt * (x - p1.p_world[hips]));
        };
        ArmSample s;
        s.clip = ci;
        s.horizon = hi;
        s.frame = f;
        s.side = side;
        solver.Prepare(clip.Frame(f), &s.af);
        s.arm = s.af.prev_p_joint[3].norm() + s.af.prev_p_joint[4].norm();
        if (!(s.arm > 0.0)) continue;
        s.goal_wrist = carry(p1.p_world[U(ch[4])]);
        s.goal_hand = rt * p1.world_R_joint[U(ch[4])];
        s.truth_elbow = carry(p1.p_world[U(ch[3])]);
        s.truth_shoulder = carry(p1.p_world[U(ch[2])]);
        if ((s.goal_wrist - s.af.p_world_joint[2]).norm() < 1e-9 * s.arm) continue;
        visit(fig, solver, clip, s);
      }
    }
  }
}

inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace mwarp::capture
