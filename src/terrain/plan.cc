#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "terrain/terrain.h"

namespace mwarp::terrain {

namespace {

using figure::Role;

// Gaussian smoothing with standard deviation `sigma` frames (kernel to 3 sigma, weights
// renormalised where the kernel leaves the clip). sigma <= 0: a copy.
std::vector<double> Gauss(const std::vector<double>& v, double sigma) {
  if (!(sigma > 0)) return v;
  const int n = static_cast<int>(v.size());
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> w(U(r + 1));
  for (int k = 0; k <= r; ++k) w[U(k)] = std::exp(-0.5 * k * k / (sigma * sigma));
  std::vector<double> out(v.size());
  for (int i = 0; i < n; ++i) {
    double sum = 0, weight = 0;
    for (int j = std::max(0, i - r); j <= std::min(n - 1, i + r); ++j) {
      sum += w[U(std::abs(j - i))] * v[U(j)];
      weight += w[U(std::abs(j - i))];
    }
    out[U(i)] = sum / weight;
  }
  return out;
}

// Running maximum over [i - w, i + w].
std::vector<double> Dilate(const std::vector<double>& v, int w) {
  const int n = static_cast<int>(v.size());
  std::vector<double> out(v.size());
  for (int i = 0; i < n; ++i) {
    double m = v[U(i)];
    for (int j = std::max(0, i - w); j <= std::min(n - 1, i + w); ++j) m = std::max(m, v[U(j)]);
    out[U(i)] = m;
  }
  return out;
}

// A non-negative shortfall spread smoothly and never below itself: max(s, Gauss(Dilate(s, w),
// w / 2)); exactly 0 where s is 0 far (beyond ~2.5 w) from any shortfall.
std::vector<double> Spread(const std::vector<double>& s, int w) {
  std::vector<double> out = Gauss(Dilate(s, w), 0.5 * w);
  for (std::size_t i = 0; i < s.size(); ++i) {
    // Gaussian tails of an all-zero stretch are exactly 0; keep them so (no 1e-300 noise).
    out[i] = std::max(s[i], out[i] < 1e-300 ? 0.0 : out[i]);
  }
  return out;
}

double Smoothstep(double x) { return x * x * (3 - 2 * x); }

// |v| across `up` (unit).
double HorizontalNorm(const Vec3& v, const Vec3& up) { return (v - up.dot(v) * up).norm(); }

// The least rise of a foot whose ankle stands (horizontally) at `ankle`, turned by `turn`, with
// its points at `r` from the ankle (captured), such that every point is at least its captured
// height above the old ground above the new ground under it; the ankle's own requirement
// (r = 0) included.
double Rise(const ground::Terrain& terrain, const ground::Axes& axes, double old_ground,
            const Vec3& ankle, const Quat& turn, const std::vector<Vec3>& r) {
  double rise = ground::HeightUnder(terrain, axes, ankle) - old_ground;
  for (const Vec3& q : r) {
    const Vec3 turned = turn * q;
    rise = std::max(rise, ground::HeightUnder(terrain, axes, ankle + turned) - old_ground +
                              axes.up.dot(q) - axes.up.dot(turned));
  }
  return rise;
}

constexpr Role kAnkleRole[2] = {Role::kLeftAnkle, Role::kRightAnkle};
constexpr Role kHipRole[2] = {Role::kLeftHip, Role::kRightHip};
constexpr contacts::Part kFootPart[2] = {contacts::Part::kLeftFoot, contacts::Part::kRightFoot};
constexpr contacts::Part kToePart[2] = {contacts::Part::kLeftToe, contacts::Part::kRightToe};

// The captured legs per side (0 left, 1 right) and frame: ankle and hip joint positions, the
// ankle's orientation, and the foot's points (contacts::FootPoints) relative to the ankle.
struct Legs {
  std::vector<Vec3> ankle[2], hip[2];
  std::vector<Mat3> ankle_R[2];
  std::vector<std::vector<Vec3>> points[2];
};

// The feet's planned moves per side and frame: the displacement d(f) = target - captured, the
// foot's turn (align_feet; blended like d) and the contact goal the frame belongs to (-1: swing).
struct Feet {
  std::vector<Vec3> d[2];
  std::vector<Quat> turn[2];
  std::vector<int> in_contact[2];
  std::vector<bool> planted[2];  // the stances' frames (step 1), with or without a contact
};

Legs CaptureLegs(const figure::Figure& figure) {
  const skeleton::Skeleton& s = figure.skeleton();
  const figure::RoleMap& map = figure.roles();
  Legs legs;
  const std::vector<skeleton::Pose>& poses = figure.CapturedPoses();
  for (int f = 0; f < figure.clip().num_frames; ++f) {
    const skeleton::Pose& pose = poses[U(f)];
    for (int side = 0; side < 2; ++side) {
      const Vec3 a = pose.p_world[U(map[kAnkleRole[side]])];
      legs.ankle[side].push_back(a);
      legs.ankle_R[side].push_back(pose.world_R_joint[U(map[kAnkleRole[side]])]);
      legs.hip[side].push_back(pose.p_world[U(map[kHipRole[side]])]);
      std::vector<Vec3> r = contacts::FootPoints(s, map[kAnkleRole[side]], pose);
      for (Vec3& q : r) q -= a;
      legs.points[side].push_back(std::move(r));
    }
  }
  return legs;
}

// Step 1's stances of one side (terrain.h).
struct Stance {
  int start = 0, end = 0;   // frames, inclusive
  std::vector<int> anchor;  // per frame from start: the anchor's index in Legs::points (0 ankle)
  int reference = 0;        // the frame the plant is taken at
};

// The side's stances, and per frame the found contact (index into found.contacts) that holds
// it: the foot's where it has one, else the toe's, else -1 (a joined gap, an extension).
std::vector<Stance> FindStances(int side, const contacts::Result& found, const Legs& legs,
                                const Vec3& up, int n, double frame_time,
                                std::vector<int>* holder) {
  std::vector<int> foot(U(n), -1), toe(U(n), -1);
  for (std::size_t i = 0; i < found.contacts.size(); ++i) {
    const contacts::Contact& c = found.contacts[i];
    std::vector<int>* mask = c.part == kFootPart[side]  ? &foot
                             : c.part == kToePart[side] ? &toe
                                                        : nullptr;
    if (!mask) continue;
    for (int f = c.start; f <= c.end; ++f) (*mask)[U(f)] = static_cast<int>(i);
  }
  holder->assign(U(n), -1);
  for (int f = 0; f < n; ++f) (*holder)[U(f)] = foot[U(f)] >= 0 ? foot[U(f)] : toe[U(f)];
  // The sole: the foot's lowest point per frame, its index and its speed (the detector's
  // central difference over kSpeedWindow).
  const std::vector<std::vector<Vec3>>& points = legs.points[side];
  std::vector<int> lowest(U(n), 0);
  std::vector<double> sole(U(n)), speed(U(n));
  for (int f = 0; f < n; ++f) {
    for (std::size_t i = 0; i < points[U(f)].size(); ++i) {
      if (up.dot(points[U(f)][i]) < up.dot(points[U(f)][U(lowest[U(f)])])) {
        lowest[U(f)] = static_cast<int>(i);
      }
    }
    sole[U(f)] = up.dot(legs.ankle[side][U(f)] + points[U(f)][U(lowest[U(f)])]);
  }
  const int w = std::max(1, static_cast<int>(std::lround(contacts::kSpeedWindow / frame_time)));
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - w), b = std::min(n - 1, f + w);
    const std::size_t i = U(lowest[U(f)]);
    const Vec3 qa = legs.ankle[side][U(a)] + points[U(a)][i];
    const Vec3 qb = legs.ankle[side][U(b)] + points[U(b)][i];
    speed[U(f)] = b > a ? (qb - qa).norm() / ((b - a) * frame_time) : 0.0;
  }
  // Runs of held frames, joined across short gaps where the foot stays down (its sole within the
  // height threshold of the run's own sole level) and travels less than kJoinTravelShare of the
  // figure's height (a split stance, not a step).
  const int join = static_cast<int>(std::floor(kJoinSeconds / frame_time + 1e-9));
  std::vector<Stance> stances;
  std::vector<double> level;  // per stance: its lowest sole over its held frames
  for (int f = 0; f < n; ++f) {
    if ((*holder)[U(f)] < 0) continue;
    if (!stances.empty() && f - stances.back().end - 1 <= join) {
      const int e = stances.back().end;
      bool joined = HorizontalNorm(legs.ankle[side][U(f)] - legs.ankle[side][U(e)], up) <=
                    kJoinTravelShare * found.figure_height;
      for (int g = e + 1; g < f && joined; ++g) {
        joined = sole[U(g)] - level.back() <= found.height_threshold;
      }
      if (joined || f == e + 1) {
        stances.back().end = f;
        level.back() = std::min(level.back(), sole[U(f)]);
        continue;
      }
    }
    Stance s;
    s.start = s.end = f;
    stances.push_back(s);
    level.push_back(sole[U(f)]);
  }
  // Each stance extended over the neighbouring frames where the foot is still down and slow (the
  // detector's thresholds, against the stance's own sole level): a toe rolling before toe-off on
  // a rig whose toe is an End Site.
  for (std::size_t k = 0; k < stances.size(); ++k) {
    Stance& s = stances[k];
    auto still = [&](int f) {
      return sole[U(f)] - level[k] <= found.height_threshold &&
             speed[U(f)] <= found.speed_threshold;
    };
    const int lo = k == 0 ? 0 : stances[k - 1].end + 1;
    const int hi = k + 1 == stances.size() ? n - 1 : stances[k + 1].start - 1;
    while (s.start > lo && still(s.start - 1)) --s.start;
    while (s.end < hi && still(s.end + 1)) ++s.end;
  }
  // Stances the clip's start or end cuts, which the detector may miss (a heel already rising, on a
  // rig without toes): before the first stance and after the last, each run of at least
  // min_duration of still frames (against that stance's level) is a stance of its own.
  if (!stances.empty()) {
    const int shortest =
        std::max(1, static_cast<int>(std::ceil(found.options.min_duration / frame_time - 1e-9)));
    std::vector<Stance> cut;
    auto runs = [&](int lo, int hi, double at) {
      int begin = -1;
      for (int f = lo; f <= hi + 1; ++f) {
        const bool still = f <= hi && sole[U(f)] - at <= found.height_threshold &&
                           speed[U(f)] <= found.speed_threshold;
        if (still && begin < 0) begin = f;
        if (!still && begin >= 0) {
          if (f - begin >= shortest) {
            Stance r;
            r.start = begin;
            r.end = f - 1;
            cut.push_back(r);
          }
          begin = -1;
        }
      }
    };
    runs(0, stances.front().start - 2, level.front());
    runs(stances.back().end + 2, n - 1, level.back());
    stances.insert(stances.end(), cut.begin(), cut.end());
    std::sort(stances.begin(), stances.end(),
              [](const Stance& a, const Stance& b) { return a.start < b.start; });
  }
  for (Stance& s : stances) {
    // Anchors: the foot's lowest point (the sole: the heel or ankle while the foot is flat, the
    // toes once the heel lifts, whichever contact the detector gives the frame).
    s.anchor.assign(U(s.end - s.start + 1), 0);
    for (int f = s.start; f <= s.end; ++f) s.anchor[U(f - s.start)] = lowest[U(f)];
    // The reference: the calm frame of the stance's longest foot contact, else of its longest
    // toe contact (the earliest of equals).
    int best = -1, best_length = -1;
    for (int pass = 0; pass < 2 && best < 0; ++pass) {
      for (std::size_t i = 0; i < found.contacts.size(); ++i) {
        const contacts::Contact& c = found.contacts[i];
        if (c.part != (pass == 0 ? kFootPart[side] : kToePart[side])) continue;
        if (c.start < s.start || c.end > s.end) continue;
        if (c.end - c.start > best_length) {
          best = static_cast<int>(i);
          best_length = c.end - c.start;
        }
      }
    }
    // A stance without contacts (cut by the clip's start or end): its slowest frame.
    if (best < 0) {
      s.reference = s.start;
      for (int f = s.start; f <= s.end; ++f) {
        if (speed[U(f)] < speed[U(s.reference)]) s.reference = f;
      }
    } else {
      s.reference = found.contacts[U(best)].calm_frame;
    }
  }
  return stances;
}

