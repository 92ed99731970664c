#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "terrain/terrain.h"

namespace mwarp::terrain {

namespace {

using figure::Role;

std::size_t U(int i) { return static_cast<std::size_t>(i); }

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

}  // namespace

Plan MakePlan(const figure::Figure& figure, const contacts::Result& found,
              const ground::Terrain& terrain, const Options& options) {
  const bvh::Clip& clip = figure.clip();
  const skeleton::Skeleton& s = figure.skeleton();
  const figure::RoleMap& map = figure.roles();
  const Role ankle_role[2] = {Role::kLeftAnkle, Role::kRightAnkle};
  const Role hip_role[2] = {Role::kLeftHip, Role::kRightHip};
  for (int side = 0; side < 2; ++side) {
    if (map[ankle_role[side]] < 0 || map[hip_role[side]] < 0) {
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
  const figure::BodyMeasures& measures = figure.measures();

  // Captured ankles, hip joints and the feet's points (FootPoints) relative to the ankle.
  std::vector<Vec3> ankle[2], hip[2];
  std::vector<Mat3> ankle_R[2];
  std::vector<std::vector<Vec3>> points[2];
  const std::vector<skeleton::Pose>& poses = figure.CapturedPoses();
  for (int f = 0; f < n; ++f) {
    const skeleton::Pose& pose = poses[U(f)];
    for (int side = 0; side < 2; ++side) {
      const Vec3 a = pose.p_world[U(map[ankle_role[side]])];
      ankle[side].push_back(a);
      ankle_R[side].push_back(pose.world_R_joint[U(map[ankle_role[side]])]);
      hip[side].push_back(pose.p_world[U(map[hip_role[side]])]);
      std::vector<Vec3> r = contacts::FootPoints(s, map[ankle_role[side]], pose);
      for (Vec3& q : r) q -= a;
      points[side].push_back(std::move(r));
    }
  }

  // 1. Contacts.
  std::vector<int> by_side[2];
  for (std::size_t i = 0; i < found.contacts.size(); ++i) {
    const contacts::Contact& c = found.contacts[i];
    if (c.part != contacts::Part::kLeftFoot && c.part != contacts::Part::kRightFoot) continue;
    ContactGoal g;
    g.contact = static_cast<int>(i);
    g.side = c.part == contacts::Part::kLeftFoot ? 0 : 1;
    g.normal = ground::NormalUnder(terrain, plan.axes, c.position);
    g.turn = options.align_feet ? Quat::FromTwoVectors(up, g.normal) : Quat::Identity();
    // The foot stands on the new ground as it stood on the old: the least rise that keeps every
    // point of the (turned) foot at least its captured height above the ground under it.
    g.new_ground = ground::HeightUnder(terrain, plan.axes, c.position);
    const int side = c.part == contacts::Part::kLeftFoot ? 0 : 1;
    g.rise = Rise(terrain, plan.axes, plan.old_ground, c.position, g.turn,
                  points[side][U(c.calm_frame)]);
    g.target = c.position + g.rise * up;
    by_side[g.side].push_back(static_cast<int>(plan.contacts.size()));
    plan.contacts.push_back(g);
  }

  // 2. Feet: displacements d(f) = target - captured.
  bool moved = false;
  for (const ContactGoal& g : plan.contacts) moved = moved || g.rise != 0;
  std::vector<Vec3> d[2];
  std::vector<Quat> turn[2];  // the foot's turn (align_feet), blended like d
  std::vector<int> in_contact[2];
  const int w = std::max(1, static_cast<int>(std::lround(kLiftWindow / clip.frame_time)));
  for (int side = 0; side < 2; ++side) {
    d[side].assign(U(n), Vec3::Zero());
    turn[side].assign(U(n), Quat::Identity());
    in_contact[side].assign(U(n), -1);
    const std::vector<int>& list = by_side[side];
    for (int k : list) {
      const contacts::Contact& c = found.contacts[U(plan.contacts[U(k)].contact)];
      for (int f = c.start; f <= c.end; ++f) {
        // Horizontally at the plant; vertically as captured, raised by this frame's rise.
        const ContactGoal& g = plan.contacts[U(k)];
        const Vec3 to_plant = g.target - ankle[side][U(f)];
        const Vec3 at = ankle[side][U(f)] + to_plant - up.dot(to_plant) * up;
        const double rise =
            Rise(terrain, plan.axes, plan.old_ground, at, g.turn, points[side][U(f)]);
        moved = moved || rise != 0;
        d[side][U(f)] = to_plant - up.dot(to_plant) * up + rise * up;
        turn[side][U(f)] = plan.contacts[U(k)].turn;
        in_contact[side][U(f)] = k;
      }
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      const contacts::Contact& a = found.contacts[U(plan.contacts[U(list[i])].contact)];
      const Vec3 da = d[side][U(a.end)];
      const Quat ta = turn[side][U(a.end)];
      if (i == 0) {
        for (int f = 0; f < a.start; ++f) {
          d[side][U(f)] = d[side][U(a.start)];
          turn[side][U(f)] = turn[side][U(a.start)];
        }
      }
      if (i + 1 == list.size()) {
        for (int f = a.end + 1; f < n; ++f) {
          d[side][U(f)] = da;
          turn[side][U(f)] = ta;
        }
        continue;
      }
      const contacts::Contact& b = found.contacts[U(plan.contacts[U(list[i + 1])].contact)];
      const Vec3 db = d[side][U(b.start)];
      const Quat tb = turn[side][U(b.start)];
      for (int f = a.end + 1; f < b.start; ++f) {
        const double x = Smoothstep(static_cast<double>(f - a.end) / (b.start - a.end));
        d[side][U(f)] = (1 - x) * da + x * db;
        turn[side][U(f)] = ta.slerp(x, tb);
      }
    }
  }

  // 3. Hips: the mean of the feet's vertical displacements, smoothed.
  std::vector<double> o(U(n), 0.0);
  const bool has[2] = {!by_side[0].empty(), !by_side[1].empty()};
  if (moved && (has[0] || has[1])) {
    for (int f = 0; f < n; ++f) {
      double sum = 0;
      int count = 0;
      for (int side = 0; side < 2; ++side) {
        if (!has[side]) continue;
        sum += up.dot(d[side][U(f)]);
        ++count;
      }
      o[U(f)] = sum / count;
    }
    o = Gauss(o, options.hips_sigma / clip.frame_time);
  }
  // Feet without contacts move with the hips.
  for (int side = 0; side < 2; ++side) {
    if (has[side]) continue;
    for (int f = 0; f < n; ++f) d[side][U(f)] = o[U(f)] * up;
  }

  // Clearance lifts of the swing frames.
  for (int side = 0; side < 2; ++side) {
    std::vector<double> shortfall(U(n), 0.0);
    for (int f = 0; f < n; ++f) {
      if (in_contact[side][U(f)] >= 0) continue;
      // Clearance lost to the terrain: the ground's rise under the target beyond the foot's
      // own rise v, less what the blend itself lowers the foot (so a terrain at the old ground
      // asks for nothing).
      // Per point q of the (turned) foot: v is q's own vertical move.
      const Vec3 t = ankle[side][U(f)] + d[side][U(f)];
      const Quat& q = turn[side][U(f)];
      for (const Vec3& r : points[side][U(f)]) {
        const double v = up.dot(d[side][U(f)] + q * r - r);
        const double rise = ground::HeightUnder(terrain, plan.axes, t + q * r) - plan.old_ground;
        shortfall[U(f)] = std::max(shortfall[U(f)], std::max(0.0, rise - v) - std::max(0.0, -v));
      }
    }
    std::vector<double> lift = Spread(shortfall, w);
    for (int f = 0; f < n; ++f) {
      if (in_contact[side][U(f)] >= 0) continue;
      // Tapered to 0 next to a contact (whose frames are exact), never below the shortfall.
      int gap = w;
      for (int g = std::max(0, f - w); g <= std::min(n - 1, f + w); ++g) {
        if (in_contact[side][U(g)] >= 0) gap = std::min(gap, std::abs(g - f));
      }
      const double taper = Smoothstep(static_cast<double>(gap) / w);
      const double l = std::max(shortfall[U(f)], taper * lift[U(f)]);
      if (l > 0) moved = true;
      d[side][U(f)] += l * up;
    }
  }

  // Reach: lower the hips where a leg would stretch beyond the capture and kMaxReachShare.
  if (moved) {
    std::vector<double> deficit(U(n), 0.0);
    for (int f = 0; f < n; ++f) {
      double o_max = std::numeric_limits<double>::infinity();
      for (int side = 0; side < 2; ++side) {
        const double length = measures.upper_leg[side] + measures.lower_leg[side];
        const double reach =
            std::max((ankle[side][U(f)] - hip[side][U(f)]).norm(), kMaxReachShare * length);
        const Vec3 v = ankle[side][U(f)] + d[side][U(f)] - hip[side][U(f)];
        const double z = up.dot(v);
        const double h = (v - z * up).norm();
        o_max = std::min(o_max, h < reach ? z + std::sqrt(reach * reach - h * h) : z);
      }
      deficit[U(f)] = std::max(0.0, o[U(f)] - o_max);
    }
    const int wh =
        std::max(1, static_cast<int>(std::lround(2 * options.hips_sigma / clip.frame_time)));
    const std::vector<double> lower = Spread(deficit, wh);
    for (int f = 0; f < n; ++f) o[U(f)] -= lower[U(f)];
  }
  for (double x : o) moved = moved || x != 0;
  plan.identity = !moved;

  for (int side = 0; side < 2; ++side) {
    plan.feet[side].resize(U(n));
    for (int f = 0; f < n; ++f) {
      FootGoal& g = plan.feet[side][U(f)];
      g.contact = in_contact[side][U(f)];
      g.position = ankle[side][U(f)] + d[side][U(f)];
      if (options.align_feet) {
        g.orientation = (turn[side][U(f)] * Quat(ankle_R[side][U(f)])).normalized();
      }
    }
  }
  plan.root_offset = std::move(o);
  return plan;
}

}  // namespace mwarp::terrain
