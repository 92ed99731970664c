// The plan of a retarget (plan.h MakePlan): roles' segments, reference poses, every target joint's
// rule and alignment, the scale and the hips' placement; decided, or read from a map.
#include "retarget/plan.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "contacts/contacts.h"
#include "core/error.h"
#include "core/rotation.h"

namespace mwarp::retarget::detail {

namespace {

using figure::Role;
using skeleton::Skeleton;

int R(Role r) { return static_cast<int>(r); }

enum class SegmentKind { kFlexible, kRigid, kLimb };

struct Segment {
  Role from, to;
  SegmentKind kind;
};

// The body's chains between roles (retarget.h Transfer), root first.
constexpr Segment kSegments[] = {
    {Role::kHips, Role::kChest, SegmentKind::kFlexible},
    {Role::kChest, Role::kNeck, SegmentKind::kFlexible},
    {Role::kNeck, Role::kHead, SegmentKind::kFlexible},
    {Role::kHips, Role::kLeftHip, SegmentKind::kRigid},
    {Role::kHips, Role::kRightHip, SegmentKind::kRigid},
    {Role::kChest, Role::kLeftCollar, SegmentKind::kRigid},
    {Role::kChest, Role::kRightCollar, SegmentKind::kRigid},
    {Role::kLeftCollar, Role::kLeftShoulder, SegmentKind::kLimb},
    {Role::kLeftShoulder, Role::kLeftElbow, SegmentKind::kLimb},
    {Role::kLeftElbow, Role::kLeftWrist, SegmentKind::kLimb},
    {Role::kRightCollar, Role::kRightShoulder, SegmentKind::kLimb},
    {Role::kRightShoulder, Role::kRightElbow, SegmentKind::kLimb},
    {Role::kRightElbow, Role::kRightWrist, SegmentKind::kLimb},
    {Role::kLeftHip, Role::kLeftKnee, SegmentKind::kLimb},
    {Role::kLeftKnee, Role::kLeftAnkle, SegmentKind::kLimb},
    {Role::kRightHip, Role::kRightKnee, SegmentKind::kLimb},
    {Role::kRightKnee, Role::kRightAnkle, SegmentKind::kLimb},
};

// The role before each role on its chain (whose alignment a limb or an end builds on), and the
// next role (a limb's chord end).
std::optional<Role> PreviousRole(Role r) {
  switch (r) {
    case Role::kLeftCollar:
    case Role::kRightCollar:
    case Role::kNeck:
    case Role::kHead:
      return Role::kChest;
    case Role::kLeftShoulder:
      return Role::kLeftCollar;
    case Role::kRightShoulder:
      return Role::kRightCollar;
    case Role::kLeftElbow:
      return Role::kLeftShoulder;
    case Role::kRightElbow:
      return Role::kRightShoulder;
    case Role::kLeftWrist:
      return Role::kLeftElbow;
    case Role::kRightWrist:
      return Role::kRightElbow;
    case Role::kLeftHip:
    case Role::kRightHip:
      return Role::kHips;
    case Role::kLeftKnee:
      return Role::kLeftHip;
    case Role::kRightKnee:
      return Role::kRightHip;
    case Role::kLeftAnkle:
      return Role::kLeftKnee;
    case Role::kRightAnkle:
      return Role::kRightKnee;
    default:
      return std::nullopt;
  }
}

std::optional<Role> NextRole(Role r) {
  for (const Segment& s : kSegments) {
    if (s.from == r && s.kind == SegmentKind::kLimb) return s.to;
  }
  return std::nullopt;
}

Rule RoleRule(Role r) {
  switch (r) {
    case Role::kHips:
    case Role::kChest:
      return Rule::kHub;
    case Role::kNeck:
      return Rule::kFlexible;
    case Role::kHead:
    case Role::kLeftWrist:
    case Role::kRightWrist:
    case Role::kLeftAnkle:
    case Role::kRightAnkle:
      return Rule::kEnd;
    default:
      return Rule::kLimb;
  }
}

// The joints from `from` down to `to`, both included; empty when `to` is not below `from`.
std::vector<int> Path(const Skeleton& s, int from, int to) {
  std::vector<int> up;
  for (int j = to; j != kNoParent; j = s.joint(j).parent) {
    up.push_back(j);
    if (j == from) {
      std::reverse(up.begin(), up.end());
      return up;
    }
  }
  return {};
}

// The cumulative share of the path's length at each joint (0 at the first, 1 at the last); equal
// steps when the path has no length.
std::vector<double> Shares(const skeleton::Pose& pose, const std::vector<int>& path) {
  std::vector<double> at(path.size(), 0.0);
  double total = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    total += (pose.p_world[U(path[i])] - pose.p_world[U(path[i - 1])]).norm();
    at[i] = total;
  }
  for (std::size_t i = 0; i < path.size(); ++i) {
    at[i] =
        total > 0 ? at[i] / total : static_cast<double>(i) / static_cast<double>(path.size() - 1);
  }
  return at;
}

double AngleDeg(const Vec3& a, const Vec3& b) { return rotation::AngleBetween(a, b) * kRadToDeg; }

// The unit direction of a joint's bone at a pose: to its first child joint with a non-zero offset,
// else its End Site; nullopt for a leaf without one.
std::optional<Vec3> BoneDirection(const Skeleton& s, const skeleton::Pose& pose, int j) {
  for (int c : s.joint(j).children) {
    const Vec3 d = pose.p_world[U(c)] - pose.p_world[U(j)];
    if (d.norm() > rotation::kTiny) return d.normalized();
  }
  if (s.joint(j).has_end_site) {
    const Vec3 d = pose.EndSite(s, j) - pose.p_world[U(j)];
    if (d.norm() > rotation::kTiny) return d.normalized();
  }
  return std::nullopt;
}

// ---- Reference poses ----

struct Standing {
  bool ok = true;
  double score = 0;     // sum of the measures over their thresholds (lower stands better)
  std::string failure;  // the first measure beyond its threshold, in words
  std::string summary;  // the measures, in words
};

Standing Stands(const std::array<int, figure::kNumRoles>& roles, const skeleton::Pose& pose) {
  Standing out;
  auto p = [&](Role r) { return pose.p_world[U(roles[U(R(r))])]; };
  auto check = [&](double value, double limit, const std::string& what) {
    out.score += value / limit;
    if (value > limit && out.ok) {
      out.ok = false;
      out.failure = fmt::format("{} {:.0f} deg (more than {:.0f})", what, value, limit);
    }
  };
  const Vec3 spine = p(Role::kChest) - p(Role::kHips);
  if (spine.norm() <= rotation::kTiny) {
    out.ok = false;
    out.failure = "hips and chest at one place";
    out.score = std::numeric_limits<double>::infinity();
    return out;
  }
  const Vec3 u = spine.normalized();
  double legs = 0, knees = 0, elbows = 0;
  const char* names[2] = {"left", "right"};
  const Role hip[2] = {Role::kLeftHip, Role::kRightHip};
  const Role knee[2] = {Role::kLeftKnee, Role::kRightKnee};
  const Role ankle[2] = {Role::kLeftAnkle, Role::kRightAnkle};
  const Role shoulder[2] = {Role::kLeftShoulder, Role::kRightShoulder};
  const Role elbow[2] = {Role::kLeftElbow, Role::kRightElbow};
  const Role wrist[2] = {Role::kLeftWrist, Role::kRightWrist};
  for (int k = 0; k < 2; ++k) {
    const Vec3 thigh = p(knee[k]) - p(hip[k]);
    const Vec3 shank = p(ankle[k]) - p(knee[k]);
    const double t = AngleDeg(thigh, -u), sh = AngleDeg(shank, -u), b = AngleDeg(thigh, shank);
    check(t, kStandingLegDeg, fmt::format("{} thigh from the spine's line", names[k]));
    check(sh, kStandingLegDeg, fmt::format("{} shank from the spine's line", names[k]));
    check(b, kStandingBendDeg, fmt::format("{} knee bent", names[k]));
    legs = std::max({legs, t, sh});
    knees = std::max(knees, b);
    const double e = AngleDeg(p(elbow[k]) - p(shoulder[k]), p(wrist[k]) - p(elbow[k]));
    // Scored, not required: bent arms (Bandai's fighting stance) still give every bone a
    // direction; among poses that stand, the straighter arms win.
    out.score += e / kStandingElbowDeg;
    elbows = std::max(elbows, e);
  }
  const double bend = AngleDeg(spine, p(Role::kHead) - p(Role::kChest));
  check(bend, kStandingSpineDeg, "spine bent");
  const double hips_line = std::abs(90 - AngleDeg(p(Role::kRightHip) - p(Role::kLeftHip), u));
  const double shoulder_line =
      std::abs(90 - AngleDeg(p(Role::kRightShoulder) - p(Role::kLeftShoulder), u));
  check(hips_line, kStandingLineDeg, "hip line from square to the spine");
  check(shoulder_line, kStandingLineDeg, "shoulder line from square to the spine");
  out.summary = fmt::format(
      "legs within {:.1f} deg of the spine's line, knees bent at most {:.1f} deg, elbows at most "
      "{:.1f} deg, spine {:.1f} deg",
      legs, knees, elbows, bend);
  return out;
}

std::vector<double> RestValues(const bvh::Clip& clip, const Skeleton& s) {
  std::vector<double> v(U(clip.num_channels), 0.0);
  if (clip.num_frames > 0) bvh::DecodeFrame(clip, 0, v);
  for (int j = 0; j < s.size(); ++j) {
    for (const auto& [axis, index] : s.joint(j).rotation_channels) {
      (void)axis;
      v[U(index)] = 0.0;
    }
  }
  return v;
}

std::vector<double> FrameValues(const bvh::Clip& clip, int f) {
  std::vector<double> v(U(clip.num_channels), 0.0);
  bvh::DecodeFrame(clip, f, v);
  return v;
}

Reference MakeReference(const figure::Figure& fig, const std::array<int, figure::kNumRoles>& roles,
                        const PoseChoice& choice, const std::string& file, const std::string& flag,
                        const std::optional<PoseRecord>& from_map) {
  const bvh::Clip& clip = fig.clip();
  const Skeleton& s = fig.skeleton();
  Reference ref;
  auto take = [&](PoseKind kind, int frame, std::string reason) {
    ref.record.kind = kind;
    ref.record.frame = frame;
    ref.record.reason = std::move(reason);
    ref.values = kind == PoseKind::kRest ? RestValues(clip, s) : FrameValues(clip, frame);
    skeleton::ComputePose(s, ref.values, &ref.pose);
  };
  auto check_frame = [&](int frame, const std::string& what) {
    if (frame < 0 || frame >= clip.num_frames) {
      throw InputError(file, 0, 0,
                       fmt::format("{} {} is outside [0, {}] (the file has {} frames)", what, frame,
                                   clip.num_frames - 1, clip.num_frames));
    }
  };
  if (from_map) {
    if (from_map->kind == PoseKind::kFrame) check_frame(from_map->frame, "the map's pose frame");
    take(from_map->kind, from_map->frame, from_map->reason);
    return ref;
  }
  if (choice.kind == PoseKind::kRest) {
    take(PoseKind::kRest, 0, fmt::format("given ({} rest)", flag));
    return ref;
  }
  if (choice.kind == PoseKind::kFrame) {
    check_frame(choice.frame, flag);
    take(PoseKind::kFrame, choice.frame, fmt::format("given ({} {})", flag, choice.frame));
    return ref;
  }
  // auto
  const std::vector<double> rest = RestValues(clip, s);
  skeleton::Pose pose;
  skeleton::ComputePose(s, rest, &pose);
  const Standing at_rest = Stands(roles, pose);
  if (at_rest.ok) {
    take(PoseKind::kRest, 0, "auto: the rest pose stands (" + at_rest.summary + ")");
    return ref;
  }
  if (clip.num_frames > 0) {
    skeleton::ComputePose(s, FrameValues(clip, 0), &pose);
    const Standing first = Stands(roles, pose);
    if (first.ok) {
      take(PoseKind::kFrame, 0,
           fmt::format("auto: the rest pose does not stand ({}); frame 0 does ({})",
                       at_rest.failure, first.summary));
      return ref;
    }
    int best = -1;
    Standing best_standing;
    best_standing.score = std::numeric_limits<double>::infinity();
    std::vector<double> values(U(clip.num_channels));
    for (int f = 1; f < clip.num_frames; ++f) {
      bvh::DecodeFrame(clip, f, values);
      skeleton::ComputePose(s, values, &pose);
      Standing st = Stands(roles, pose);
      if (st.ok && st.score < best_standing.score) {
        best = f;
        best_standing = std::move(st);
      }
    }
    if (best >= 0) {
      take(PoseKind::kFrame, best,
           fmt::format("auto: neither the rest pose ({}) nor frame 0 ({}) stands; frame {} "
                       "stands best ({})",
                       at_rest.failure, first.failure, best, best_standing.summary));
      return ref;
    }
    throw InputError(file, 0, 0,
                     fmt::format("no reference pose: the rest pose does not stand ({}), nor frame "
                                 "0 ({}), nor any other frame; give {} FRAME",
                                 at_rest.failure, first.failure, flag));
  }
  throw InputError(file, 0, 0,
                   fmt::format("no reference pose: the rest pose does not stand ({}) and the file "
                               "has no frames; give {} rest",
                               at_rest.failure, flag));
}

// ---- Frames and alignments ----

// Columns right, up, forward from an up and a right vector (Gram-Schmidt on up).
Mat3 Frame(const Vec3& up, const Vec3& right) {
  const Vec3 y = rotation::NormalizedOr(up, Vec3::UnitY());
  Vec3 x = right - right.dot(y) * y;
  x = rotation::NormalizedOr(x, rotation::AnyPerpendicular(y));
  Mat3 f;
  f.col(0) = x;
  f.col(1) = y;
  f.col(2) = x.cross(y);
  return f;
}

Mat3 Slerp(const Mat3& a, const Mat3& b, double t) {
  return Quat(a).slerp(t, Quat(b)).toRotationMatrix();
}

bool SameSkeleton(const bvh::Clip& a, const bvh::Clip& b) {
  if (a.joints.size() != b.joints.size() || a.num_channels != b.num_channels) return false;
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    const bvh::Joint& x = a.joints[i];
    const bvh::Joint& y = b.joints[i];
    if (x.name != y.name || x.parent != y.parent || x.channels != y.channels ||
        x.offset != y.offset || x.has_end_site != y.has_end_site ||
        x.end_site_offset != y.end_site_offset) {
      return false;
    }
  }
  return true;
}

