#include "contacts/contacts.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/text.h"

namespace mwarp::contacts {

namespace {

using figure::Role;

constexpr std::string_view kPartNames[kNumParts] = {"left_foot", "right_foot", "left_toe",
                                                    "right_toe"};

// The p-th percentile (0..100) of `v` by the nearest rank on the sorted values; v non-empty.
double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * static_cast<double>(v.size() - 1);
  return v[static_cast<std::size_t>(std::lround(rank))];
}

// Per i, the p-th percentile (0..100, nearest rank) of v over [i - w, i + w] (clamped to the
// ends).
std::vector<double> WindowPercentile(const std::vector<double>& v, int w, double p) {
  const int n = static_cast<int>(v.size());
  std::vector<double> out(v.size()), window;
  for (int i = 0; i < n; ++i) {
    window.assign(v.begin() + std::max(0, i - w), v.begin() + std::min(n - 1, i + w) + 1);
    const auto k = static_cast<std::ptrdiff_t>(
        std::lround(p / 100.0 * static_cast<double>(window.size() - 1)));
    std::nth_element(window.begin(), window.begin() + k, window.end());
    out[U(i)] = window[static_cast<std::size_t>(k)];
  }
  return out;
}

}  // namespace

std::vector<Vec3> FootPoints(const skeleton::Skeleton& s, int ankle, const skeleton::Pose& pose) {
  std::vector<int> joints = {ankle};
  for (std::size_t i = 0; i < joints.size(); ++i) {
    for (int c : s.joint(joints[i]).children) joints.push_back(c);
  }
  std::vector<Vec3> out;
  for (int j : joints) {
    out.push_back(pose.p_world[U(j)]);
    if (s.joint(j).has_end_site) out.push_back(pose.EndSite(s, j));
  }
  return out;
}

std::string_view PartName(Part p) { return kPartNames[static_cast<std::size_t>(p)]; }

std::string Options::Validate() const {
  // Ranges checked before any use: a share of 1e308 would make the thresholds infinite, a time
  // of 1e12 s a frame count beyond int.
  if (!(height_share > 0 && height_share <= kMaxHeightShare)) {
    return fmt::format("height_share: expected a number > 0 and at most {}, found {}",
                       kMaxHeightShare, height_share);
  }
  if (!(speed_share > 0 && speed_share <= kMaxSpeedShare)) {
    return fmt::format("speed_share: expected a number > 0 and at most {}, found {}",
                       kMaxSpeedShare, speed_share);
  }
  if (!(min_duration >= 0 && min_duration <= kMaxSeconds)) {
    return fmt::format("min_duration: expected a number of seconds from 0 to {}, found {}",
                       kMaxSeconds, min_duration);
  }
  if (!(max_gap >= 0 && max_gap <= kMaxSeconds)) {
    return fmt::format("max_gap: expected a number of seconds from 0 to {}, found {}", kMaxSeconds,
                       max_gap);
  }
  return "";
}

int PartJoint(const skeleton::Skeleton& s, const figure::RoleMap& map, Part p) {
  const bool left = p == Part::kLeftFoot || p == Part::kLeftToe;
  const int ankle = map[left ? Role::kLeftAnkle : Role::kRightAnkle];
  if (p == Part::kLeftFoot || p == Part::kRightFoot || ankle < 0) return ankle;
  const std::vector<int>& children = s.joint(ankle).children;
  return children.empty() ? -1 : children.front();
}

