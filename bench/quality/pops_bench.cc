// Pops next to keys (issue 20), on the shared human clips: hard but human goals, edited in
// process (edit::Run, as `mwarp edit` runs it), every figure measured by FK of the edited values.
// Prints a table, asserts nothing.
//
// Cases (per clip and side, at three frames spread over the clip, radius k = 0.5 s):
//  behind-shoulder: the hand behind the opposite shoulder (a quarter arm behind it, a tenth
//      above), no orientation;
//  across-body: the hand in front of the opposite hip;
//  behind-back: both hands behind the pelvis, both feet and the head held where they are: five
//      effectors at one frame;
//  free-hand: the hand raised by half an arm and pushed forward by a third, no orientation (the
//      forearm and hand as a person would carry them);
//  dense-track: a key on every frame for one second, the hand following another clip's wrist path
//      (relative to its chest, scaled by the arms' lengths), k = 1.
// Figures (the bounds of issue 20):
//  speed: the worst ratio, over the arm chain's joints (chest, collar, shoulder, elbow, wrist) and
//      the frames of the window, of the edited joint's angular speed to 3 x its captured speed
//      (largest of the 5 frames around) + what the keys ask (2 x the largest average rate of
//      its displacement between neighbouring keys or window edges) + 0.2 deg/frame; <= 1 meets
//      the bound;
//  twist: the same ratio for the forearm's twist (pronation/supination, limits.h) alone;
//  over: frames where some joint's ratio exceeds 1, and how many of those the report warns of;
//  unmet: keys the edit reports as not met.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "edit/edit.h"
#include "figure/figure.h"
#include "load/load.h"
#include "skeleton/skeleton.h"

