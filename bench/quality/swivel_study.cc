// Which elbow swivel rule predicts captured motion best (issue 9: "a swivel default backed by
// data"). Prints figures, asserts nothing; README "Elbow swivel" quotes them.
//
// Samples: every 10th frame of the shared human clips, both arms, captured elbows bent by 3
// degrees or more. For a sample at frame f and D = 1/12 s later: the arm of frame f, carried onto
// the chest of frame f + D, is the starting pose; the captured wrist of f + D (position and hand
// orientation) is the goal; each rule predicts where the elbow goes on its circle, and the error is
// the angle between the predicted and the captured elbow of f + D about the shoulder-wrist axis.
// Rules:
//   keep      the starting elbow carried to the new shoulder-wrist axis by the least rotation
//   relative  keep, turned by TablePhi(beta_new) - TablePhi(beta_start)
//   table     TablePhi(beta_new), the paper's absolute Table 1
//   previous  the starting elbow's swivel angle re-applied in the new axis's frame (no carry)
//   keep+c    keep, turned by c x (beta_new - beta_start), c fitted on the training clips
// The sense of beta (swivel.h) and c are chosen on the training clips (the CMU "MotionBuilder"
// rig); the figures are on the held-out clips (every other rig). Also: Table 1's fit to captured
// phi, beta's and phi's jumps near a hanging hand or arm, and the same take on two rigs.
// Both the definitions of swivel.h and the old ones (zero = chest-down projected, neutral hand =
// up x h, beta the other way round) are measured.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "figure/anatomy.h"
#include "figure/roles.h"
#include "ik/arm.h"
#include "ik/swivel.h"
#include "load/load.h"
#include "skeleton/skeleton.h"