namespace {

// Find's preconditions on the input: valid options, both ankles mapped, some frames.
void CheckFindable(const bvh::Clip& clip, const figure::RoleMap& map, const Options& options) {
  if (const std::string m = options.Validate(); !m.empty()) {
    throw InputError(clip.source, 0, 0, "contacts: " + m);
  }
  if (map[Role::kLeftAnkle] < 0 || map[Role::kRightAnkle] < 0) {
    throw InputError(clip.source, 0, 0,
                     "contacts: the ankles are not mapped (roles left_ankle and right_ankle; map "
                     "them with --roles FILE)");
  }
  if (clip.num_frames == 0) throw InputError(clip.source, 0, 0, "contacts: the clip has no frames");
}

// FK of every frame: per part its joint's position and orientation (parts the rig has, `joint`
// >= 0), and per foot (0 left, 1 right) its lowest point along up.
struct PartTracks {
  std::vector<Vec3> position[kNumParts];
  std::vector<Mat3> rotation[kNumParts];
  std::vector<double> lowest[2];
};

PartTracks TrackParts(const figure::Figure& figure, const int (&joint)[kNumParts]) {
  const skeleton::Skeleton& s = figure.skeleton();
  const figure::RoleMap& map = figure.roles();
  const Vec3 up = figure.measures().up;
  PartTracks t;
  const std::vector<skeleton::Pose>& poses = figure.CapturedPoses();
  for (int f = 0; f < figure.clip().num_frames; ++f) {
    const skeleton::Pose& pose = poses[U(f)];
    for (int p = 0; p < kNumParts; ++p) {
      if (joint[p] < 0) continue;
      t.position[p].push_back(pose.p_world[U(joint[p])]);
      t.rotation[p].push_back(pose.world_R_joint[U(joint[p])]);
    }
    for (int side = 0; side < 2; ++side) {
      double low = std::numeric_limits<double>::infinity();
      for (const Vec3& q :
           FootPoints(s, map[side == 0 ? Role::kLeftAnkle : Role::kRightAnkle], pose)) {
        low = std::min(low, up.dot(q));
      }
      t.lowest[side].push_back(low);
    }
  }
  return t;
}

// One part's contacts, appended to r->contacts: runs of frames near its resting level and slow
// (speed over kSpeedWindow seconds), gaps of at most max_gap joined, at least min_duration long;
// each at its calmest frame, with the lowest foot point of the run as its ground height.
void FindPartContacts(Part part, int joint, const PartTracks& tracks, Result* r) {
  const int p = static_cast<int>(part);
  const double frame_time = r->frame_time;
  const Vec3& up = r->ground.up;
  const std::vector<Vec3>& x = tracks.position[p];
  const int n = static_cast<int>(x.size());
  // Frame counts clamped to one more than the clip's length before the cast: a short frame time
  // makes any span a count beyond the clip (and beyond int), which means the same as n + 1.
  const auto frames = [n](double count) {
    return static_cast<int>(std::clamp(count, 0.0, static_cast<double>(n) + 1));
  };
  const int w = std::max(1, frames(std::round(kSpeedWindow / frame_time)));
  const int max_gap = frames(std::floor(r->options.max_gap / frame_time + 1e-9));
  const int min_frames =
      std::max(1, frames(std::ceil(r->options.min_duration / frame_time - 1e-9)));
  std::vector<double> speed(U(n));
  std::vector<bool> on(U(n));
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - w), b = std::min(n - 1, f + w);
    speed[U(f)] = b > a ? (x[U(b)] - x[U(a)]).norm() / ((b - a) * frame_time) : 0.0;
    on[U(f)] = up.dot(x[U(f)]) - r->rest[p][U(f)] <= r->height_threshold &&
               speed[U(f)] <= r->speed_threshold;
  }
  // Runs of contact frames, gaps of at most max_gap frames joined.
  std::vector<std::pair<int, int>> runs;
  for (int f = 0; f < n; ++f) {
    if (!on[U(f)]) continue;
    if (!runs.empty() && f - runs.back().second - 1 <= max_gap) {
      runs.back().second = f;
    } else {
      runs.push_back({f, f});
    }
  }
  const int side = p % 2;
  for (const auto& [start, end] : runs) {
    if (end - start + 1 < min_frames) continue;
    Contact c;
    c.part = part;
    c.joint = joint;
    c.start = start;
    c.end = end;
    c.calm_frame = start;
    c.ground_height = std::numeric_limits<double>::infinity();
    for (int f = start; f <= end; ++f) {
      if (speed[U(f)] < speed[U(c.calm_frame)]) c.calm_frame = f;
      c.ground_height = std::min(c.ground_height, tracks.lowest[side][U(f)]);
    }
    c.position = x[U(c.calm_frame)];
    c.orientation = Quat(tracks.rotation[p][U(c.calm_frame)]).normalized();
    if (c.orientation.w() < 0) c.orientation.coeffs() = -c.orientation.coeffs();
    c.height_above_ground = up.dot(c.position) - c.ground_height;
    r->contacts.push_back(c);
  }
}

// The ground: the median of the contacts' ground heights (and their spread); without contacts,
// the feet's low percentile over the whole clip.
void EstimateGround(const PartTracks& tracks, Result* r) {
  if (r->contacts.empty()) {
    std::vector<double> low = tracks.lowest[0];
    low.insert(low.end(), tracks.lowest[1].begin(), tracks.lowest[1].end());
    r->ground.height = Percentile(std::move(low), kRestPercentile);
  } else {
    std::vector<double> g;
    for (const Contact& c : r->contacts) g.push_back(c.ground_height);
    const auto [lo, hi] = std::minmax_element(g.begin(), g.end());
    r->ground.spread = *hi - *lo;
    r->ground.height = Percentile(std::move(g), 50.0);
  }
}

}  // namespace