// ---- Fingers ----

enum class Finger { kNone, kThumb, kIndex, kMiddle, kRing, kPinky };

std::string LowerLetters(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (std::isalpha(static_cast<unsigned char>(c))) {
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  return out;
}

Finger FingerOf(std::string_view name) {
  const std::size_t cut = name.find_last_of(":|");
  const std::string_view bare = cut == std::string_view::npos ? name : name.substr(cut + 1);
  const std::string w = LowerLetters(bare);
  if (w.find("thumb") != std::string::npos) return Finger::kThumb;
  if (w.find("index") != std::string::npos) return Finger::kIndex;
  if (w.find("middle") != std::string::npos || w.find("mid") != std::string::npos) {
    return Finger::kMiddle;
  }
  if (w.find("ring") != std::string::npos) return Finger::kRing;
  if (w.find("pinky") != std::string::npos || w.find("pinkie") != std::string::npos ||
      w.find("little") != std::string::npos || w.find("small") != std::string::npos) {
    return Finger::kPinky;
  }
  // MakeHuman: "finger1-2.L" (1 = thumb ... 5 = little finger).
  std::string lower;
  for (char c : bare) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::size_t at = lower.find("finger");
  if (at != std::string::npos && at + 6 < lower.size() && lower[at + 6] >= '1' &&
      lower[at + 6] <= '5') {
    return static_cast<Finger>(lower[at + 6] - '0');
  }
  return Finger::kNone;
}

// The finger segments below a wrist: per finger, its joints from the hand out (depth order).
std::array<std::vector<int>, 6> Fingers(const Skeleton& s, int wrist) {
  std::array<std::vector<int>, 6> out;
  std::vector<int> stack = {wrist};
  std::vector<int> order;
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    if (j != wrist) order.push_back(j);
    const auto& ch = s.joint(j).children;
    for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(*it);
  }
  std::sort(order.begin(), order.end());  // file order: a parent before its children
  for (int j : order) {
    const Finger f = FingerOf(s.joint(j).name);
    if (f != Finger::kNone) out[static_cast<std::size_t>(f)].push_back(j);
  }
  return out;
}