namespace mwarp::study {
namespace {

using figure::Role;
using figure::Side;

const char* kTrain[] = {"cmu_01_01_jumps",    "cmu_01_03_climb_swing",
                        "cmu_02_01_walk",     "cmu_05_02_dance_pirouette",
                        "cmu_05_20_dance_mb", "cmu_06_14_basketball_dribble_shoot"};
const char* kHeldOut[] = {"cmu_02_02_walk_daz",
                          "cmu_05_20_dance_daz",
                          "cmu_10_01_soccer_kick_cs",
                          "cmu_131_01_walk_3dsmax",
                          "cmu_60_12_salsa_daz_meters",
                          "assimp_boxing_toes",
                          "threejs_pirouette_2016",
                          "mocapbank_test_crlf",
                          "bvhtoolbox_walk01_root_offset",
                          "bandai1_kick_normal_001",
                          "bandai2_wave_right_hand_normal_001",
                          "mixamorig_test_freebvh"};

double Wrap(double a) { return std::remainder(a, 2 * kPi); }
Vec3 Perp(const Vec3& v, const Vec3& u) { return v - v.dot(u) * u; }

// One arm at one frame, world.
struct Arm {
  Vec3 u, pole, h, s;          // shoulder -> wrist axis, elbow direction, hand axes
  ik::SwivelBasis basis;       // swivel.h's
  Vec3 fwd;                    // chest forward (the old definitions' fallback)
  Mat3 chest;                  // chest world orientation
  double arm_tilt, hand_tilt;  // degrees from the chest's down axis
  bool bent;
};

struct Defs {
  bool carried;  // swivel.h's definitions, else the old ones
  double sense;  // +1: swivel.h's beta, -1: the other way round
};

double Phi(const Arm& a, const Vec3& u, const Vec3& pole, const Defs& d) {
  if (d.carried) return ik::SwivelAngle(ik::MakeSwivelFrame(u, a.basis), pole);
  Vec3 zero = Perp(-a.basis.up, u);
  if (zero.norm() < 1e-9) zero = Perp(-a.fwd, u);
  zero.normalize();
  const Vec3 quarter = a.basis.mirror * zero.cross(u);
  return std::atan2(pole.dot(quarter), pole.dot(zero));
}

double Beta(const Arm& a, const Vec3& h, const Vec3& s, const Defs& d) {
  double b;
  if (d.carried) {
    b = ik::HandRoll(h, s, a.basis);
  } else {
    Vec3 s0 = a.basis.mirror * a.basis.up.cross(h);
    if (s0.norm() < 1e-9) s0 = Perp(a.fwd, h);
    s0.normalize();
    const Vec3 ps = Perp(s, h);
    b = a.basis.mirror * std::atan2(h.dot(s0.cross(ps)), s0.dot(ps));
  }
  b *= d.sense;
  b = std::fmod(b, 2 * kPi);
  return b < 0 ? b + 2 * kPi : b;
}

struct ClipArms {
  std::string name;
  int step_d = 10;  // frames in 1/12 s
  std::vector<Arm> arms[2];
};

ClipArms Load(const std::string& name) {
  ClipArms out;
  out.name = name;
  const bvh::Clip clip = load::ReadClip(std::string(MWARP_SHARED_MOCAP_DIR) + "/" + name + ".bvh");
  const figure::Figure fig(clip, figure::Spec{});
  const skeleton::Skeleton& s = fig.skeleton();
  const figure::Anatomy& anatomy = fig.anatomy();
  out.step_d = std::max(1, static_cast<int>(std::lround(1.0 / (12.0 * clip.frame_time))));
  skeleton::Pose p;
  for (Side side : {Side::kLeft, Side::kRight}) {
    const ik::ArmSolver solver(fig, side);
    const auto& ch = solver.chain();
    auto P = [&](int k) {
      return p.p_world[static_cast<std::size_t>(ch[static_cast<std::size_t>(k)])];
    };
    auto R = [&](int k) {
      return p.world_R_joint[static_cast<std::size_t>(ch[static_cast<std::size_t>(k)])];
    };
    for (int f = 0; f < clip.num_frames; ++f) {
      skeleton::ComputePose(s, clip.Frame(f), &p);
      Arm a;
      a.chest = R(0);
      a.basis = solver.Basis(a.chest);
      a.fwd = a.chest * anatomy.chest_forward();
      a.u = (P(4) - P(2)).normalized();
      const Vec3 upper = P(3) - P(2);
      a.pole = Perp(upper, a.u);
      a.bent = a.pole.norm() > std::sin(3.0 * kDegToRad) * upper.norm() * 0.5;
      a.pole.normalize();
      a.h = R(4) * anatomy.hand_axis(side);
      a.s = R(4) * anatomy.hand_side(side);
      a.arm_tilt = std::acos(std::clamp(a.u.dot(-a.basis.up), -1.0, 1.0)) * kRadToDeg;
      a.hand_tilt = std::acos(std::clamp(a.h.dot(-a.basis.up), -1.0, 1.0)) * kRadToDeg;
      out.arms[figure::SideIndex(side)].push_back(a);
    }
  }
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double P90(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() * 9 / 10];
}

// The prediction errors (degrees) of `rule` over the samples of `clips`.
using Rule = std::function<double(const Arm& start, const Arm& now, const Defs& d)>;
std::vector<double> Errors(const std::vector<ClipArms>& clips, const Rule& rule, const Defs& d) {
  std::vector<double> e;
  for (const ClipArms& c : clips) {
    for (const auto& arms : c.arms) {
      for (std::size_t f = 0; f + static_cast<std::size_t>(c.step_d) < arms.size(); f += 10) {
        const Arm& a0 = arms[f];
        const Arm& a1 = arms[f + static_cast<std::size_t>(c.step_d)];
        if (!a0.bent || !a1.bent) continue;
        // The start: frame f's arm carried onto frame f + D's chest.
        const Mat3 m = a1.chest * a0.chest.transpose();
        Arm start = a1;
        start.u = m * a0.u;
        start.pole = m * a0.pole;
        start.h = m * a0.h;
        start.s = m * a0.s;
        const double predicted = rule(start, a1, d);
        e.push_back(std::abs(Wrap(predicted - Phi(a1, a1.u, a1.pole, d))) * kRadToDeg);
      }
    }
  }
  return e;
}

double Keep(const Arm& s, const Arm& n, const Defs& d) {
  return Phi(n, n.u, ik::CarryPole(s.u, n.u, s.pole), d);
}

}  // namespace
}  // namespace mwarp::study

