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

// Step 1 (terrain.h): a goal per foot contact, in the found contacts' order (`by_side`: the
// indices of each side's goals in plan->contacts). The foot stands on the new ground as it stood
// on the old: the least rise that keeps every point of the (turned) foot at least its captured
// height above the ground under it.
void PlanContacts(const contacts::Result& found, const ground::Terrain& terrain,
                  const Options& options, const Legs& legs, Plan* plan,
                  std::vector<int> (&by_side)[2]) {
  const Vec3 up = found.ground.up;
  for (std::size_t i = 0; i < found.contacts.size(); ++i) {
    const contacts::Contact& c = found.contacts[i];
    if (c.part != contacts::Part::kLeftFoot && c.part != contacts::Part::kRightFoot) continue;
    ContactGoal g;
    g.contact = static_cast<int>(i);
    g.side = c.part == contacts::Part::kLeftFoot ? 0 : 1;
    g.normal = ground::NormalUnder(terrain, plan->axes, c.position);
    g.turn = options.align_feet ? Quat::FromTwoVectors(up, g.normal) : Quat::Identity();
    g.new_ground = ground::HeightUnder(terrain, plan->axes, c.position);
    const int side = c.part == contacts::Part::kLeftFoot ? 0 : 1;
    g.rise = Rise(terrain, plan->axes, plan->old_ground, c.position, g.turn,
                  legs.points[side][U(c.calm_frame)]);
    g.target = c.position + g.rise * up;
    by_side[g.side].push_back(static_cast<int>(plan->contacts.size()));
    plan->contacts.push_back(g);
  }
}

// Step 2 during one side's contacts: horizontally at the plant, vertically as captured, raised by
// the frame's own rise. Returns whether some rise is not 0.
bool PlantFoot(int side, const std::vector<int>& list, const contacts::Result& found,
               const ground::Terrain& terrain, const Plan& plan, const Legs& legs, Feet* feet) {
  const Vec3 up = found.ground.up;
  bool moved = false;
  for (int k : list) {
    const contacts::Contact& c = found.contacts[U(plan.contacts[U(k)].contact)];
    for (int f = c.start; f <= c.end; ++f) {
      const ContactGoal& g = plan.contacts[U(k)];
      const Vec3 to_plant = g.target - legs.ankle[side][U(f)];
      const Vec3 at = legs.ankle[side][U(f)] + to_plant - up.dot(to_plant) * up;
      const double rise =
          Rise(terrain, plan.axes, plan.old_ground, at, g.turn, legs.points[side][U(f)]);
      moved = moved || rise != 0;
      feet->d[side][U(f)] = to_plant - up.dot(to_plant) * up + rise * up;
      feet->turn[side][U(f)] = plan.contacts[U(k)].turn;
      feet->in_contact[side][U(f)] = k;
    }
  }
  return moved;
}