// ---- Roles ----

std::array<int, figure::kNumRoles> RolesOf(const figure::Figure& fig) {
  std::array<int, figure::kNumRoles> out{};
  for (int r = 0; r < figure::kNumRoles; ++r) out[U(r)] = fig.roles()[static_cast<Role>(r)];
  return out;
}

void CheckRoles(const figure::Figure& fig, const std::string& file, const std::string& flag) {
  const std::vector<Role> missing = fig.roles().Missing();
  if (missing.empty()) return;
  std::string names;
  bool legs = false, arms = false;
  for (Role r : missing) {
    names += (names.empty() ? "" : ", ") + std::string(figure::RoleKey(r));
    legs = legs || (r >= Role::kLeftHip);
    arms = arms || (r >= Role::kLeftCollar && r <= Role::kRightWrist);
  }
  const std::string what = legs && arms ? "no legs or arms found"
                           : legs       ? "no legs found"
                           : arms       ? "no arms found"
                                        : "roles not found";
  throw InputError(file, 0, 0,
                   fmt::format("cannot retarget: {} ({} not mapped); name the joints with {}", what,
                               names, flag));
}

}  // namespace

Vec3 ToTarget(const Plan& plan, const Vec3& x) {
  const Vec3 c = plan.axes * x;
  if (plan.s_h == plan.s_v) return plan.s_h * c;
  const double along = c.dot(plan.target_up);
  return plan.s_h * (c - along * plan.target_up) + plan.s_v * along * plan.target_up;
}