// The planned world position of a foot point at frame f: captured ankle c, displacement d, the
// point `q` (captured, world) turned about the ankle by `turn`.
Vec3 Planned(const Vec3& c, const Vec3& d, const Quat& turn, const Vec3& q) {
  return c + d + turn * (q - c);
}

// Steps 1-2 during one side's stances: one plant per stance. At the reference frame the anchor
// (ankle or toe) stands horizontally where it was captured; each frame keeps its anchor's
// horizontal position, and where the anchor changes the new one stays where the plan put it on
// the frame before (so the plant never jumps). Vertically every frame rises by the least rise
// that keeps the (turned) foot at its captured height above the new ground (Rise). Adds the
// stances' contact goals to plan->contacts (foot contacts, and toe contacts that hold some
// frame); returns whether some rise is not 0.
bool PlantStances(int side, const std::vector<Stance>& stances, const std::vector<int>& holder,
                  const contacts::Result& found, const ground::Terrain& terrain,
                  const Options& options, const Legs& legs, Plan* plan, Feet* feet) {
  const Vec3 up = found.ground.up;
  auto horizontal = [&](const Vec3& v) { return Vec3(v - up.dot(v) * up); };
  auto point = [&](int anchor, int f) {
    return Vec3(legs.ankle[side][U(f)] + legs.points[side][U(f)][U(anchor)]);
  };
  bool moved = false;
  std::vector<Vec3>& d = feet->d[side];
  for (const Stance& s : stances) {
    const int ref = s.reference;
    const int ref_anchor = s.anchor[U(ref - s.start)];
    const Vec3 plant = point(ref_anchor, ref);
    const Vec3 normal = ground::NormalUnder(terrain, plan->axes, plant);
    const Quat turn = options.align_feet ? Quat::FromTwoVectors(up, normal) : Quat::Identity();
    // The displacement of frame f whose foot point `anchor` must stand horizontally at `target`.
    auto place = [&](int f, int anchor, const Vec3& target) {
      const Vec3& c = legs.ankle[side][U(f)];
      const Vec3 dh = horizontal(target - Planned(c, Vec3::Zero(), turn, point(anchor, f)));
      const double rise =
          Rise(terrain, plan->axes, plan->old_ground, c + dh, turn, legs.points[side][U(f)]);
      moved = moved || rise != 0;
      d[U(f)] = dh + rise * up;
      feet->turn[side][U(f)] = turn;
    };
    auto anchor = [&](int f) { return s.anchor[U(f - s.start)]; };
    auto planned = [&](int a, int f) {
      return horizontal(Planned(legs.ankle[side][U(f)], d[U(f)], turn, point(a, f)));
    };
    place(ref, anchor(ref), plant);
    // Forward: where the anchor changes from A (frame f - 1) to B (frame f), B stays where the
    // plan put it on frame f - 1.
    Vec3 target = horizontal(plant);
    for (int f = ref + 1; f <= s.end; ++f) {
      if (anchor(f) != anchor(f - 1)) target = planned(anchor(f), f - 1);
      place(f, anchor(f), target);
    }
    // Backward, the same pairs: frame f (anchor A) is placed by frame f + 1's anchor B, held where
    // it stands on f + 1; A is held from there on.
    target = horizontal(plant);
    for (int f = ref - 1; f >= s.start; --f) {
      if (anchor(f) != anchor(f + 1)) {
        place(f, anchor(f + 1), target);
        target = planned(anchor(f), f);
      } else {
        place(f, anchor(f), target);
      }
    }
    // The stance's goals: its foot contacts and the toe contacts that hold some frame (each
    // frame's holder; a joined gap keeps the frame before's). in_contact holds found-contact
    // indices here; MakePlan turns them into goal indices.
    int last = -1;  // the stance's first holder, for the frames an extension adds before it
    for (int f = s.start; f <= s.end && last < 0; ++f) last = holder[U(f)];
    for (int f = s.start; f <= s.end; ++f) {
      const int i = holder[U(f)];
      if (i >= 0) {
        bool known = false;
        for (const ContactGoal& g : plan->contacts) known = known || g.contact == i;
        if (!known) {
          const contacts::Contact& c = found.contacts[U(i)];
          const int cf = c.calm_frame;
          ContactGoal g;
          g.contact = i;
          g.side = side;
          g.normal = normal;
          g.turn = turn;
          g.target = Planned(legs.ankle[side][U(cf)], d[U(cf)], turn, c.position);
          g.new_ground = ground::HeightUnder(terrain, plan->axes, g.target);
          g.rise = up.dot(d[U(cf)]);
          plan->contacts.push_back(g);
        }
      }
      if (i >= 0) last = i;
      feet->in_contact[side][U(f)] = last;
      feet->planted[side][U(f)] = true;
    }
  }
  return moved;
}