namespace mwarp::pops {
namespace {

using figure::Role;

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

struct Clip {
  std::string name;
  bvh::Clip clip;
  std::unique_ptr<figure::Figure> figure;
  double arm[2] = {0, 0};
  double fps = 30;
  const std::vector<skeleton::Pose>* poses = nullptr;  // captured
  int J(Role r) const { return figure->roles()[r]; }
};

Vec3 P(const skeleton::Pose& p, int j) { return p.p_world[U(j)]; }
Mat3 R(const skeleton::Pose& p, int j) { return p.world_R_joint[U(j)]; }

Mat3 Local(const std::vector<skeleton::Pose>& p, const Clip& c, int j, int f) {
  const int parent = c.figure->skeleton().joint(j).parent;
  const Mat3& w = p[U(f)].world_R_joint[U(j)];
  return parent < 0 ? w : Mat3(p[U(f)].world_R_joint[U(parent)].transpose() * w);
}

const Role kWrist[2] = {Role::kLeftWrist, Role::kRightWrist};
const Role kElbow[2] = {Role::kLeftElbow, Role::kRightElbow};
const Role kShoulder[2] = {Role::kLeftShoulder, Role::kRightShoulder};
const Role kCollar[2] = {Role::kLeftCollar, Role::kRightCollar};
const figure::Side kSide[2] = {figure::Side::kLeft, figure::Side::kRight};

double ForearmTwist(const Clip& c, const skeleton::Pose& p, int side) {
  return c.figure->anatomy().ForearmTwist(kSide[side], R(p, c.J(kShoulder[side])),
                                          R(p, c.J(kWrist[side])), P(p, c.J(kShoulder[side])),
                                          P(p, c.J(kElbow[side])), P(p, c.J(kWrist[side])));
}

// Points of a displacement: keys and the window's edges.
std::vector<int> Points(const std::vector<int>& keys, int lo, int hi, int n) {
  std::vector<int> pts;
  if (lo - 1 >= 0) pts.push_back(lo - 1);
  pts.insert(pts.end(), keys.begin(), keys.end());
  if (hi + 1 < n) pts.push_back(hi + 1);
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  return pts;
}

// The bound's ratio at frame f of a quantity with per-frame step `step(x, f)` on edited (e) and
// captured (c) values and displacement `disp(f)` between points (quality_bench's definition).
template <class Step, class Disp>
double Ratio(int f, int n, const std::vector<int>& pts, Step step, Disp disp) {
  double cap = 0.0;
  for (int g = f - 2; g <= f + 2; ++g) {
    if (g >= 0 && g + 1 < n) cap = std::max(cap, step(false, g));
  }
  double ask = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    if (pts[i] <= f && f < pts[i + 1]) {
      for (std::size_t s = i > 0 ? i - 1 : i; s <= i + 1 && s + 1 < pts.size(); ++s) {
        ask = std::max(ask, disp(pts[s], pts[s + 1]) / (pts[s + 1] - pts[s]));
      }
    }
  }
  return step(true, f) / (3.0 * cap + 2.0 * ask + 0.2 * kDegToRad);
}

struct Result {
  double speed = 0, twist = 0;
  int over = 0, warned = 0, unmet = 0, keys = 0;
  std::string where;
};

Result Measure(const Clip& c, const edit::Outcome& o, const std::vector<int>& keys, int lo, int hi,
               const std::vector<int>& sides) {
  Result r;
  const int n = c.clip.num_frames;
  std::vector<skeleton::Pose> e(U(n));
  const std::size_t nc = U(c.clip.num_channels);
  for (int f = 0; f < n; ++f) {
    skeleton::ComputePose(c.figure->skeleton(),
                          std::span<const double>(o.values).subspan(U(f) * nc, nc), &e[U(f)]);
  }
  const std::vector<int> pts = Points(keys, lo, hi, n);
  const std::vector<skeleton::Pose>& cp = *c.poses;
  for (int f = std::max(0, lo - 2); f + 1 < n && f <= hi + 2; ++f) {
    bool over = false;
    for (int side : sides) {
      for (Role role : {Role::kChest, kCollar[side], kShoulder[side], kElbow[side], kWrist[side]}) {
        const int j = c.J(role);
        auto step = [&](bool edited, int g) {
          const std::vector<skeleton::Pose>& p = edited ? e : cp;
          return RotAngle(Local(p, c, j, g).transpose() * Local(p, c, j, g + 1));
        };
        auto disp = [&](int a, int b) {
          const Mat3 da = Local(e, c, j, a) * Local(cp, c, j, a).transpose();
          const Mat3 db = Local(e, c, j, b) * Local(cp, c, j, b).transpose();
          return RotAngle(da.transpose() * db);
        };
        const double x = Ratio(f, n, pts, step, disp);
        if (x > r.speed) {
          r.speed = x;
          std::string corrections;
          for (const report::FrameRecord& fr : o.record.frame_records) {
            if (fr.frame == f || fr.frame == f + 1) {
              for (const std::string& l : fr.limit_corrections) corrections += " " + l;
            }
          }
          r.where = c.name + " frame " + std::to_string(f) + " " +
                    c.figure->skeleton().joint(j).name + " (key " + std::to_string(keys.front()) +
                    ", " + std::to_string(step(true, f) * kRadToDeg).substr(0, 6) +
                    " deg/frame, captured " +
                    std::to_string(step(false, f) * kRadToDeg).substr(0, 5) +
                    ", limits held:" + corrections + ")";
        }
        over = over || x > 1.0;
      }
      auto tstep = [&](bool edited, int g) {
        const std::vector<skeleton::Pose>& p = edited ? e : cp;
        return std::abs(std::remainder(
            ForearmTwist(c, p[U(g + 1)], side) - ForearmTwist(c, p[U(g)], side), 2 * kPi));
      };
      auto tdisp = [&](int a, int b) {
        const double da = ForearmTwist(c, e[U(a)], side) - ForearmTwist(c, cp[U(a)], side);
        const double db = ForearmTwist(c, e[U(b)], side) - ForearmTwist(c, cp[U(b)], side);
        return std::abs(std::remainder(db - da, 2 * kPi));
      };
      r.twist = std::max(r.twist, Ratio(f, n, pts, tstep, tdisp));
    }
    if (over) {
      ++r.over;
      for (const report::FrameRecord& fr : o.record.frame_records) {
        if (fr.frame == f && !fr.warnings.empty()) {
          ++r.warned;
          break;
        }
      }
    }
  }
  r.unmet = static_cast<int>(o.unmet.size());
  r.keys = static_cast<int>(o.record.constraint_records.size());
  return r;
}

constraints::Constraint Key(int index, int frame, constraints::Effector e, const Vec3& target,
                            int k) {
  constraints::Constraint c;
  c.index = c.entry = index;
  c.frame = frame;
  c.effector = e;
  c.target = target;
  c.k = k;
  c.k_given = true;
  return c;
}

constraints::Effector Hand(int side) {
  return side ? constraints::Effector::kRightHand : constraints::Effector::kLeftHand;
}
constraints::Effector Foot(int side) {
  return side ? constraints::Effector::kRightFoot : constraints::Effector::kLeftFoot;
}

edit::Outcome Run(const Clip& c, std::vector<constraints::Constraint> keys) {
  edit::Request r;
  r.clip = &c.clip;
  r.clip_name = c.name;
  r.constraints.source = "pops";
  r.constraints.constraints = std::move(keys);
  r.keep_values = true;
  r.report = edit::ReportFormat::kJson;  // frame records, for the warnings
  return edit::Run(r);
}

std::map<std::string, std::vector<Result>> g_rows;

// The chest's axes at frame f (world): right, up, forward.
void ChestAxes(const Clip& c, int f, Vec3* right, Vec3* up, Vec3* fwd) {
  const Mat3 ch = R((*c.poses)[U(f)], c.J(Role::kChest));
  *right = ch * c.figure->anatomy().chest_right();
  *up = ch * c.figure->anatomy().chest_up();
  *fwd = ch * c.figure->anatomy().chest_forward();
}

void SingleKeyCases(const Clip& c) {
  const int n = c.clip.num_frames;
  const int k = std::max(3, static_cast<int>(std::lround(0.5 * c.fps)));
  if (n < 2 * k + 3) return;
  for (int at = 1; at <= 3; ++at) {
    const int f = k + 1 + (n - 2 * k - 3) * at / 4;
    const skeleton::Pose& p = (*c.poses)[U(f)];
    Vec3 right, up, fwd;
    ChestAxes(c, f, &right, &up, &fwd);
    for (int side = 0; side < 2; ++side) {
      const int other = 1 - side;
      const double arm = c.arm[side];
      const Vec3 behind = P(p, c.J(kShoulder[other])) - 0.25 * arm * fwd + 0.1 * arm * up;
      const Vec3 hip = P(p, c.J(other ? Role::kRightHip : Role::kLeftHip));
      const Vec3 across = hip + 0.25 * arm * fwd;
      const Vec3 raised = P(p, c.J(kWrist[side])) + 0.5 * arm * up + 0.33 * arm * fwd;
      for (const auto& [label, target] : {std::pair<const char*, Vec3>{"behind-shoulder", behind},
                                          {"across-body", across},
                                          {"free-hand", raised}}) {
        const edit::Outcome o = Run(c, {Key(0, f, Hand(side), target, k)});
        g_rows[label].push_back(Measure(c, o, {f}, f - k, f + k, {side}));
      }
    }
    // Five effectors: both hands behind the pelvis, feet and head held.
    const Vec3 pelvis = P(p, c.J(Role::kHips));
    std::vector<constraints::Constraint> five;
    for (int side = 0; side < 2; ++side) {
      const double s = side ? 1.0 : -1.0;
      five.push_back(Key(static_cast<int>(five.size()), f, Hand(side),
                         pelvis - 0.2 * c.arm[side] * fwd + s * 0.08 * c.arm[side] * right, k));
    }
    for (int side = 0; side < 2; ++side) {
      constraints::Constraint h =
          Key(static_cast<int>(five.size()), f, Foot(side), Vec3::Zero(), k);
      h.hold = true;
      five.push_back(h);
    }
    constraints::Constraint head =
        Key(static_cast<int>(five.size()), f, constraints::Effector::kHead, Vec3::Zero(), k);
    head.hold = true;
    five.push_back(head);
    const edit::Outcome o = Run(c, five);
    g_rows["behind-back-5"].push_back(Measure(c, o, {f}, f - k, f + k, {0, 1}));
  }
}

// A key on every frame for a second: the hand on `from`'s wrist path in its chest's frame,
// scaled by the arms, placed in this clip's chest frame.
void DenseTrack(const Clip& c, const Clip& from) {
  const int len = static_cast<int>(std::lround(c.fps));
  const int flen = static_cast<int>(std::lround(from.fps));
  if (c.clip.num_frames < len + 8 || from.clip.num_frames < flen + 2) return;
  const int f0 = (c.clip.num_frames - len) / 2;
  const int g0 = (from.clip.num_frames - flen) / 2;
  for (int side = 0; side < 2; ++side) {
    std::vector<constraints::Constraint> keys;
    std::vector<int> frames;
    for (int i = 0; i <= len; ++i) {
      const int f = f0 + i;
      const int g = g0 + static_cast<int>(std::lround(double(i) * flen / len));
      const skeleton::Pose& q = (*from.poses)[U(g)];
      const Mat3 fc = R(q, from.J(Role::kChest));
      const Vec3 rel =
          fc.transpose() * (P(q, from.J(kWrist[side])) - P(q, from.J(kShoulder[side])));
      const skeleton::Pose& p = (*c.poses)[U(f)];
      const Mat3 cc = R(p, c.J(Role::kChest));
      // The other rig's chest frame may differ: map through the anatomical axes of each.
      const figure::Anatomy& fa = from.figure->anatomy();
      const figure::Anatomy& ca = c.figure->anatomy();
      const Vec3 a(rel.dot(fa.chest_right()), rel.dot(fa.chest_up()), rel.dot(fa.chest_forward()));
      const Vec3 mapped =
          (a.x() * ca.chest_right() + a.y() * ca.chest_up() + a.z() * ca.chest_forward()) *
          (c.arm[side] / from.arm[side]);
      keys.push_back(Key(i, f, Hand(side), P(p, c.J(kShoulder[side])) + cc * mapped, 1));
      frames.push_back(f);
    }
    const edit::Outcome o = Run(c, keys);
    g_rows["dense-track"].push_back(Measure(c, o, frames, f0 - 1, f0 + len + 1, {side}));
  }
}

// What a free end keeps (ik::FreeEnd), judged against the capture: a key at frame f puts the
// hand (foot, head) where the capture has it at f + h, no orientation, k = 0; the angle between
// the edited end's world orientation at f and the captured one at f + h, per mode and horizon.
std::map<std::string, std::vector<double>> g_free;

void FreeEnds(const Clip& c) {
  const int n = c.clip.num_frames;
  for (const double h : {1.0 / 12.0, 0.25, 0.5, 1.0}) {
    const int dh = std::max(1, static_cast<int>(std::lround(h * c.fps)));
    if (n < dh + 4) continue;
    for (int i = 1; i <= 12; ++i) {
      const int f = (n - dh - 2) * i / 13;
      const skeleton::Pose& later = (*c.poses)[U(f + dh)];
      struct End {
        const char* name;
        constraints::Effector effector;
        Role role;
      };
      const End ends[] = {{"hand", constraints::Effector::kRightHand, Role::kRightWrist},
                          {"foot", constraints::Effector::kRightFoot, Role::kRightAnkle},
                          {"head", constraints::Effector::kHead, Role::kHead}};
      for (const End& e : ends) {
        const int j = c.J(e.role);
        constraints::ConstraintSet set;
        set.source = "free";
        set.constraints.push_back(Key(0, f, e.effector, P(later, j), 0));
        for (const ik::FreeEnd mode : {ik::FreeEnd::kParent, ik::FreeEnd::kWorld}) {
          edit::EditOptions o;
          o.free_hand = o.free_foot = o.free_head = mode;
          const edit::EditResult r = edit::Edit(*c.figure, set, o);
          if (!r.all_met) continue;
          skeleton::Pose pose;
          const std::size_t nc = U(c.clip.num_channels);
          skeleton::ComputePose(c.figure->skeleton(),
                                std::span<const double>(r.values).subspan(U(f) * nc, nc), &pose);
          const char* m = mode == ik::FreeEnd::kParent ? "parent" : "world";
          g_free[std::string(e.name) + " " + m + " h=" + std::to_string(h).substr(0, 5)].push_back(
              RotAngle(R(pose, j).transpose() * R(later, j)) * kRadToDeg);
        }
      }
    }
  }
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace
}  // namespace mwarp::pops

int main(int argc, char** argv) {
  using namespace mwarp::pops;
  const bool verbose = argc > 1 && std::string(argv[1]) == "--verbose";
  std::vector<std::unique_ptr<Clip>> clips;
  for (const char* name : kClips) {
    auto c = std::make_unique<Clip>();
    c->name = name;
    c->clip = mwarp::load::ReadClip(std::string(MWARP_SHARED_MOCAP_DIR) + "/" + name + ".bvh");
    c->figure = std::make_unique<mwarp::figure::Figure>(c->clip, mwarp::figure::Spec{});
    const mwarp::figure::BodyMeasures& b = c->figure->measures();
    for (int s = 0; s < 2; ++s) c->arm[s] = b.upper_arm[s] + b.lower_arm[s];
    c->fps = 1.0 / c->clip.frame_time;
    c->poses = &c->figure->CapturedPoses();
    clips.push_back(std::move(c));
  }
  for (std::size_t i = 0; i < clips.size(); ++i) {
    SingleKeyCases(*clips[i]);
    DenseTrack(*clips[i], *clips[(i + 1) % clips.size()]);
    FreeEnds(*clips[i]);
  }
  std::printf(
      "| case | n | speed ratio: worst (p90) | forearm twist ratio: worst (p90) | frames over 1 "
      "(warned) | keys unmet |\n|---|---|---|---|---|---|\n");
  for (const auto& [label, rows] : g_rows) {
    std::vector<double> speed, twist;
    int over = 0, warned = 0, unmet = 0, keys = 0;
    std::string where;
    double worst = 0;
    for (const Result& r : rows) {
      speed.push_back(r.speed);
      twist.push_back(r.twist);
      over += r.over;
      warned += r.warned;
      unmet += r.unmet;
      keys += r.keys;
      if (r.speed > worst) {
        worst = r.speed;
        where = r.where;
      }
    }
    std::printf("| %s | %zu | %.2f (%.2f) | %.2f (%.2f) | %d (%d) | %d of %d |\n", label.c_str(),
                rows.size(), Percentile(speed, 1.0), Percentile(speed, 0.9), Percentile(twist, 1.0),
                Percentile(twist, 0.9), over, warned, unmet, keys);
    if (verbose) std::printf("|   worst at %s | | | | | |\n", where.c_str());
  }
  std::printf(
      "\n| free end, keeps, horizon | n | orientation error vs the capture at f + h, deg: "
      "median (p90) |\n|---|---|---|\n");
  for (const auto& [label, v] : g_free) {
    std::printf("| %s | %zu | %.1f (%.1f) |\n", label.c_str(), v.size(), Percentile(v, 0.5),
                Percentile(v, 0.9));
  }
  return 0;
}