Plan MakePlan(const Request& request, const figure::Figure& source, const figure::Figure& target) {
  const Skeleton& ss = source.skeleton();
  const Skeleton& ts = target.skeleton();
  const std::string& sfile = request.source_name;
  const std::string& tfile = request.target_name;
  const Map* map = request.map ? &*request.map : nullptr;
  Plan plan;
  CheckRoles(source, sfile, "--source-roles");
  CheckRoles(target, tfile, "--target-roles");
  plan.source_roles = RolesOf(source);
  plan.target_roles = RolesOf(target);
  auto sj = [&](Role r) { return plan.source_roles[U(R(r))]; };
  auto tj = [&](Role r) { return plan.target_roles[U(R(r))]; };

  // Segments on both sides.
  std::vector<std::vector<int>> spath(std::size(kSegments)), tpath(std::size(kSegments));
  for (std::size_t i = 0; i < std::size(kSegments); ++i) {
    const Segment& seg = kSegments[i];
    for (int side = 0; side < 2; ++side) {
      const Skeleton& s = side == 0 ? ss : ts;
      const int a = side == 0 ? sj(seg.from) : tj(seg.from);
      const int b = side == 0 ? sj(seg.to) : tj(seg.to);
      std::vector<int> path = Path(s, a, b);
      if (path.size() < 2) {
        throw InputError(side == 0 ? sfile : tfile, 0, 0,
                         fmt::format("roles: {} '{}' is not below {} '{}'", figure::RoleKey(seg.to),
                                     s.joint(b).name, figure::RoleKey(seg.from), s.joint(a).name));
      }
      (side == 0 ? spath : tpath)[i] = std::move(path);
    }
  }

  // Reference poses.
  plan.source_ref =
      MakeReference(source, plan.source_roles, request.options.source_pose, sfile, "--source-pose",
                    map ? std::optional<PoseRecord>(map->source_pose) : std::nullopt);
  plan.target_ref =
      MakeReference(target, plan.target_roles, request.options.target_pose, tfile, "--target-pose",
                    map ? std::optional<PoseRecord>(map->target_pose) : std::nullopt);
  const skeleton::Pose& sp = plan.source_ref.pose;
  const skeleton::Pose& tp = plan.target_ref.pose;

  // Axes.
  plan.source_up = source.measures().up;
  plan.target_up = target.measures().up;
  plan.axes = rotation::MinimalRotation(plan.source_up, plan.target_up);
  const Mat3& C = plan.axes;
  auto sP = [&](int j) { return Vec3(C * sp.p_world[U(j)]); };  // source ref point, target axes
  auto tP = [&](int j) { return tp.p_world[U(j)]; };

  // Scale.
  auto legs = [&](const Skeleton& s, const skeleton::Pose& pose, auto role) {
    double length = 0, clearance = 0;
    const Role hip[2] = {Role::kLeftHip, Role::kRightHip};
    const Role knee[2] = {Role::kLeftKnee, Role::kRightKnee};
    const Role ankle[2] = {Role::kLeftAnkle, Role::kRightAnkle};
    for (int k = 0; k < 2; ++k) {
      const Vec3 h = pose.p_world[U(role(hip[k]))], kn = pose.p_world[U(role(knee[k]))];
      const Vec3 a = pose.p_world[U(role(ankle[k]))];
      length += (kn - h).norm() + (a - kn).norm();
      const Vec3 down = rotation::NormalizedOr(a - h, Vec3::Zero());
      double most = 0;
      for (const Vec3& q : contacts::FootPoints(s, role(ankle[k]), pose)) {
        most = std::max(most, (q - a).dot(down));
      }
      clearance += most;
    }
    return std::pair<double, double>(length / 2, clearance / 2);
  };
  const auto [ls, cs] = legs(ss, sp, sj);
  const auto [lt, ct] = legs(ts, tp, tj);
  const ScaleChoice& scale = request.options.scale;
  if (map) {
    plan.s_h = map->scale_horizontal;
    plan.s_v = map->scale_vertical;
    plan.map.scale_mode = map->scale_mode;
    plan.scale_reason = fmt::format("from the map {}", request.map_name);
  } else if (scale.mode == ScaleMode::kAuto) {
    if (!(ls > 0 && ls + cs > 0)) {
      throw InputError(sfile, 0, 0, "--scale auto: the source's legs have no length; give --scale");
    }
    plan.s_h = lt / ls;
    plan.s_v = (lt + ct) / (ls + cs);
    if (std::abs(plan.s_h - plan.s_v) <= 1e-12 * plan.s_h) plan.s_v = plan.s_h;
    plan.map.scale_mode = ScaleMode::kAuto;
    plan.scale_reason = fmt::format(
        "auto: leg length {:.6g} -> {:.6g} (horizontal x{:.6g}), standing hips height {:.6g} -> "
        "{:.6g} (vertical x{:.6g})",
        ls, lt, plan.s_h, ls + cs, lt + ct, plan.s_v);
  } else {
    plan.s_h = plan.s_v = scale.mode == ScaleMode::kNone ? 1.0 : scale.factor;
    plan.map.scale_mode = scale.mode;
    plan.scale_reason = fmt::format("given (--scale {})", ScaleChoiceName(scale));
  }

  // Hips placement.
  plan.hips = tj(Role::kHips);
  {
    const Vec3 mid = 0.5 * (tP(tj(Role::kLeftHip)) + tP(tj(Role::kRightHip)));
    plan.hips_mid_local = tp.world_R_joint[U(plan.hips)].transpose() * (mid - tP(plan.hips));
    for (int j = plan.hips; j != kNoParent; j = ts.joint(j).parent) {
      const auto& pc = ts.joint(j).position_channel;
      if (pc[0] >= 0 || pc[1] >= 0 || pc[2] >= 0) {
        plan.placer = j;
        break;
      }
    }
    plan.source_left_hip = sj(Role::kLeftHip);
    plan.source_right_hip = sj(Role::kRightHip);
  }
  plan.same_skeleton = SameSkeleton(source.clip(), target.clip());

  // ---- Rules ----
  const int nt = ts.size();
  plan.joints.assign(U(nt), JointPlan{});
  for (int j = 0; j < nt; ++j) plan.joints[U(j)].settable = ts.joint(j).euler_order.has_value();
  std::vector<std::string> role_of(U(nt)), next_of(U(nt)), kind_of(U(nt));

  if (map) {
    // Every target joint by name, in the map.
    std::map<std::string, const JointRule*> by_name;
    for (std::size_t i = 0; i < map->joints.size(); ++i) {
      const JointRule& r = map->joints[i];
      if (ts.Find(r.target) < 0) {
        throw InputError(tfile, 0, 0,
                         fmt::format("the map {} does not fit: joints[{}].target '{}' is not a "
                                     "joint of this file",
                                     request.map_name, i, r.target));
      }
      by_name[r.target] = &r;
    }
    for (int j = 0; j < nt; ++j) {
      const auto it = by_name.find(ts.joint(j).name);
      if (it == by_name.end()) {
        throw InputError(tfile, 0, 0,
                         fmt::format("the map {} does not fit: joint '{}' is not in the map",
                                     request.map_name, ts.joint(j).name));
      }
      const JointRule& r = *it->second;
      JointPlan& jp = plan.joints[U(j)];
      jp.rule = r.rule;
      jp.share = r.share;
      kind_of[U(j)] = r.role;
      auto source_joint = [&](const std::string& name) {
        const int s = ss.Find(name);
        if (s < 0) {
          throw InputError(sfile, 0, 0,
                           fmt::format("the map {} does not fit: joint '{}' (for the target's "
                                       "'{}') is not a joint of this file",
                                       request.map_name, name, r.target));
        }
        return s;
      };
      auto role_key = [&](const std::string& key) {
        const std::optional<Role> role = figure::RoleFromKey(key);
        if (!role) {
          throw InputError(request.map_name, 0, 0,
                           fmt::format("joints ({}): unknown role '{}'", r.target, key));
        }
        return *role;
      };
      switch (r.rule) {
        case Rule::kHub:
        case Rule::kLimb:
        case Rule::kEnd:
        case Rule::kPaired:
          jp.source = source_joint(r.source);
          break;
        case Rule::kFlexible:
        case Rule::kTwist:
        case Rule::kRigid: {
          const Role from = role_key(r.role), to = role_key(r.next);
          role_of[U(j)] = r.role;
          next_of[U(j)] = r.next;
          bool found = false;
          for (std::size_t i = 0; i < std::size(kSegments); ++i) {
            if (kSegments[i].from != from || kSegments[i].to != to) continue;
            const std::vector<int>& path = tpath[i];
            const bool on =
                std::find(path.begin(), path.end(), j) != path.end() && j != path.back();
            if (!on) break;
            found = true;
            jp.anchor = path.front();
            jp.anchor_next = path.back();
          }
          if (!found) {
            throw InputError(tfile, 0, 0,
                             fmt::format("the map {} does not fit: joint '{}' is not between {} "
                                         "and {} in this file",
                                         request.map_name, r.target, r.role, r.next));
          }
          break;
        }
        case Rule::kKept:
          break;
      }
      if (r.rule == Rule::kHub || r.rule == Rule::kLimb || r.rule == Rule::kEnd) {
        const std::optional<Role> role = figure::RoleFromKey(r.role);
        if (!role || tj(*role) != j || RoleRule(*role) != r.rule) {
          throw InputError(tfile, 0, 0,
                           fmt::format("the map {} does not fit: joint '{}' is not the {} role "
                                       "'{}' here",
                                       request.map_name, r.target, NameOf(kRules, r.rule), r.role));
        }
      }
    }
  } else {
    // Roles.
    for (int r = 0; r < figure::kNumRoles; ++r) {
      const Role role = static_cast<Role>(r);
      const int j = tj(role);
      JointPlan& jp = plan.joints[U(j)];
      jp.rule = RoleRule(role);
      jp.source = sj(role);
      kind_of[U(j)] = std::string(figure::RoleKey(role));
    }
    // Between joints: by name in the same segment, else the segment's rule.
    for (std::size_t i = 0; i < std::size(kSegments); ++i) {
      const Segment& seg = kSegments[i];
      const std::vector<int>& path = tpath[i];
      const std::vector<double> at = Shares(tp, path);
      for (std::size_t k = 1; k + 1 < path.size(); ++k) {
        const int j = path[k];
        JointPlan& jp = plan.joints[U(j)];
        const int same = ss.Find(ts.joint(j).name);
        const std::vector<int>& sp_path = spath[i];
        if (same >= 0 &&
            std::find(sp_path.begin() + 1, sp_path.end() - 1, same) != sp_path.end() - 1) {
          jp.rule = Rule::kPaired;
          jp.source = same;
          kind_of[U(j)] = "name";
          continue;
        }
        role_of[U(j)] = std::string(figure::RoleKey(seg.from));
        next_of[U(j)] = std::string(figure::RoleKey(seg.to));
        kind_of[U(j)] = role_of[U(j)];
        jp.anchor = path.front();
        jp.anchor_next = path.back();
        if (seg.kind == SegmentKind::kFlexible) {
          jp.rule = Rule::kFlexible;
          jp.share = 0.5 * (at[k] + at[k + 1]);
        } else if (seg.kind == SegmentKind::kLimb) {
          jp.rule = Rule::kTwist;
          jp.share = at[k];
        } else {
          jp.rule = Rule::kRigid;
        }
      }
      // The neck role is the first joint of its flexible segment.
      if (seg.from == Role::kNeck) plan.joints[U(path[0])].share = 0.5 * (at[0] + at[1]);
    }
    // Toes: the ankles' first child joints.
    for (Role a : {Role::kLeftAnkle, Role::kRightAnkle}) {
      const auto& tc = ts.joint(tj(a)).children;
      const auto& sc = ss.joint(sj(a)).children;
      if (tc.empty() || sc.empty() || plan.joints[U(tc[0])].rule != Rule::kKept) continue;
      plan.joints[U(tc[0])].rule = Rule::kPaired;
      plan.joints[U(tc[0])].source = sc[0];
      kind_of[U(tc[0])] = "toe";
    }
    // Fingers, segment by segment from the hand.
    for (Role w : {Role::kLeftWrist, Role::kRightWrist}) {
      const auto tf = Fingers(ts, tj(w));
      const auto sf = Fingers(ss, sj(w));
      for (std::size_t f = 1; f < 6; ++f) {
        for (std::size_t k = 0; k < std::min(tf[f].size(), sf[f].size()); ++k) {
          JointPlan& jp = plan.joints[U(tf[f][k])];
          if (jp.rule != Rule::kKept) continue;
          jp.rule = Rule::kPaired;
          jp.source = sf[f][k];
          kind_of[U(tf[f][k])] = "finger";
        }
      }
    }
    // Same names elsewhere (joints of no other rule whose parents have the same name too).
    for (int j = 0; j < nt; ++j) {
      JointPlan& jp = plan.joints[U(j)];
      if (jp.rule != Rule::kKept) continue;
      const int s = ss.Find(ts.joint(j).name);
      if (s < 0) continue;
      const int tparent = ts.joint(j).parent, sparent = ss.joint(s).parent;
      const bool parents = (tparent == kNoParent && sparent == kNoParent) ||
                           (tparent != kNoParent && sparent != kNoParent &&
                            ts.joint(tparent).name == ss.joint(sparent).name);
      if (!parents) continue;
      jp.rule = Rule::kPaired;
      jp.source = s;
      kind_of[U(j)] = "name";
    }
  }

  // Source joints of limbs (the chord's end) and the profiles of the flexible segments.
  for (int j = 0; j < nt; ++j) {
    JointPlan& jp = plan.joints[U(j)];
    if (jp.rule != Rule::kLimb) continue;
    const std::optional<Role> role = figure::RoleFromKey(kind_of[U(j)]);
    MWARP_ASSERT(role && NextRole(*role), "a limb joint has a role with a next role");
    jp.source_next = sj(*NextRole(*role));
    jp.anchor_next = tj(*NextRole(*role));
  }
  std::map<int, int> profile_of_segment;
  for (std::size_t i = 0; i < std::size(kSegments); ++i) {
    if (kSegments[i].kind != SegmentKind::kFlexible) continue;
    const std::vector<int>& path = spath[i];
    const std::vector<double> at = Shares(sp, path);
    Profile pr;
    pr.start = path.front();
    pr.at.push_back(0.0);
    pr.joint.push_back(-1);
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      if (at[k + 1] <= at[k]) continue;
      pr.at.push_back(0.5 * (at[k] + at[k + 1]));
      pr.joint.push_back(k == 0 ? -1 : path[k]);
    }
    pr.at.push_back(1.0);
    pr.joint.push_back(path.back());
    profile_of_segment[static_cast<int>(i)] = static_cast<int>(plan.profiles.size());
    plan.profiles.push_back(std::move(pr));
  }
  auto segment_index = [&](const std::string& from, const std::string& to) {
    for (std::size_t i = 0; i < std::size(kSegments); ++i) {
      if (figure::RoleKey(kSegments[i].from) == from && figure::RoleKey(kSegments[i].to) == to) {
        return static_cast<int>(i);
      }
    }
    return -1;
  };
  for (int j = 0; j < nt; ++j) {
    JointPlan& jp = plan.joints[U(j)];
    if (jp.rule != Rule::kFlexible) continue;
    if (j == tj(Role::kNeck)) {
      jp.anchor = j;
      jp.anchor_next = tj(Role::kHead);
      jp.profile = profile_of_segment.at(segment_index("neck", "head"));
    } else {
      jp.profile = profile_of_segment.at(segment_index(role_of[U(j)], next_of[U(j)]));
    }
  }

  // ---- Alignments ----
  // Hubs: anatomical frames.
  auto pelvis = [&](auto P, auto role) {
    return Frame(P(role(Role::kChest)) - P(role(Role::kHips)),
                 P(role(Role::kRightHip)) - P(role(Role::kLeftHip)));
  };
  auto chest = [&](auto P, auto role) {
    return Frame(P(role(Role::kHead)) - P(role(Role::kChest)),
                 P(role(Role::kRightShoulder)) - P(role(Role::kLeftShoulder)));
  };
  const Mat3 a_hips = pelvis(sP, sj) * pelvis(tP, tj).transpose();
  const Mat3 a_chest = chest(sP, sj) * chest(tP, tj).transpose();
  plan.joints[U(tj(Role::kHips))].align = a_hips;
  plan.joints[U(tj(Role::kChest))].align = a_chest;
  auto swing_on = [](const Mat3& a_p, const Vec3& target_dir, const Vec3& source_dir) {
    return Mat3(rotation::MinimalRotation(a_p * target_dir, source_dir) * a_p);
  };
  for (int j = 0; j < nt; ++j) {
    JointPlan& jp = plan.joints[U(j)];
    const int parent = ts.joint(j).parent;
    const Mat3 a_parent = parent == kNoParent ? a_hips : plan.joints[U(parent)].align;
    const std::optional<Role> role = figure::RoleFromKey(kind_of[U(j)]);
    switch (jp.rule) {
      case Rule::kHub:
        break;
      case Rule::kLimb: {
        const Mat3& a_p = plan.joints[U(tj(*PreviousRole(*role)))].align;
        const Vec3 dt = (tP(jp.anchor_next) - tP(j)).normalized();
        jp.chord = rotation::NormalizedOr(sP(jp.source_next) - sP(jp.source), dt);
        jp.align = swing_on(a_p, dt, jp.chord);
        break;
      }
      case Rule::kEnd: {
        if (*role == Role::kHead) {
          jp.align = a_chest;
        } else if (*role == Role::kLeftWrist || *role == Role::kRightWrist) {
          jp.align = plan.joints[U(tj(*PreviousRole(*role)))].align;
        } else {
          const Mat3& a_p = plan.joints[U(tj(*PreviousRole(*role)))].align;
          const std::optional<Vec3> dt = BoneDirection(ts, tp, j);
          const std::optional<Vec3> ds = BoneDirection(ss, sp, jp.source);
          jp.align = dt && ds ? swing_on(a_p, *dt, C * *ds) : a_p;
        }
        break;
      }
      case Rule::kFlexible:
        jp.align = role_of[U(j)] == "hips" ? Slerp(a_hips, a_chest, jp.share) : a_chest;
        break;
      case Rule::kTwist: {
        const JointPlan& anchor = plan.joints[U(jp.anchor)];
        jp.align = anchor.align;
        jp.chord = anchor.chord;
        break;
      }
      case Rule::kRigid:
        jp.align = plan.joints[U(jp.anchor)].align;
        break;
      case Rule::kPaired: {
        const std::optional<Vec3> dt = BoneDirection(ts, tp, j);
        const std::optional<Vec3> ds = BoneDirection(ss, sp, jp.source);
        jp.align = dt && ds ? swing_on(a_parent, *dt, C * *ds) : a_parent;
        if (parent == kNoParent && j != plan.hips) plan.paired_root = j;
        break;
      }
      case Rule::kKept:
        jp.align = a_parent;
        break;
    }
  }
  // A paired root above the hips is placed with them only when it is not the hips' placer.
  if (plan.paired_root >= 0 && plan.paired_root == plan.placer) plan.paired_root = -1;
  if (plan.paired_root >= 0 && !skeleton::IsAncestor(ts, plan.paired_root, plan.hips)) {
    plan.paired_root = -1;
  }

  // ---- The map ----
  Map& m = plan.map;
  for (int r = 0; r < figure::kNumRoles; ++r) {
    const std::string key(figure::RoleKey(static_cast<Role>(r)));
    m.source_roles.emplace_back(key, ss.joint(plan.source_roles[U(r)]).name);
    m.target_roles.emplace_back(key, ts.joint(plan.target_roles[U(r)]).name);
  }
  m.source_pose = plan.source_ref.record;
  m.target_pose = plan.target_ref.record;
  m.scale_horizontal = plan.s_h;
  m.scale_vertical = plan.s_v;
  std::vector<bool> read(U(ss.size()), false);
  for (int j = 0; j < nt; ++j) {
    const JointPlan& jp = plan.joints[U(j)];
    JointRule r;
    r.target = ts.joint(j).name;
    r.rule = jp.rule;
    switch (jp.rule) {
      case Rule::kHub:
      case Rule::kLimb:
      case Rule::kEnd:
      case Rule::kPaired:
        r.role = kind_of[U(j)];
        r.source = ss.joint(jp.source).name;
        read[U(jp.source)] = true;
        break;
      case Rule::kFlexible:
        if (j == tj(Role::kNeck)) {
          r.role = "neck";
          r.source = ss.joint(sj(Role::kNeck)).name;
          read[U(sj(Role::kNeck))] = true;
          r.next = "head";
        } else {
          r.role = role_of[U(j)];
          r.next = next_of[U(j)];
        }
        r.share = jp.share;
        break;
      case Rule::kTwist:
        r.share = jp.share;
        [[fallthrough]];
      case Rule::kRigid:
        r.role = role_of[U(j)];
        r.next = next_of[U(j)];
        break;
      case Rule::kKept:
        plan.kept.push_back(r.target);
        break;
    }
    m.joints.push_back(std::move(r));
  }
  for (const Profile& pr : plan.profiles) {
    for (int s : pr.joint) {
      if (s >= 0) read[U(s)] = true;
    }
  }
  for (int s = 0; s < ss.size(); ++s) {
    if (!read[U(s)]) plan.unused_source.push_back(ss.joint(s).name);
  }
  return plan;
}

}  // namespace mwarp::retarget::detail
