#include "skeleton/skeleton.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/error.h"

namespace mwarp::skeleton {

namespace {

// "(x, y, z)" with %g: for the one-sentence policy reasons.
std::string FormatVec(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", v[0], v[1], v[2]);
  return buf;
}

// Position channels of a bvh joint: index into a frame per axis, -1 where absent.
std::array<int, 3> PositionChannels(const bvh::Joint& j) {
  std::array<int, 3> index{-1, -1, -1};
  for (std::size_t c = 0; c < j.channels.size(); ++c) {
    if (!bvh::IsRotation(j.channels[c])) {
      index[static_cast<std::size_t>(bvh::AxisOf(j.channels[c]))] =
          j.first_channel + static_cast<int>(c);
    }
  }
  return index;
}

bool HasAny(const std::array<int, 3>& index) {
  return index[0] >= 0 || index[1] >= 0 || index[2] >= 0;
}

// Sum over the present axes of (v - offset)^2 - v^2: negative when the values lie nearer to the
// OFFSET than to the origin (the "replace" reading), positive when nearer to the origin ("add").
// Used for non-root joints at frame 0.
double ReplaceMinusAdd(const std::array<int, 3>& index, const Vec3& offset, const Vec3& v) {
  double d = 0.0;
  for (std::size_t a = 0; a < 3; ++a) {
    if (index[a] < 0) continue;
    const double o = offset[static_cast<Eigen::Index>(a)];
    const double x = v[static_cast<Eigen::Index>(a)];
    d += (x - o) * (x - o) - x * x;
  }
  return d;
}

// Right-multiplies r by the rotation of `angle` radians about `axis` (0 = X, 1 = Y, 2 = Z),
// updating the two affected columns in place: R_axis has column a1 = c e_a1 + s e_a2, column a2 =
// -s e_a1 + c e_a2, with a1 = axis + 1, a2 = axis + 2 (mod 3).
inline void RotateColumns(Mat3& r, int axis, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  const int a1 = axis == 2 ? 0 : axis + 1;
  const int a2 = axis == 0 ? 2 : axis - 1;
  const Vec3 u = r.col(a1);
  const Vec3 w = r.col(a2);
  r.col(a1) = c * u + s * w;
  r.col(a2) = c * w - s * u;
}

}  // namespace

PositionPolicy ChoosePolicy(const bvh::Clip& clip, std::optional<PositionMode> forced) {
  return forced ? ForcedPolicy(*forced) : DetectPositionPolicy(clip);
}

PositionPolicy ForcedPolicy(PositionMode mode) {
  PositionPolicy p;
  p.root = mode;
  p.others = mode;
  p.reason = mode == PositionMode::kAdd
                 ? "position channels are added to OFFSET on every joint: forced by "
                   "--position-channels add"
                 : "position channels replace OFFSET on every joint: forced by "
                   "--position-channels replace";
  return p;
}

namespace {

// Whether a root's position channel means sit nearer to its OFFSET than to the origin, weighing
// each axis by its spread over all frames: the evidence of an axis is how much nearer (in squared
// distance) its mean lies to the OFFSET than to the origin, in units of its variance. Travelling
// axes (a walk crossing the room) vary a lot and weigh little; the steady height axis weighs much.
// The floor (1e-3 |OFFSET|)^2 keeps still clips (1 or 2 frames) finite. `mean` and `spread`
// receive the axes' statistics (zero where the root has no channel).
bool RootNearOffset(const bvh::Clip& clip, const bvh::Joint& j, const std::array<int, 3>& index,
                    Vec3* mean, Vec3* spread) {
  double score = 0.0;
  const double floor = 1e-6 * j.offset.squaredNorm();
  for (std::size_t a = 0; a < 3; ++a) {
    if (index[a] < 0) continue;
    const auto e = static_cast<Eigen::Index>(a);
    double sum = 0.0;
    double sum_sq = 0.0;
    for (const double v : bvh::ChannelValues(clip, index[a])) {
      sum += v;
      sum_sq += v * v;
    }
    (*mean)[e] = sum / clip.num_frames;
    const double variance = std::max(0.0, sum_sq / clip.num_frames - (*mean)[e] * (*mean)[e]);
    (*spread)[e] = std::sqrt(variance);
    const double o = j.offset[e];
    score += (((*mean)[e] - o) * ((*mean)[e] - o) - (*mean)[e] * (*mean)[e]) / (variance + floor);
  }
  return score < 0.0;
}

// The roots' reading: replace when every root with position channels and a non-zero OFFSET
// averages nearer to its OFFSET than to the origin, else add; `reason` says why.
PositionMode DetectRootMode(const bvh::Clip& clip, std::string* reason) {
  int roots_with_positions = 0;
  int roots_informative = 0;
  int roots_near_offset = 0;
  std::string example;
  for (const bvh::Joint& j : clip.joints) {
    if (j.parent != kNoParent) continue;
    const auto index = PositionChannels(j);
    if (!HasAny(index)) continue;
    ++roots_with_positions;
    if (j.offset.isZero(0.0) || clip.num_frames == 0) continue;
    ++roots_informative;
    Vec3 mean = Vec3::Zero();
    Vec3 spread = Vec3::Zero();
    if (RootNearOffset(clip, j, index, &mean, &spread)) ++roots_near_offset;
    if (example.empty()) {
      example = "ROOT " + j.name + " has OFFSET " + FormatVec(j.offset) +
                " and its position channels average " + FormatVec(mean) + " (spread " +
                FormatVec(spread) + ") over " + std::to_string(clip.num_frames) + " frames";
    }
  }
  if (roots_with_positions == 0) {
    *reason = "root: no position channels";
  } else if (roots_informative == 0) {
    *reason = "root: position channels added to a zero OFFSET (both readings agree)";
  } else if (roots_near_offset == roots_informative) {
    *reason = "root: position channels replace OFFSET, because " + example +
              ", nearer to the OFFSET than to the origin on the steady axes (absolute "
              "positions; adding would "
              "count the OFFSET twice)";
    return PositionMode::kReplace;
  } else {
    *reason = "root: position channels added to OFFSET (the BVH reading), because " + example +
              ", nearer to the origin than to the OFFSET on the steady axes";
  }
  return PositionMode::kAdd;
}

// Whether the position values of a joint stay, over every frame, within kSteadyShare x
// max(|OFFSET|, |frame-0 values|) of their frame-0 values (skeleton.h: "steady").
bool Steady(const bvh::Clip& clip, const bvh::Joint& j, const std::array<int, 3>& index,
            const Vec3& v0, std::vector<double>* frame) {
  const double tolerance = kSteadyShare * std::max(j.offset.norm(), v0.norm());
  for (int f = 1; f < clip.num_frames; ++f) {
    bvh::DecodeFrame(clip, f, *frame);
    for (std::size_t a = 0; a < 3; ++a) {
      if (index[a] < 0) continue;
      const double v = (*frame)[static_cast<std::size_t>(index[a])];
      if (std::abs(v - v0[static_cast<Eigen::Index>(a)]) > tolerance) return false;
    }
  }
  return true;
}

// One non-root joint's evidence: its frame-0 values and on which side they vote.
struct OthersVote {
  const bvh::Joint* joint = nullptr;
  std::array<int, 3> index{-1, -1, -1};
  Vec3 v0 = Vec3::Zero();
  int vote = 0;  // -1 replace (nearer the OFFSET), +1 add (nearer the origin), 0 none
};

// The other joints' reading (skeleton.h: frame-0 votes; where they disagree, the steady joints'
// majority); `reason` says why.
PositionMode DetectOthersMode(const bvh::Clip& clip, std::string* reason) {
  std::vector<OthersVote> votes;
  int near_offset = 0;
  int near_origin = 0;
  int with_positions = 0;
  std::vector<double> frame;  // decoded when a joint needs it
  for (const bvh::Joint& j : clip.joints) {
    if (j.parent == kNoParent) continue;
    const auto index = PositionChannels(j);
    if (!HasAny(index)) continue;
    ++with_positions;
    if (clip.num_frames == 0) continue;
    if (frame.empty()) {
      frame.resize(static_cast<std::size_t>(clip.num_channels));
      bvh::DecodeFrame(clip, 0, frame);
    }
    OthersVote v;
    v.joint = &j;
    v.index = index;
    for (std::size_t a = 0; a < 3; ++a) {
      if (index[a] >= 0)
        v.v0[static_cast<Eigen::Index>(a)] = frame[static_cast<std::size_t>(index[a])];
    }
    const double d = ReplaceMinusAdd(index, j.offset, v.v0);
    v.vote = d < 0.0 ? -1 : d > 0.0 ? 1 : 0;
    if (v.vote < 0) ++near_offset;
    if (v.vote > 0) ++near_origin;
    votes.push_back(v);
  }
  const std::string counts = std::to_string(near_offset) + " of " + std::to_string(with_positions) +
                             " non-root joints with position channels have frame-0 values nearer "
                             "to their OFFSET than to the origin, " +
                             std::to_string(near_origin) + " nearer to the origin";
  if (with_positions == 0) {
    *reason = "other joints: no position channels";
    return PositionMode::kAdd;
  }
  if (near_offset > 0 && near_origin == 0) {
    *reason = "other joints: position channels replace OFFSET, because " + counts +
              " (adding would double every bone)";
    return PositionMode::kReplace;
  }
  if (near_offset == 0 || near_origin == 0) {
    *reason =
        "other joints: position channels added to OFFSET (the BVH reading), because " + counts;
    return PositionMode::kAdd;
  }
  // The frame-0 votes disagree: the steady joints' majority decides (the moving ones carry motion:
  // their frame-0 values say where the capture started, not how the channels read), all joints'
  // where no steady joint votes.
  int steady_replace = 0;
  int steady_add = 0;
  std::vector<std::string> moving;  // the voters that move, in file order
  for (const OthersVote& v : votes) {
    if (v.vote == 0) continue;
    if (Steady(clip, *v.joint, v.index, v.v0, &frame)) {
      (v.vote < 0 ? steady_replace : steady_add) += 1;
    } else {
      moving.push_back(v.joint->name);
    }
  }
  const bool steady_decide = steady_replace + steady_add > 0;
  const int replace = steady_decide ? steady_replace : near_offset;
  const int add = steady_decide ? steady_add : near_origin;
  std::string moving_list;
  for (std::size_t i = 0; i < moving.size() && i < 3; ++i) {
    moving_list += (i == 0 ? "" : ", ") + moving[i];
  }
  if (moving.size() > 3) moving_list += ", ...";
  std::string vote =
      steady_decide
          ? "; of the " + std::to_string(replace + add) + " whose values stay put over the clip, " +
                std::to_string(replace) + " vote replace and " + std::to_string(add) + " add" +
                (moving.empty() ? std::string()
                                : " (" + std::to_string(moving.size()) +
                                      " move and carry motion, not voting: " + moving_list + ")")
          : "; every voter moves over the clip, so all vote";
  if (replace > add) {
    *reason = "other joints: position channels replace OFFSET, because " + counts + vote +
              ": the majority decides (adding would double every bone)";
    return PositionMode::kReplace;
  }
  *reason = "other joints: position channels added to OFFSET (the BVH reading), because " + counts +
            vote + ": " + (replace == add ? "a tie keeps the BVH reading" : "the majority decides");
  return PositionMode::kAdd;
}

}  // namespace

PositionPolicy DetectPositionPolicy(const bvh::Clip& clip) {
  PositionPolicy policy;
  std::string root_reason;
  std::string others_reason;
  policy.root = DetectRootMode(clip, &root_reason);
  policy.others = DetectOthersMode(clip, &others_reason);
  policy.reason = root_reason + "; " + others_reason + ".";
  return policy;
}

Skeleton::Skeleton(const bvh::Clip& clip, PositionPolicy policy)
    : num_channels_(clip.num_channels), policy_(std::move(policy)) {
  const std::size_t n = clip.joints.size();
  joints_.resize(n);
  fk_.resize(n);
  int channel_count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bvh::Joint& src = clip.joints[i];
    Joint& dst = joints_[i];
    MWARP_ASSERT(src.parent < static_cast<int>(i), "joints must be in file order, parent first");
    dst.name = src.name;
    dst.parent = src.parent;
    if (src.parent != kNoParent) {
      joints_[static_cast<std::size_t>(src.parent)].children.push_back(static_cast<int>(i));
    }
    dst.offset = src.offset;
    dst.has_end_site = src.has_end_site;
    dst.end_site_offset = src.end_site_offset;
    dst.position_channel = PositionChannels(src);
    dst.position_mode = src.parent == kNoParent ? policy_.root : policy_.others;
    for (std::size_t c = 0; c < src.channels.size(); ++c) {
      const int index = src.first_channel + static_cast<int>(c);
      MWARP_ASSERT(index >= 0 && index < num_channels_, "channel index outside the frame");
      if (bvh::IsRotation(src.channels[c])) {
        dst.rotation_channels.push_back({bvh::AxisOf(src.channels[c]), index});
      }
    }
    channel_count += static_cast<int>(src.channels.size());
    if (dst.rotation_channels.size() == 3) {
      EulerOrder order;
      bool seen[3] = {false, false, false};
      bool distinct = true;
      for (std::size_t k = 0; k < 3; ++k) {
        const int axis = dst.rotation_channels[k][0];
        distinct = distinct && !seen[axis];
        seen[axis] = true;
        order.axes[k] = axis;
      }
      if (distinct) dst.euler_order = order;
    }

    // FK data: t = keep .* OFFSET + channel values (keep = 0 on replaced axes).
    FkJoint& fk = fk_[i];
    fk.parent = src.parent;
    fk.offset = src.offset;
    fk.position_channel = dst.position_channel;
    fk.replace = dst.position_mode == PositionMode::kReplace;
    fk.has_positions = HasAny(dst.position_channel);
    fk.rotation_begin = static_cast<int>(fk_rotations_.size());
    fk.rotation_count = static_cast<int>(dst.rotation_channels.size());
    for (const auto& rc : dst.rotation_channels) fk_rotations_.push_back(rc);
  }
  MWARP_ASSERT(channel_count == num_channels_, "clip.num_channels must be the sum of channels");
}