int main() {
  using namespace mwarp::study;
  using mwarp::ik::TablePhi;
  std::vector<ClipArms> train, held;
  for (const char* n : kTrain) train.push_back(Load(n));
  for (const char* n : kHeldOut) held.push_back(Load(n));

  std::printf(
      "Table 1 against captured phi (every 10th frame, bent elbows), median / p90 error, deg:\n");
  std::printf(
      "| definitions | beta sense | training clips | held-out clips |\n| --- | --- | --- | --- "
      "|\n");
  for (bool carried : {false, true}) {
    for (double sense : {1.0, -1.0}) {
      const Defs d{carried, sense};
      auto table_error = [&](const std::vector<ClipArms>& clips) {
        std::vector<double> e;
        for (const ClipArms& c : clips) {
          for (const auto& arms : c.arms) {
            for (std::size_t f = 0; f < arms.size(); f += 10) {
              if (!arms[f].bent) continue;
              const Arm& a = arms[f];
              e.push_back(std::abs(Wrap(Phi(a, a.u, a.pole, d) - TablePhi(Beta(a, a.h, a.s, d)))) *
                          mwarp::kRadToDeg);
            }
          }
        }
        return e;
      };
      const auto tr = table_error(train), ho = table_error(held);
      std::printf("| %s | %s | %.1f / %.1f | %.1f / %.1f |\n",
                  carried ? "swivel.h (carried)" : "old (projected)",
                  sense > 0 ? "swivel.h" : "reversed", Median(tr), P90(tr), Median(ho), P90(ho));
    }
  }
  // The sense of beta chosen on the training clips: the one Table 1 fits better.
  const Defs d{true, 1.0};

  // The coupling c of keep+c, fitted on the training clips (least squares on the residual).
  double sxy = 0, sxx = 0;
  for (const ClipArms& c : train) {
    for (const auto& arms : c.arms) {
      for (std::size_t f = 0; f + static_cast<std::size_t>(c.step_d) < arms.size(); f += 10) {
        const Arm& a0 = arms[f];
        const Arm& a1 = arms[f + static_cast<std::size_t>(c.step_d)];
        if (!a0.bent || !a1.bent) continue;
        const mwarp::Mat3 m = a1.chest * a0.chest.transpose();
        Arm s = a1;
        s.u = m * a0.u;
        s.pole = m * a0.pole;
        s.h = m * a0.h;
        s.s = m * a0.s;
        const double db = Wrap(Beta(a1, a1.h, a1.s, d) - Beta(s, s.h, s.s, d));
        const double r = Wrap(Phi(a1, a1.u, a1.pole, d) - Keep(s, a1, d));
        sxy += db * r;
        sxx += db * db;
      }
    }
  }
  const double c_fit = sxx > 0 ? sxy / sxx : 0.0;

  std::map<std::string, Rule> rules = {
      {"keep", Keep},
      {"relative",
       [](const Arm& s, const Arm& n, const Defs& e) {
         return Keep(s, n, e) + TablePhi(Beta(n, n.h, n.s, e)) - TablePhi(Beta(s, s.h, s.s, e));
       }},
      {"table",
       [](const Arm&, const Arm& n, const Defs& e) { return TablePhi(Beta(n, n.h, n.s, e)); }},
      {"previous", [](const Arm& s, const Arm&, const Defs& e) { return Phi(s, s.u, s.pole, e); }},
      {"keep+c",
       [c_fit](const Arm& s, const Arm& n, const Defs& e) {
         return Keep(s, n, e) + c_fit * Wrap(Beta(n, n.h, n.s, e) - Beta(s, s.h, s.s, e));
       }},
  };
  std::printf(
      "\nPredicting the captured elbow 1/12 s ahead from the captured wrist pose (swivel.h's\n"
      "definitions; keep+c: c = %.3f fitted on the training clips), error median / p90, deg:\n",
      c_fit);
  std::printf(
      "| rule | training clips | held-out clips | n (held-out) |\n| --- | --- | --- | --- |\n");
  for (const auto& [name, rule] : rules) {
    const auto tr = Errors(train, rule, d), ho = Errors(held, rule, d);
    std::printf("| %s | %.2f / %.2f | %.2f / %.2f | %zu |\n", name.c_str(), Median(tr), P90(tr),
                Median(ho), P90(ho), ho.size());
  }

  std::printf(
      "\nJumps per 1/12 s, median, deg (all clips):\n| definitions | beta, hand within 15 deg of "
      "hanging | beta, elsewhere | phi, arm within 15 deg of hanging | phi, elsewhere |\n| --- | "
      "--- | --- | --- | --- |\n");
  for (bool carried : {false, true}) {
    const Defs dd{carried, 1.0};
    std::vector<double> bn, bf, pn, pf;
    for (const auto* set : {&train, &held}) {
      for (const ClipArms& c : *set) {
        for (const auto& arms : c.arms) {
          for (std::size_t f = 0; f + static_cast<std::size_t>(c.step_d) < arms.size(); f += 10) {
            const Arm& a = arms[f];
            const Arm& b = arms[f + static_cast<std::size_t>(c.step_d)];
            const double db =
                std::abs(Wrap(Beta(b, b.h, b.s, dd) - Beta(a, a.h, a.s, dd))) * mwarp::kRadToDeg;
            (a.hand_tilt < 15 ? bn : bf).push_back(db);
            if (a.bent && b.bent) {
              const double dp = std::abs(Wrap(Phi(b, b.u, b.pole, dd) - Phi(a, a.u, a.pole, dd))) *
                                mwarp::kRadToDeg;
              (a.arm_tilt < 15 ? pn : pf).push_back(dp);
            }
          }
        }
      }
    }
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f |\n",
                carried ? "swivel.h (carried)" : "old (projected)", Median(bn), Median(bf),
                Median(pn), Median(pf));
  }

  std::printf(
      "\nThe same take on two rigs (cmu_05_20 Daz vs MotionBuilder), |difference|, median / p90, "
      "deg:\n| definitions | phi | beta |\n| --- | --- | --- |\n");
  {
    const ClipArms daz = Load("cmu_05_20_dance_daz");
    const ClipArms mb = Load("cmu_05_20_dance_mb");
    for (bool carried : {false, true}) {
      const Defs dd{carried, 1.0};
      std::vector<double> dp, dbeta;
      for (int side = 0; side < 2; ++side) {
        for (std::size_t f = 0; f < std::min(daz.arms[side].size(), mb.arms[side].size()); f += 5) {
          const Arm& a = daz.arms[side][f];
          const Arm& b = mb.arms[side][f];
          if (!a.bent || !b.bent) continue;
          dp.push_back(std::abs(Wrap(Phi(a, a.u, a.pole, dd) - Phi(b, b.u, b.pole, dd))) *
                       mwarp::kRadToDeg);
          dbeta.push_back(std::abs(Wrap(Beta(a, a.h, a.s, dd) - Beta(b, b.h, b.s, dd))) *
                          mwarp::kRadToDeg);
        }
      }
      std::printf("| %s | %.1f / %.1f | %.1f / %.1f |\n",
                  carried ? "swivel.h (carried)" : "old (projected)", Median(dp), P90(dp),
                  Median(dbeta), P90(dbeta));
    }
  }
  return 0;
}