// Step 2 between one side's stances: before the first stance and after the last, the
// horizontal displacement and the turn held and the foot riding the new ground (each frame's
// Rise, so it keeps its captured height above the ground under it, as in a stance); between two
// stances, blended by a smoothstep from one stance's end to the next's start.
void BlendBetweenStances(int side, const std::vector<Stance>& stances, int n,
                         const ground::Terrain& terrain, const Plan& plan, const Legs& legs,
                         Feet* feet) {
  std::vector<Vec3>& d = feet->d[side];
  std::vector<Quat>& turn = feet->turn[side];
  const Vec3& up = plan.axes.up;
  auto ride = [&](int f, const Vec3& edge, const Quat& t) {
    const Vec3 dh = edge - up.dot(edge) * up;
    const double rise = Rise(terrain, plan.axes, plan.old_ground, legs.ankle[side][U(f)] + dh, t,
                             legs.points[side][U(f)]);
    d[U(f)] = dh + rise * up;
    turn[U(f)] = t;
  };
  for (std::size_t i = 0; i < stances.size(); ++i) {
    const Stance& a = stances[i];
    const Vec3 da = d[U(a.end)];
    const Quat ta = turn[U(a.end)];
    if (i == 0) {
      const Vec3 ds = d[U(a.start)];
      const Quat ts = turn[U(a.start)];
      for (int f = 0; f < a.start; ++f) ride(f, ds, ts);
    }
    if (i + 1 == stances.size()) {
      for (int f = a.end + 1; f < n; ++f) ride(f, da, ta);
      continue;
    }
    const Stance& b = stances[i + 1];
    const Vec3 db = d[U(b.start)];
    const Quat tb = turn[U(b.start)];
    for (int f = a.end + 1; f < b.start; ++f) {
      const double x = Smoothstep(static_cast<double>(f - a.end) / (b.start - a.end));
      d[U(f)] = (1 - x) * da + x * db;
      turn[U(f)] = ta.slerp(x, tb);
    }
  }
}

