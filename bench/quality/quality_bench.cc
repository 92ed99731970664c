// Motion quality between and around keys (issue 9), on the shared human clips. Prints figures,
// asserts nothing. Every edit goes through a `mwarp` binary (default: this build's; `--mwarp
// PATH` measures another, e.g. an older build, on the same cases), and every figure is measured
// on FK of the written file with this build's skeleton and limit definitions, so two binaries are
// compared on equal terms.
//
// Cases (each per clip and side where the clip allows it):
//  circle-N-hanging / circle-N-bent: the hand traces a circle of 5% of the arm in the chest's
//      frontal plane over half a second, keys every N = 1, 2, 3 frames (k = N), on the window
//      where the arm hangs most (mean tilt < 20 degrees) and where the elbow is bent most.
//  wrist-5%: single-frame (k = 0) wrist moves of 5% of the arm in random directions, binned by the
//      shoulder -> wrist axis' tilt from the chest's down axis; the moves that reach their goal.
//  head-roll / head-pitch: the head keeps its place (moved 1e-4 of the arm) and turns 10 degrees
//      about the chest's forward / right axis, k = a sixth of a second.
//  foot-plant: the root sinks by 5% of the leg over a quarter second while both feet are held at
//      their captured positions on every frame.
//  reach-out: the hand pulled out along the arm by up to 15% of it (past full reach) and back over
//      half a second, a key on every frame: the elbow's speed as it snaps straight.
//  foot+hand: a foot key pushed 10% of the leg below its reach (the hips must move) and a hand
//      key 3 frames later; head+hand: a 10-degree head turn and a hand key 6 frames later.
// Figures:
//  speed: the worst ratio, over the chain's joints and the frames of the edited span, of the
//      edited joint's angular speed (local rotation per frame) to 3 x its captured speed (the
//      largest of the 5 frames around) + what the keys ask for (1.5 x the largest average rate of
//      the joint's displacement between neighbouring keys or window edges, over the segment that
//      holds the frame and the two beside it: a smooth step peaks at 1.5 x its average rate, and
//      a curve through keys cannot stop dead at one) + 0.2 deg/frame of noise; <= 1 meets the
//      issue's bound.
//  path: worst distance between the wrist and the circle at frames between keys, % of the arm;
//  key error: the same at the keys (0 unless --args "--soft-reach S" lets the wrist stop short).
//  turn: the upper arm's world rotation per 5% wrist move, degrees (median / p90 / max).
//  hands: the largest move of either hand, % of the arm.
//  limits: frames that break a limit the original frame kept (tolerance 0.5 degrees).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "figure/anatomy.h"
#include "figure/limits.h"
#include "figure/roles.h"
#include "load/load.h"
#include "skeleton/skeleton.h"