// Step 2 between one side's contacts: the displacement and turn held before the first contact
// and after the last, and blended by a smoothstep from one contact's end to the next's start.
void BlendBetweenContacts(int side, const std::vector<int>& list, const contacts::Result& found,
                          const Plan& plan, int n, Feet* feet) {
  std::vector<Vec3>& d = feet->d[side];
  std::vector<Quat>& turn = feet->turn[side];
  for (std::size_t i = 0; i < list.size(); ++i) {
    const contacts::Contact& a = found.contacts[U(plan.contacts[U(list[i])].contact)];
    const Vec3 da = d[U(a.end)];
    const Quat ta = turn[U(a.end)];
    if (i == 0) {
      for (int f = 0; f < a.start; ++f) {
        d[U(f)] = d[U(a.start)];
        turn[U(f)] = turn[U(a.start)];
      }
    }
    if (i + 1 == list.size()) {
      for (int f = a.end + 1; f < n; ++f) {
        d[U(f)] = da;
        turn[U(f)] = ta;
      }
      continue;
    }
    const contacts::Contact& b = found.contacts[U(plan.contacts[U(list[i + 1])].contact)];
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
// terrain takes from the blended foot, spread smoothly and tapered to 0 next to a contact (whose
// frames are exact), never below the shortfall. Returns whether some lift is not 0.
bool LiftSwingFoot(int side, const ground::Terrain& terrain, const Plan& plan, const Legs& legs,
                   const Vec3& up, int n, int w, Feet* feet) {
  const std::vector<int>& in_contact = feet->in_contact[side];
  std::vector<Vec3>& d = feet->d[side];
  std::vector<double> shortfall(U(n), 0.0);
  for (int f = 0; f < n; ++f) {
    if (in_contact[U(f)] >= 0) continue;
    // Clearance lost to the terrain: the ground's rise under the target beyond the foot's own
    // rise v, less what the blend itself lowers the foot (so a terrain at the old ground asks for
    // nothing). Per point q of the (turned) foot: v is q's own vertical move.
    const Vec3 t = legs.ankle[side][U(f)] + d[U(f)];
    const Quat& q = feet->turn[side][U(f)];
    for (const Vec3& r : legs.points[side][U(f)]) {
      const double v = up.dot(d[U(f)] + q * r - r);
      const double rise = ground::HeightUnder(terrain, plan.axes, t + q * r) - plan.old_ground;
      shortfall[U(f)] = std::max(shortfall[U(f)], std::max(0.0, rise - v) - std::max(0.0, -v));
    }
  }
  std::vector<double> lift = Spread(shortfall, w);
  bool moved = false;
  for (int f = 0; f < n; ++f) {
    if (in_contact[U(f)] >= 0) continue;
    int gap = w;
    for (int g = std::max(0, f - w); g <= std::min(n - 1, f + w); ++g) {
      if (in_contact[U(g)] >= 0) gap = std::min(gap, std::abs(g - f));
    }
    const double taper = Smoothstep(static_cast<double>(gap) / w);
    const double l = std::max(shortfall[U(f)], taper * lift[U(f)]);
    if (l > 0) moved = true;
    d[U(f)] += l * up;
  }
  return moved;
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

  // 1. Contacts.
  std::vector<int> by_side[2];
  PlanContacts(found, terrain, options, legs, &plan, by_side);

  // 2. Feet: displacements d(f) = target - captured, planted during contacts, blended between.
  bool moved = false;
  for (const ContactGoal& g : plan.contacts) moved = moved || g.rise != 0;
  Feet feet;
  const int w = std::max(1, static_cast<int>(std::lround(kLiftWindow / clip.frame_time)));
  for (int side = 0; side < 2; ++side) {
    feet.d[side].assign(U(n), Vec3::Zero());
    feet.turn[side].assign(U(n), Quat::Identity());
    feet.in_contact[side].assign(U(n), -1);
    if (PlantFoot(side, by_side[side], found, terrain, plan, legs, &feet)) moved = true;
    BlendBetweenContacts(side, by_side[side], found, plan, n, &feet);
  }

  // 3. Hips: the mean of the feet's vertical displacements, smoothed.
  const bool has[2] = {!by_side[0].empty(), !by_side[1].empty()};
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
    LowerHipsForReach(figure.measures(), legs, feet, up, n, wh, &o);
  }
  for (double x : o) moved = moved || x != 0;
  plan.identity = !moved;

  for (int side = 0; side < 2; ++side) {
    plan.feet[side].resize(U(n));
    for (int f = 0; f < n; ++f) {
      FootGoal& g = plan.feet[side][U(f)];
      g.contact = feet.in_contact[side][U(f)];
      g.position = legs.ankle[side][U(f)] + feet.d[side][U(f)];
      if (options.align_feet) {
        g.orientation = (feet.turn[side][U(f)] * Quat(legs.ankle_R[side][U(f)])).normalized();
      }
    }
  }
  plan.root_offset = std::move(o);
  return plan;
}

}  // namespace mwarp::terrain