// Step 3 (terrain.h): the hips' height o(f), the mean of the vertical displacements of the feet
// with contacts (`has`), smoothed by a Gaussian of `sigma` frames; 0 when nothing moved.
std::vector<double> HipsHeight(bool moved, const bool (&has)[2], const Feet& feet, const Vec3& up,
                               int n, double sigma) {
  std::vector<double> o(U(n), 0.0);
  if (moved && (has[0] || has[1])) {
    for (int f = 0; f < n; ++f) {
      double sum = 0;
      int count = 0;
      for (int side = 0; side < 2; ++side) {
        if (!has[side]) continue;
        sum += up.dot(feet.d[side][U(f)]);
        ++count;
      }
      o[U(f)] = sum / count;
    }
    o = Gauss(o, sigma);
  }
  return o;
}

// Step 2's clearance lifts of one side's swing frames (over `w` frames): the clearance the
// terrain takes from the blended foot, spread smoothly and tapered to 0 next to a stance (whose
// frames are exact), never below the shortfall. Returns whether some lift is not 0.
bool LiftSwingFoot(int side, const ground::Terrain& terrain, const Plan& plan, const Legs& legs,
                   const Vec3& up, int n, int w, Feet* feet) {
  const std::vector<bool>& planted = feet->planted[side];
  std::vector<Vec3>& d = feet->d[side];
  std::vector<double> shortfall(U(n), 0.0);
  for (int f = 0; f < n; ++f) {
    if (planted[U(f)]) continue;
    // Clearance lost to the terrain: the ground's rise under the target beyond the foot's own
    // rise v (a terrain at the old ground, where nothing moves, asks for nothing). Per point q of
    // the (turned) foot: v is q's own vertical move.
    // The foot turned as planned and as captured: where a limit holds the ankle the solved
    // orientation lies between the two.
    const Vec3 t = legs.ankle[side][U(f)] + d[U(f)];
    for (const Quat& q : {feet->turn[side][U(f)], Quat::Identity()}) {
      for (const Vec3& r : legs.points[side][U(f)]) {
        const double v = up.dot(d[U(f)] + q * r - r);
        const double rise = ground::HeightUnder(terrain, plan.axes, t + q * r) - plan.old_ground;
        shortfall[U(f)] = std::max(shortfall[U(f)], rise - v);
      }
    }
  }
  std::vector<double> lift = Spread(shortfall, w);
  bool moved = false;
  for (int f = 0; f < n; ++f) {
    if (planted[U(f)]) continue;
    int gap = w;
    for (int g = std::max(0, f - w); g <= std::min(n - 1, f + w); ++g) {
      if (planted[U(g)]) gap = std::min(gap, std::abs(g - f));
    }
    const double taper = Smoothstep(static_cast<double>(gap) / w);
    const double l = std::max(shortfall[U(f)], taper * lift[U(f)]);
    if (l > 0) moved = true;
    d[U(f)] += l * up;
  }
  return moved;
}