namespace mwarp::quality {
namespace {

using figure::Role;
using nlohmann::json;

const char* kClips[] = {"cmu_01_01_jumps",
                        "cmu_01_03_climb_swing",
                        "cmu_02_01_walk",
                        "cmu_02_02_walk_daz",
                        "cmu_05_02_dance_pirouette",
                        "cmu_05_20_dance_daz",
                        "cmu_05_20_dance_mb",
                        "cmu_06_14_basketball_dribble_shoot",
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

double RotAngle(const Mat3& r) {
  const Vec3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(skew.norm() / 2.0, (r.trace() - 1.0) / 2.0);
}
double Deg(double rad) { return rad * kRadToDeg; }

struct Loaded {
  std::string name;
  std::string path;
  bvh::Clip clip;
  std::unique_ptr<skeleton::Skeleton> s;
  figure::RoleMap roles;
  std::unique_ptr<figure::Anatomy> anatomy;
  figure::BodyMeasures body;
  double fps = 30;
  double arm[2] = {0, 0};
  double leg[2] = {0, 0};
  std::vector<skeleton::Pose> poses;  // captured
};

int J(const Loaded& c, Role r) { return c.roles[r]; }

std::string g_mwarp;
std::string g_extra;  // --args "...": extra arguments of every mwarp edit (e.g. --soft-reach 0.05)
bool g_keep = false;  // --keep: leave each run's constraints and output in the temporary folder
bool g_verbose = false;
std::string g_tmp;
int g_runs = 0;

// Runs `mwarp edit` on the clip with `constraints`; the edited values, empty if it failed.
std::vector<double> Edit(const Loaded& c, const json& constraints) {
  const std::string base = g_tmp + "/run" + std::to_string(g_runs++);
  {
    std::ofstream out(base + ".json");
    out << json{{"version", 1}, {"constraints", constraints}}.dump();
  }
  const std::string cmd = "'" + g_mwarp + "' edit -q " + g_extra + " '" + c.path + "' '" + base +
                          ".json' -o '" + base + ".bvh' 2>" + base + ".err";
  const int rc = std::system(cmd.c_str());
  if (!WIFEXITED(rc) || (WEXITSTATUS(rc) != 0 && WEXITSTATUS(rc) != 4)) {
    std::fprintf(stderr, "  %s: mwarp failed (%d), see %s.err\n", c.name.c_str(), rc, base.c_str());
    return {};
  }
  bvh::Clip out = load::ReadClip(base + ".bvh");
  if (g_keep) {
    std::printf("  (run %s)\n", base.c_str());
    return out.values;
  }
  std::filesystem::remove(base + ".json");
  std::filesystem::remove(base + ".bvh");
  std::filesystem::remove(base + ".err");
  return out.values;
}

std::vector<skeleton::Pose> Poses(const Loaded& c, const std::vector<double>& values) {
  std::vector<skeleton::Pose> p(static_cast<std::size_t>(c.clip.num_frames));
  const std::size_t nc = static_cast<std::size_t>(c.clip.num_channels);
  for (int f = 0; f < c.clip.num_frames; ++f) {
    skeleton::ComputePose(
        *c.s, std::span<const double>(values).subspan(static_cast<std::size_t>(f) * nc, nc),
        &p[static_cast<std::size_t>(f)]);
  }
  return p;
}

Mat3 Local(const std::vector<skeleton::Pose>& p, const Loaded& c, int j, int f) {
  const int parent = c.s->joint(j).parent;
  const Mat3& w = p[static_cast<std::size_t>(f)].world_R_joint[static_cast<std::size_t>(j)];
  return parent < 0 ? w
                    : Mat3(p[static_cast<std::size_t>(f)]
                               .world_R_joint[static_cast<std::size_t>(parent)]
                               .transpose() *
                           w);
}

// The speed figure of joint j over [a, b], with displacement points at `keys` (frames where the
// displacement is set) and the window edges `lo - 1`, `hi + 1` (none moved there).
double SpeedRatio(const Loaded& c, const std::vector<skeleton::Pose>& e, int j, int a, int b,
                  const std::vector<int>& keys, int lo, int hi) {
  const int n = c.clip.num_frames;
  auto cap_speed = [&](int f) {
    if (f < 0 || f + 1 >= n) return 0.0;
    return RotAngle(Local(c.poses, c, j, f).transpose() * Local(c.poses, c, j, f + 1));
  };
  auto disp = [&](int f) { return Mat3(Local(e, c, j, f) * Local(c.poses, c, j, f).transpose()); };
  std::vector<int> pts;
  if (lo - 1 >= 0) pts.push_back(lo - 1);
  for (int k : keys) pts.push_back(k);
  if (hi + 1 < n) pts.push_back(hi + 1);
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  double worst = 0.0;
  for (int f = std::max(0, a); f + 1 < n && f <= b; ++f) {
    const double w = RotAngle(Local(e, c, j, f).transpose() * Local(e, c, j, f + 1));
    double cap = 0.0;
    for (int g = f - 2; g <= f + 2; ++g) cap = std::max(cap, cap_speed(g));
    // The average rate of the displacement over the segment between points that holds f and
    // over its two neighbours: a smooth curve through the points cannot stop dead at a point.
    double ask = 0.0;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      if (pts[i] <= f && f < pts[i + 1]) {
        for (std::size_t s = i > 0 ? i - 1 : i; s <= i + 1 && s + 1 < pts.size(); ++s) {
          ask = std::max(
              ask, RotAngle(disp(pts[s]).transpose() * disp(pts[s + 1])) / (pts[s + 1] - pts[s]));
        }
      }
    }
    const double ratio = w / (3.0 * cap + 1.5 * ask + 0.2 * kDegToRad);
    if (g_verbose && ratio > 1.0) {
      std::printf(
          "    speed %.2f at frame %d joint %s: %.2f deg/frame, captured %.2f, asked %.2f\n", ratio,
          f, c.s->joint(j).name.c_str(), Deg(w), Deg(cap), Deg(ask));
    }
    worst = std::max(worst, ratio);
  }
  return worst;
}

int LimitFrames(const Loaded& c, const std::vector<skeleton::Pose>& e, int a, int b) {
  const figure::JointLimits l = figure::DefaultJointLimits();
  int bad = 0;
  for (int f = std::max(0, a); f <= std::min(b, c.clip.num_frames - 1); ++f) {
    const auto& o = c.poses[static_cast<std::size_t>(f)];
    const auto& x = e[static_cast<std::size_t>(f)];
    if (!figure::CheckLimits(l, c.anatomy->Measure(o, l), c.anatomy->Measure(x, l), 0.5 * kDegToRad)
             .empty()) {
      ++bad;
    }
  }
  return bad;
}

struct Row {
  std::string label;
  std::vector<double> speed, path, hands, turn, key;
  int limits = 0;
  int cases = 0;
};
std::map<std::string, Row> g_rows;
std::string g_where;  // the clip and side of the case being measured (--verbose)

void Add(const std::string& label, double speed, double path, double hands, int limits,
         double key = -1) {
  if (g_verbose) {
    std::printf("  %-18s %-40s speed %6.2f path %7.2f hands %6.2f limits %d\n", label.c_str(),
                g_where.c_str(), speed, path, hands, limits);
  }
  Row& r = g_rows[label];
  r.label = label;
  if (speed >= 0) r.speed.push_back(speed);
  if (path >= 0) r.path.push_back(path);
  if (hands >= 0) r.hands.push_back(hands);
  if (key >= 0) r.key.push_back(key);
  r.limits += limits;
  ++r.cases;
}

Vec3 P(const skeleton::Pose& p, int j) { return p.p_world[static_cast<std::size_t>(j)]; }
Mat3 R(const skeleton::Pose& p, int j) { return p.world_R_joint[static_cast<std::size_t>(j)]; }
json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json QuatJson(const Mat3& r) {
  const Quat q(r);
  return {{"quaternion", json::array({q.w(), q.x(), q.y(), q.z()})}};
}

struct ArmRoles {
  Role chest = Role::kChest, collar, shoulder, elbow, wrist;
};
ArmRoles Arm(int side) {
  return side ? ArmRoles{Role::kChest, Role::kRightCollar, Role::kRightShoulder, Role::kRightElbow,
                         Role::kRightWrist}
              : ArmRoles{Role::kChest, Role::kLeftCollar, Role::kLeftShoulder, Role::kLeftElbow,
                         Role::kLeftWrist};
}
const char* Effector(int side) { return side ? "right_hand" : "left_hand"; }

double Tilt(const Loaded& c, int side, int f) {
  const ArmRoles a = Arm(side);
  const auto& p = c.poses[static_cast<std::size_t>(f)];
  const Vec3 axis = (P(p, J(c, a.wrist)) - P(p, J(c, a.shoulder))).normalized();
  const Vec3 down = -(R(p, J(c, a.chest)) * c.anatomy->chest_up());
  return std::acos(std::clamp(axis.dot(down), -1.0, 1.0)) * kRadToDeg;
}
double Interior(const Loaded& c, int side, int f) {
  const ArmRoles a = Arm(side);
  const auto& p = c.poses[static_cast<std::size_t>(f)];
  const Vec3 u = P(p, J(c, a.shoulder)) - P(p, J(c, a.elbow));
  const Vec3 v = P(p, J(c, a.wrist)) - P(p, J(c, a.elbow));
  return std::atan2(u.cross(v).norm(), u.dot(v)) * kRadToDeg;
}

void Circles(const Loaded& c) {
  const int n = c.clip.num_frames;
  const int w = std::max(12, static_cast<int>(std::lround(0.5 * c.fps)));
  if (n < w + 8) return;
  for (int side = 0; side < 2; ++side) {
    const ArmRoles a = Arm(side);
    for (const char* kind : {"hanging", "bent"}) {
      // The window where the arm hangs most / the elbow is bent most.
      int best = -1;
      double best_v = 1e9;
      for (int f0 = 4; f0 + w + 4 < n; f0 += std::max(1, w / 4)) {
        double v = 0;
        for (int f = f0; f < f0 + w; ++f)
          v += std::string(kind) == "hanging" ? Tilt(c, side, f) : Interior(c, side, f);
        v /= w;
        if (v < best_v) {
          best_v = v;
          best = f0;
        }
      }
      if (best < 0 || (std::string(kind) == "hanging" ? best_v > 20 : best_v > 130)) continue;
      const double r = 0.05 * c.arm[side];
      auto path = [&](int f) {
        const auto& p = c.poses[static_cast<std::size_t>(f)];
        const Mat3 ch = R(p, J(c, a.chest));
        const Vec3 e1 = ch * c.anatomy->chest_right();
        const Vec3 e2 = ch * c.anatomy->chest_up();
        const double th = 2 * kPi * (f - best) / w;
        return Vec3(P(p, J(c, a.wrist)) + r * (std::cos(th) - 1.0) * e1 + r * std::sin(th) * e2);
      };
      g_where = c.name + " " + (side ? "right" : "left") + " from " + std::to_string(best);
      for (int step : {1, 2, 3}) {
        json cs = json::array();
        std::vector<int> keys;
        for (int f = best; f <= best + w; f += step) {
          cs.push_back({{"frame", f},
                        {"effector", Effector(side)},
                        {"position", Vec(path(f))},
                        {"k", step}});
          keys.push_back(f);
        }
        const std::vector<double> v = Edit(c, cs);
        if (v.empty()) continue;
        const std::vector<skeleton::Pose> e = Poses(c, v);
        double dev = 0, key = 0;
        for (int f = best; f <= best + w; ++f) {
          const double d =
              (P(e[static_cast<std::size_t>(f)], J(c, a.wrist)) - path(f)).norm() / c.arm[side];
          ((f - best) % step == 0 ? key : dev) = std::max((f - best) % step == 0 ? key : dev, d);
        }
        double speed = 0;
        for (Role role : {a.chest, a.collar, a.shoulder, a.elbow, a.wrist}) {
          speed = std::max(speed, SpeedRatio(c, e, J(c, role), best - step - 2, best + w + step + 2,
                                             keys, best - step, best + w + step));
        }
        Add("circle-" + std::to_string(step) + "-" + kind, speed, 100 * dev, -1,
            LimitFrames(c, e, best - step, best + w + step), 100 * key);
      }
    }
  }
}

// A hand pulled out along its arm past full reach and back (keys on every frame): the elbow's
// snap at full extension, in degrees per frame, against the capture's; and the key error.
void ReachOut(const Loaded& c, std::vector<double>* snap, std::vector<double>* captured,
              std::vector<double>* key_error) {
  const int n = c.clip.num_frames;
  const int w = std::max(12, static_cast<int>(std::lround(0.5 * c.fps)));
  if (n < w + 8) return;
  const int f0 = n / 2 - w / 2;
  for (int side = 0; side < 2; ++side) {
    const ArmRoles a = Arm(side);
    json cs = json::array();
    std::vector<Vec3> targets;
    for (int f = f0; f <= f0 + w; ++f) {
      const auto& p = c.poses[static_cast<std::size_t>(f)];
      const Vec3 dir = (P(p, J(c, a.wrist)) - P(p, J(c, a.shoulder))).normalized();
      targets.push_back(P(p, J(c, a.wrist)) +
                        0.15 * c.arm[side] * std::sin(kPi * (f - f0) / w) * dir);
      cs.push_back({{"frame", f},
                    {"effector", Effector(side)},
                    {"position", Vec(targets.back())},
                    {"k", 1}});
    }
    const std::vector<double> v = Edit(c, cs);
    if (v.empty()) continue;
    const std::vector<skeleton::Pose> e = Poses(c, v);
    const int el = J(c, a.elbow);
    double s = 0, cap = 0, err = 0;
    for (int f = f0; f < f0 + w; ++f) {
      s = std::max(s, Deg(RotAngle(Local(e, c, el, f).transpose() * Local(e, c, el, f + 1))));
      cap = std::max(
          cap, Deg(RotAngle(Local(c.poses, c, el, f).transpose() * Local(c.poses, c, el, f + 1))));
      err = std::max(err, (P(e[static_cast<std::size_t>(f)], J(c, a.wrist)) -
                           targets[static_cast<std::size_t>(f - f0)])
                                  .norm() /
                              c.arm[side]);
    }
    snap->push_back(s);
    captured->push_back(cap);
    key_error->push_back(100 * err);
  }
}

void WristMoves(const Loaded& c, std::map<int, std::vector<double>>* turns,
                std::map<int, std::vector<double>>* elbow) {
  const int n = c.clip.num_frames;
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  const double bins[] = {0, 5, 10, 20, 40, 90, 181};
  for (int side = 0; side < 2; ++side) {
    const ArmRoles a = Arm(side);
    json cs = json::array();
    struct Sample {
      int frame, bin;
      Vec3 target;
    };
    std::vector<Sample> frames;
    const int step = std::max(2, n / 300);
    for (int f = 1; f < n; f += step) {
      Vec3 d(nd(rng), nd(rng), nd(rng));
      d.normalize();
      cs.push_back({{"frame", f},
                    {"effector", Effector(side)},
                    {"offset", Vec(0.05 * c.arm[side] * d)},
                    {"k", 0}});
      const double tilt = Tilt(c, side, f);
      int b = 0;
      while (b < 5 && tilt >= bins[b + 1]) ++b;
      frames.push_back(
          {f, b, P(c.poses[static_cast<std::size_t>(f)], J(c, a.wrist)) + 0.05 * c.arm[side] * d});
    }
    const std::vector<double> v = Edit(c, cs);
    if (v.empty()) continue;
    const std::vector<skeleton::Pose> e = Poses(c, v);
    for (const auto& [f, b, target] : frames) {
      const auto& o = c.poses[static_cast<std::size_t>(f)];
      const auto& x = e[static_cast<std::size_t>(f)];
      // Moves a limit stopped (the goal missed: `limited`) are a different story: reached only.
      if ((P(x, J(c, a.wrist)) - target).norm() > 1e-6 * c.arm[side]) continue;
      const int sh = J(c, a.shoulder);
      (*turns)[b].push_back(Deg(RotAngle(R(o, sh).transpose() * R(x, sh))));
      if (g_verbose && turns->at(b).back() > 25) {
        std::printf("  wrist-5%%            %-40s frame %d %s turn %.1f\n", c.name.c_str(), f,
                    side ? "right" : "left", turns->at(b).back());
      }
      (*elbow)[b].push_back((P(x, J(c, a.elbow)) - P(o, J(c, a.elbow))).norm() /
                            std::max(1e-12, (P(x, J(c, a.wrist)) - P(o, J(c, a.wrist))).norm()));
    }
  }
}

void HeadTurns(const Loaded& c) {
  g_where = c.name;
  const int n = c.clip.num_frames;
  const int k = std::max(3, static_cast<int>(std::lround(c.fps / 6)));
  if (J(c, Role::kHead) < 0 || n < 2 * k + 4) return;
  for (const char* kind : {"roll", "pitch"}) {
    for (int q = 1; q <= 3; ++q) {
      const int m = n * q / 4;
      if (m - k < 1 || m + k >= n - 1) continue;
      g_where = c.name + " frame " + std::to_string(m);
      const auto& p = c.poses[static_cast<std::size_t>(m)];
      const Mat3 ch = R(p, J(c, Role::kChest));
      const Vec3 axis = ch * (std::string(kind) == "roll" ? c.anatomy->chest_forward()
                                                          : c.anatomy->chest_right());
      const Mat3 want =
          Eigen::AngleAxisd(10 * kDegToRad, axis).toRotationMatrix() * R(p, J(c, Role::kHead));
      json cs = json::array({{{"frame", m},
                              {"effector", "head"},
                              {"offset", Vec(1e-4 * c.arm[1] * Vec3(0.6, 0, 0.8))},
                              {"orientation", QuatJson(want)},
                              {"k", k}}});
      const std::vector<double> v = Edit(c, cs);
      if (v.empty()) continue;
      const std::vector<skeleton::Pose> e = Poses(c, v);
      double hands = 0;
      for (int f = m - k; f <= m + k; ++f) {
        for (int side = 0; side < 2; ++side) {
          const int wr = J(c, Arm(side).wrist);
          hands = std::max(hands, (P(e[static_cast<std::size_t>(f)], wr) -
                                   P(c.poses[static_cast<std::size_t>(f)], wr))
                                          .norm() /
                                      c.arm[side]);
        }
      }
      double speed = 0;
      for (Role role : {Role::kChest, Role::kNeck, Role::kHead}) {
        if (J(c, role) >= 0)
          speed = std::max(speed,
                           SpeedRatio(c, e, J(c, role), m - k - 2, m + k + 2, {m}, m - k, m + k));
      }
      Add(std::string("head-") + kind, speed, -1, 100 * hands, LimitFrames(c, e, m - k, m + k));
    }
  }
}

void FootPlants(const Loaded& c) {
  g_where = c.name;
  const int n = c.clip.num_frames;
  const int k = std::max(3, static_cast<int>(std::lround(c.fps / 4)));
  if (n < 2 * k + 8) return;
  const int m = n / 2;
  json cs = json::array();
  cs.push_back({{"frame", m},
                {"effector", "root"},
                {"offset", Vec(-0.05 * c.leg[1] * c.body.up)},
                {"k", k}});
  std::vector<int> keys;
  for (int f = m - k; f <= m + k; ++f) {
    for (const char* foot : {"left_foot", "right_foot"}) {
      const Role ankle = std::string(foot) == "left_foot" ? Role::kLeftAnkle : Role::kRightAnkle;
      cs.push_back({{"frame", f},
                    {"effector", foot},
                    {"position", Vec(P(c.poses[static_cast<std::size_t>(f)], J(c, ankle)))},
                    {"k", 1}});
    }
    keys.push_back(f);
  }
  const std::vector<double> v = Edit(c, cs);
  if (v.empty()) return;
  const std::vector<skeleton::Pose> e = Poses(c, v);
  double speed = 0, slide = 0;
  for (Role role : {Role::kLeftHip, Role::kLeftKnee, Role::kLeftAnkle, Role::kRightHip,
                    Role::kRightKnee, Role::kRightAnkle}) {
    speed = std::max(
        speed, SpeedRatio(c, e, J(c, role), m - k - 3, m + k + 3, keys, m - k - 1, m + k + 1));
  }
  for (int f = m - k; f <= m + k; ++f) {
    for (Role ankle : {Role::kLeftAnkle, Role::kRightAnkle}) {
      slide = std::max(slide, (P(e[static_cast<std::size_t>(f)], J(c, ankle)) -
                               P(c.poses[static_cast<std::size_t>(f)], J(c, ankle)))
                                      .norm() /
                                  c.leg[1]);
    }
  }
  Add("foot-plant", speed, 100 * slide, -1, LimitFrames(c, e, m - k - 1, m + k + 1));
}

void TwoChains(const Loaded& c) {
  g_where = c.name;
  const int n = c.clip.num_frames;
  const int k = std::max(4, static_cast<int>(std::lround(c.fps / 4)));
  if (n < 2 * k + 16) return;
  const int m = n / 3;
  const int hips = c.anatomy->hips_joint();
  {  // foot key out of reach (the hips move), hand key 3 frames later
    const auto& p = c.poses[static_cast<std::size_t>(m)];
    json cs = json::array();
    cs.push_back({{"frame", m},
                  {"effector", "right_foot"},
                  {"offset", Vec(-0.1 * c.leg[1] * c.body.up)},
                  {"k", k}});
    cs.push_back({{"frame", m + 3},
                  {"effector", "right_hand"},
                  {"offset", Vec(0.05 * c.arm[1] * Vec3(0.6, 0.0, 0.8))},
                  {"k", k}});
    (void)p;
    const std::vector<double> v = Edit(c, cs);
    if (!v.empty()) {
      const std::vector<skeleton::Pose> e = Poses(c, v);
      // The hips' linear speed against 3 x the captured plus what the key asks.
      double worst = 0;
      const Vec3 d0 =
          P(e[static_cast<std::size_t>(m)], hips) - P(c.poses[static_cast<std::size_t>(m)], hips);
      const double ask = d0.norm() / k;
      for (int f = m - k - 2; f <= m + k + 5; ++f) {
        if (f < 0 || f + 1 >= n) continue;
        const double sp =
            (P(e[static_cast<std::size_t>(f + 1)], hips) - P(e[static_cast<std::size_t>(f)], hips))
                .norm();
        double cap = 0;
        for (int g = std::max(0, f - 2); g <= std::min(n - 2, f + 2); ++g) {
          cap = std::max(cap, (P(c.poses[static_cast<std::size_t>(g + 1)], hips) -
                               P(c.poses[static_cast<std::size_t>(g)], hips))
                                  .norm());
        }
        worst = std::max(worst, sp / (3 * cap + 1.5 * ask + 1e-4 * c.leg[1]));
      }
      Add("foot+hand-3", worst, -1, -1, LimitFrames(c, e, m - k, m + 3 + k));
    }
  }
  if (J(c, Role::kHead) >= 0) {  // head turn, hand key 6 frames later
    const auto& p = c.poses[static_cast<std::size_t>(m)];
    const Vec3 up = R(p, J(c, Role::kChest)) * c.anatomy->chest_up();
    const Mat3 want =
        Eigen::AngleAxisd(10 * kDegToRad, up).toRotationMatrix() * R(p, J(c, Role::kHead));
    json cs = json::array();
    cs.push_back({{"frame", m},
                  {"effector", "head"},
                  {"offset", Vec(0.02 * c.arm[1] * Vec3(0.6, 0.0, 0.8))},
                  {"orientation", QuatJson(want)},
                  {"k", k}});
    cs.push_back({{"frame", m + 6},
                  {"effector", "right_hand"},
                  {"offset", Vec(0.05 * c.arm[1] * Vec3(0.6, 0.0, 0.8))},
                  {"k", k}});
    const std::vector<double> v = Edit(c, cs);
    if (!v.empty()) {
      const std::vector<skeleton::Pose> e = Poses(c, v);
      const double speed = SpeedRatio(c, e, J(c, Role::kChest), m - k - 2, m + 6 + k + 2,
                                      {m, m + 6}, m - k, m + 6 + k);
      Add("head+hand-6", speed, -1, -1, LimitFrames(c, e, m - k, m + 6 + k));
    }
  }
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}
double Max(const std::vector<double>& v) {
  return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

}  // namespace
}  // namespace mwarp::quality

int main(int argc, char** argv) {
  using namespace mwarp::quality;
  g_mwarp = MWARP_BINARY;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--mwarp" && i + 1 < argc)
      g_mwarp = argv[++i];
    else if (a == "--clip" && i + 1 < argc)
      only = argv[++i];
    else if (a == "--verbose")
      g_verbose = true;
    else if (a == "--args" && i + 1 < argc)
      g_extra = argv[++i];
    else if (a == "--keep")
      g_keep = g_verbose = true;
    else {
      std::fprintf(stderr,
                   "usage: %s [--mwarp PATH] [--args \"MWARP EDIT ARGS\"] [--clip NAME] "
                   "[--verbose] [--keep]\n",
                   argv[0]);
      return 2;
    }
  }
  char dir[] = "/tmp/mwarp-quality-XXXXXX";
  g_tmp = mkdtemp(dir);
  std::map<int, std::vector<double>> turns, elbow;
  std::vector<double> snap, snap_captured, snap_error;
  int clips = 0;
  for (const char* name : kClips) {
    if (!only.empty() && only != name) continue;
    Loaded c;
    c.name = name;
    c.path = std::string(MWARP_SHARED_MOCAP_DIR) + "/" + name + ".bvh";
    c.clip = mwarp::load::ReadClip(c.path);
    c.s = std::make_unique<mwarp::skeleton::Skeleton>(
        c.clip, mwarp::skeleton::DetectPositionPolicy(c.clip));
    c.roles = mwarp::figure::DetectRoles(*c.s);
    c.anatomy =
        std::make_unique<mwarp::figure::Anatomy>(*c.s, c.roles, c.clip.Frame(0), c.clip.values);
    c.body = mwarp::figure::Measure(*c.s, c.roles, c.clip.Frame(0));
    c.fps = 1.0 / c.clip.frame_time;
    for (int s = 0; s < 2; ++s) {
      c.arm[s] = c.body.upper_arm[s] + c.body.lower_arm[s];
      c.leg[s] = c.body.upper_leg[s] + c.body.lower_leg[s];
    }
    c.poses = Poses(c, c.clip.values);
    ++clips;
    Circles(c);
    WristMoves(c, &turns, &elbow);
    ReachOut(c, &snap, &snap_captured, &snap_error);
    HeadTurns(c);
    FootPlants(c);
    TwoChains(c);
  }
  if (!g_keep) std::filesystem::remove_all(g_tmp);
  std::printf("mwarp quality bench: %s %s, %d clips, %d edits\n\n", g_mwarp.c_str(),
              g_extra.c_str(), clips, g_runs);
  std::printf(
      "| case | n | worst speed ratio (<= 1) | path between keys, %% of arm | key error, %% of arm "
      "| hands moved, %% of arm | new limit frames |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  for (const auto& [label, r] : g_rows) {
    auto cell = [](const std::vector<double>& v) {
      char b[64];
      if (v.empty()) return std::string("-");
      std::snprintf(b, sizeof b, "%.2f", Max(v));
      return std::string(b);
    };
    std::printf("| %s | %d | %s | %s | %s | %s | %d |\n", label.c_str(), r.cases,
                cell(r.speed).c_str(), cell(r.path).c_str(), cell(r.key).c_str(),
                cell(r.hands).c_str(), r.limits);
  }
  std::printf(
      "\n| arm tilt from vertical | n | upper-arm turn per 5%% wrist move: median / p90 / max, deg "
      "| elbow move / wrist move: median / max |\n");
  std::printf("| --- | --- | --- | --- |\n");
  const char* bins[] = {"0-5", "5-10", "10-20", "20-40", "40-90", "90-180"};
  for (auto& [b, v] : turns) {
    std::printf("| %s | %zu | %.1f / %.1f / %.1f | %.2f / %.2f |\n", bins[b], v.size(),
                Percentile(v, 0.5), Percentile(v, 0.9), Max(v), Percentile(elbow[b], 0.5),
                Max(elbow[b]));
  }
  std::printf(
      "\n| hand pulled past full reach, keys every frame | n | elbow speed: median / max, "
      "deg/frame | captured elbow: max | key error: max, %% of arm |\n");
  std::printf("| --- | --- | --- | --- | --- |\n");
  std::printf("| %s | %zu | %.1f / %.1f | %.1f | %.2f |\n",
              g_extra.empty() ? "keys exact" : g_extra.c_str(), snap.size(), Percentile(snap, 0.5),
              Max(snap), Max(snap_captured), Max(snap_error));
  return 0;
}