int Skeleton::Find(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Mat3 Skeleton::LocalRotation(int j, std::span<const double> frame) const {
  MWARP_ASSERT(frame.size() >= static_cast<std::size_t>(num_channels_), "frame too short");
  Mat3 r = Mat3::Identity();
  for (const auto& rc : joint(j).rotation_channels) {
    RotateColumns(r, rc[0], frame[static_cast<std::size_t>(rc[1])] * kDegToRad);
  }
  return r;
}

Vec3 Skeleton::LocalTranslation(int j, std::span<const double> frame) const {
  MWARP_ASSERT(frame.size() >= static_cast<std::size_t>(num_channels_), "frame too short");
  const Joint& jt = joint(j);
  Vec3 t = jt.offset;
  for (std::size_t a = 0; a < 3; ++a) {
    const int index = jt.position_channel[a];
    if (index < 0) continue;
    const double v = frame[static_cast<std::size_t>(index)];
    const auto e = static_cast<Eigen::Index>(a);
    t[e] = jt.position_mode == PositionMode::kReplace ? v : t[e] + v;
  }
  return t;
}

void Skeleton::SetLocalRotation(int j, const Mat3& parent_R_joint,
                                std::span<const double> reference, std::span<double> frame) const {
  const Joint& jt = joint(j);
  MWARP_ASSERT(jt.euler_order.has_value(), "SetLocalRotation needs three distinct rotation axes");
  MWARP_ASSERT(reference.size() >= static_cast<std::size_t>(num_channels_) &&
                   frame.size() >= static_cast<std::size_t>(num_channels_),
               "frame too short");
  Vec3 ref_rad;
  for (std::size_t k = 0; k < 3; ++k) {
    ref_rad[static_cast<Eigen::Index>(k)] =
        reference[static_cast<std::size_t>(jt.rotation_channels[k][1])] * kDegToRad;
  }
  const Vec3 angles = MatrixToEulerNearest(*jt.euler_order, parent_R_joint, ref_rad);
  for (std::size_t k = 0; k < 3; ++k) {
    frame[static_cast<std::size_t>(jt.rotation_channels[k][1])] =
        angles[static_cast<Eigen::Index>(k)] * kRadToDeg;
  }
}

void Skeleton::SetLocalTranslation(int j, const Vec3& t, std::span<double> frame) const {
  MWARP_ASSERT(frame.size() >= static_cast<std::size_t>(num_channels_), "frame too short");
  const Joint& jt = joint(j);
  for (std::size_t a = 0; a < 3; ++a) {
    const int index = jt.position_channel[a];
    if (index < 0) continue;
    const auto e = static_cast<Eigen::Index>(a);
    frame[static_cast<std::size_t>(index)] =
        jt.position_mode == PositionMode::kReplace ? t[e] : t[e] - jt.offset[e];
  }
}

// Joint i's world transform from its parent's (already in `pose`).
inline void Skeleton::ComputeJoint(std::size_t i, const double* values, Pose* pose) const {
  Vec3* p_world = pose->p_world.data();
  Mat3* world_R = pose->world_R_joint.data();
  const FkJoint& fk = fk_[i];
  Vec3 t = fk.offset;
  if (fk.has_positions) {
    for (int a = 0; a < 3; ++a) {
      const int index = fk.position_channel[static_cast<std::size_t>(a)];
      if (index < 0) continue;
      t[a] = fk.replace ? values[index] : t[a] + values[index];
    }
  }
  Mat3 r;
  if (fk.parent == kNoParent) {
    p_world[i] = t;
    r.setIdentity();
  } else {
    const auto parent = static_cast<std::size_t>(fk.parent);
    r = world_R[parent];
    p_world[i] = p_world[parent] + r * t;
  }
  const std::array<int, 2>* rc = fk_rotations_.data() + fk.rotation_begin;
  for (int k = 0; k < fk.rotation_count; ++k) {
    const double deg = values[rc[k][1]];
    // Zero is common (CMU's fixed fingers and thumbs) and exactly the identity: skip its sin/cos.
    if (deg == 0.0) continue;
    RotateColumns(r, rc[k][0], deg * kDegToRad);
  }
  world_R[i] = r;
}

void ComputePose(const Skeleton& s, std::span<const double> frame, Pose* pose) {
  s.ComputePoseImpl(frame, pose);
}

void ComputePose(const Skeleton& s, std::span<const double> frame, std::span<const int> joints,
                 Pose* pose) {
  MWARP_ASSERT(frame.size() >= static_cast<std::size_t>(s.num_channels_), "frame too short");
  const std::size_t n = s.fk_.size();
  if (pose->p_world.size() != n) pose->p_world.resize(n);
  if (pose->world_R_joint.size() != n) pose->world_R_joint.resize(n);
  int previous = -1;
  for (int j : joints) {
    MWARP_ASSERT(j > previous && static_cast<std::size_t>(j) < n, "joints not ascending");
    previous = j;
    s.ComputeJoint(static_cast<std::size_t>(j), frame.data(), pose);
  }
}

void Skeleton::ComputePoseImpl(std::span<const double> frame, Pose* pose) const {
  MWARP_ASSERT(frame.size() >= static_cast<std::size_t>(num_channels_), "frame too short");
  const std::size_t n = fk_.size();
  if (pose->p_world.size() != n) pose->p_world.resize(n);
  if (pose->world_R_joint.size() != n) pose->world_R_joint.resize(n);
  for (std::size_t i = 0; i < n; ++i) ComputeJoint(i, frame.data(), pose);
}

}  // namespace mwarp::skeleton