// Step 3's fold: raises the hips' height `o` where a leg the capture holds open (its hip -> ankle
// distance at least kMinReachShare of its length) would fold below that, the raise spread
// smoothly over `w` frames.
void RaiseHipsForFold(const figure::BodyMeasures& measures, const Legs& legs, const Feet& feet,
                      const Vec3& up, int n, int w, std::vector<double>* o) {
  std::vector<double> deficit(U(n), 0.0);
  for (int f = 0; f < n; ++f) {
    double o_min = -std::numeric_limits<double>::infinity();
    for (int side = 0; side < 2; ++side) {
      const double length = measures.upper_leg[side] + measures.lower_leg[side];
      // Only a leg the capture holds open (a kneel folds as captured).
      const double fold = kMinReachShare * length;
      if ((legs.ankle[side][U(f)] - legs.hip[side][U(f)]).norm() < fold) continue;
      const Vec3 v = legs.ankle[side][U(f)] + feet.d[side][U(f)] - legs.hip[side][U(f)];
      const double z = up.dot(v);
      const double h = (v - z * up).norm();
      // |v - o up| >= fold with the ankle below the hip: o >= z + sqrt(fold^2 - h^2).
      if (h < fold) o_min = std::max(o_min, z + std::sqrt(fold * fold - h * h));
    }
    deficit[U(f)] = std::max(0.0, o_min - (*o)[U(f)]);
  }
  const std::vector<double> raise = Spread(deficit, w);
  for (int f = 0; f < n; ++f) (*o)[U(f)] += raise[U(f)];
}