Result Find(const figure::Figure& figure, const Options& options) {
  const bvh::Clip& clip = figure.clip();
  const skeleton::Skeleton& s = figure.skeleton();
  const figure::RoleMap& map = figure.roles();
  CheckFindable(clip, map, options);

  Result r;
  r.options = options;
  r.frame_time = clip.frame_time;
  const figure::BodyMeasures& m = figure.measures();
  r.figure_height = m.height;
  r.ground.up = m.up;
  r.ground.up_label = m.up_label;
  r.height_threshold = options.height_share * m.height;
  r.speed_threshold = options.speed_share * m.height;

  int joint[kNumParts];
  for (int p = 0; p < kNumParts; ++p) {
    joint[p] = PartJoint(s, map, static_cast<Part>(p));
    if (joint[p] >= 0) r.parts.push_back(static_cast<Part>(p));
  }
  const PartTracks tracks = TrackParts(figure, joint);

  // Resting levels per frame: the part's low percentile of heights within kRestWindow seconds, so
  // that a floor that is not level (capture floors tilt by a few cm over a walk) is followed, and
  // each side keeps its own level (markers sit differently on the two feet).
  const int n = clip.num_frames;
  const int window = std::max(1, static_cast<int>(std::lround(kRestWindow / clip.frame_time)));
  for (const Part part : r.parts) {
    const int p = static_cast<int>(part);
    std::vector<double> h(U(n));
    for (int f = 0; f < n; ++f) h[U(f)] = m.up.dot(tracks.position[p][U(f)]);
    r.rest[p] = WindowPercentile(h, window, kRestPercentile);
  }

  for (const Part part : r.parts) FindPartContacts(part, joint[static_cast<int>(part)], tracks, &r);
  std::stable_sort(r.contacts.begin(), r.contacts.end(), [](const Contact& a, const Contact& b) {
    return a.start != b.start ? a.start < b.start : a.part < b.part;
  });
  EstimateGround(tracks, &r);
  return r;
}

std::vector<std::uint8_t> Mask(const Result& r, Part part, int num_frames) {
  std::vector<std::uint8_t> mask(U(num_frames), 0);
  for (const Contact& c : r.contacts) {
    if (c.part != part) continue;
    for (int f = std::max(0, c.start); f <= std::min(num_frames - 1, c.end); ++f) mask[U(f)] = 1;
  }
  return mask;
}

std::string ToJson(const Result& r, const skeleton::Skeleton& s, const std::string& clip_name) {
  using J = nlohmann::ordered_json;
  J out;
  out["clip"] = clip_name;
  out["units"] = "file";
  out["frame_time"] = r.frame_time;
  out["figure_height"] = r.figure_height;
  out["thresholds"] = {{"height_share", r.options.height_share}, {"height", r.height_threshold},
                       {"speed_share", r.options.speed_share},   {"speed", r.speed_threshold},
                       {"min_duration", r.options.min_duration}, {"max_gap", r.options.max_gap}};
  out["ground"] = {{"model", "plane"},
                   {"up_axis", r.ground.up_label},
                   {"up", {r.ground.up.x(), r.ground.up.y(), r.ground.up.z()}},
                   {"height", r.ground.height},
                   {"spread", r.ground.spread}};
  J parts = J::array();
  for (const Part p : r.parts) parts.push_back(PartName(p));
  out["parts"] = parts;
  J list = J::array();
  for (const Contact& c : r.contacts) {
    J e;
    e["effector"] = PartName(c.part);
    e["joint"] = s.joint(c.joint).name;
    e["start"] = c.start;
    e["end"] = c.end;
    e["calm_frame"] = c.calm_frame;
    e["position"] = {c.position.x(), c.position.y(), c.position.z()};
    e["quaternion"] = {c.orientation.w(), c.orientation.x(), c.orientation.y(), c.orientation.z()};
    e["ground_height"] = c.ground_height;
    e["height_above_ground"] = c.height_above_ground;
    list.push_back(std::move(e));
  }
  out["contacts"] = std::move(list);
  return out.dump(2, ' ', false, J::error_handler_t::replace) + "\n";
}

std::string ToCsv(const Result& r, const skeleton::Skeleton& s) {
  std::string out =
      "effector,joint,start,end,calm_frame,x,y,z,qw,qx,qy,qz,ground_height,height_above_ground\n";
  for (const Contact& c : r.contacts) {
    const std::string name = CsvText(s.joint(c.joint).name, /*always=*/true);
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", PartName(c.part), name,
                       c.start, c.end, c.calm_frame, c.position.x(), c.position.y(), c.position.z(),
                       c.orientation.w(), c.orientation.x(), c.orientation.y(), c.orientation.z(),
                       c.ground_height, c.height_above_ground);
  }
  return out;
}

std::string Request::Validate() const {
  if (std::string m = options.Validate(); !m.empty()) return m;
  if (!clip || !clip->decoded) return "contacts need a decoded clip (Request::clip)";
  return "";
}

Outcome Run(const Request& request) {
  if (const std::string m = request.Validate(); !m.empty()) throw UsageError(m);
  figure::Spec spec;
  spec.position_channels = request.position_channels;
  if (request.roles) spec.roles.push_back({*request.roles, request.roles_source, "roles"});
  Outcome out;
  out.figure = std::make_shared<const figure::Figure>(*request.clip, spec);
  out.result = Find(*out.figure, request.options);
  return out;
}

}  // namespace mwarp::contacts