// Step 3's reach: lowers the hips' height `o` where a leg would stretch beyond the capture and
// kMaxReachShare, the lowering spread smoothly over `wh` frames.
void LowerHipsForReach(const figure::BodyMeasures& measures, const Legs& legs, const Feet& feet,
                       const Vec3& up, int n, int wh, std::vector<double>* o) {
  std::vector<double> deficit(U(n), 0.0);
  for (int f = 0; f < n; ++f) {
    double o_max = std::numeric_limits<double>::infinity();
    for (int side = 0; side < 2; ++side) {
      const double length = measures.upper_leg[side] + measures.lower_leg[side];
      const double reach =
          std::max((legs.ankle[side][U(f)] - legs.hip[side][U(f)]).norm(), kMaxReachShare * length);
      const Vec3 v = legs.ankle[side][U(f)] + feet.d[side][U(f)] - legs.hip[side][U(f)];
      const double z = up.dot(v);
      const double h = (v - z * up).norm();
      o_max = std::min(o_max, h < reach ? z + std::sqrt(reach * reach - h * h) : z);
    }
    deficit[U(f)] = std::max(0.0, (*o)[U(f)] - o_max);
  }
  const std::vector<double> lower = Spread(deficit, wh);
  for (int f = 0; f < n; ++f) (*o)[U(f)] -= lower[U(f)];
}

}  // namespace

Plan MakePlan(const figure::Figure& figure, const contacts::Result& found,
              const ground::Terrain& terrain, const Options& options) {
  const bvh::Clip& clip = figure.clip();
  const figure::RoleMap& map = figure.roles();
  for (int side = 0; side < 2; ++side) {
    if (map[kAnkleRole[side]] < 0 || map[kHipRole[side]] < 0) {
      throw InputError(clip.source, 0, 0,
                       "terrain: the legs are not mapped (roles left_hip, right_hip, left_ankle, "
                       "right_ankle; map them with --roles FILE)");
    }
  }
  const int n = clip.num_frames;
  Plan plan;
  plan.axes = ground::AxesFor(found.ground.up);
  plan.old_ground = found.ground.height;
  const Vec3 up = found.ground.up;
  const Legs legs = CaptureLegs(figure);

  // 1-2. Stances planted, swings blended between them.
  bool moved = false;
  Feet feet;
  bool has[2] = {false, false};
  const int w = std::max(1, static_cast<int>(std::lround(kLiftWindow / clip.frame_time)));
  for (int side = 0; side < 2; ++side) {
    feet.d[side].assign(U(n), Vec3::Zero());
    feet.turn[side].assign(U(n), Quat::Identity());
    feet.in_contact[side].assign(U(n), -1);
    feet.planted[side].assign(U(n), false);
    std::vector<int> holder;
    const std::vector<Stance> stances =
        FindStances(side, found, legs, up, n, clip.frame_time, &holder);
    has[side] = !stances.empty();
    if (PlantStances(side, stances, holder, found, terrain, options, legs, &plan, &feet)) {
      moved = true;
    }
    BlendBetweenStances(side, stances, n, terrain, plan, legs, &feet);
  }
  // The goals in the found contacts' order; frames name their goal.
  std::sort(plan.contacts.begin(), plan.contacts.end(),
            [](const ContactGoal& a, const ContactGoal& b) { return a.contact < b.contact; });
  std::vector<int> goal_of(found.contacts.size(), -1);
  for (std::size_t k = 0; k < plan.contacts.size(); ++k) {
    goal_of[U(plan.contacts[k].contact)] = static_cast<int>(k);
  }
  for (int side = 0; side < 2; ++side) {
    for (int& k : feet.in_contact[side]) k = k < 0 ? -1 : goal_of[U(k)];
  }

  // 3. Hips: the mean of the feet's vertical displacements, smoothed.
  std::vector<double> o = HipsHeight(moved, has, feet, up, n, options.hips_sigma / clip.frame_time);
  // Feet without contacts move with the hips.
  for (int side = 0; side < 2; ++side) {
    if (has[side]) continue;
    for (int f = 0; f < n; ++f) feet.d[side][U(f)] = o[U(f)] * up;
  }
  for (int side = 0; side < 2; ++side) {
    if (LiftSwingFoot(side, terrain, plan, legs, up, n, w, &feet)) moved = true;
  }
  if (moved) {
    const int wh =
        std::max(1, static_cast<int>(std::lround(2 * options.hips_sigma / clip.frame_time)));
    RaiseHipsForFold(figure.measures(), legs, feet, up, n, w, &o);
    LowerHipsForReach(figure.measures(), legs, feet, up, n, wh, &o);
  }
  for (double x : o) moved = moved || x != 0;
  plan.identity = !moved;

  for (int side = 0; side < 2; ++side) {
    plan.feet[side].resize(U(n));
    for (int f = 0; f < n; ++f) {
      FootGoal& g = plan.feet[side][U(f)];
      g.contact = feet.in_contact[side][U(f)];
      g.planted = feet.planted[side][U(f)];
      g.position = legs.ankle[side][U(f)] + feet.d[side][U(f)];
      if (options.align_feet) {
        g.orientation = (feet.turn[side][U(f)] * Quat(legs.ankle_R[side][U(f)])).normalized();
      }
    }
  }
  plan.root_offset = std::move(o);
  return plan;
}

void LiftSwings(const std::vector<double> (&lost)[2], double frame_time, Plan* plan) {
  const int w = std::max(1, static_cast<int>(std::lround(kLiftWindow / frame_time)));
  const Vec3& up = plan->axes.up;
  for (int side = 0; side < 2; ++side) {
    std::vector<FootGoal>& feet = plan->feet[side];
    const int n = static_cast<int>(feet.size());
    const std::vector<double> lift = Spread(lost[side], w);
    for (int f = 0; f < n; ++f) {
      if (feet[U(f)].planted) continue;
      int gap = w;
      for (int g = std::max(0, f - w); g <= std::min(n - 1, f + w); ++g) {
        if (feet[U(g)].planted) gap = std::min(gap, std::abs(g - f));
      }
      const double taper = Smoothstep(static_cast<double>(gap) / w);
      feet[U(f)].position += std::max(lost[side][U(f)], taper * lift[U(f)]) * up;
    }
  }
}

}  // namespace mwarp::terrain
