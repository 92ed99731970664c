// The transfer of one frame (plan.h TransferFrame) and the resampling of a clip (Resample).
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/euler.h"
#include "core/rotation.h"
#include "retarget/plan.h"

namespace mwarp::retarget::detail {

namespace {

Mat3 Slerp(const Mat3& a, const Mat3& b, double t) {
  return Quat(a).slerp(t, Quat(b)).toRotationMatrix();
}

// G(c) of a profile at one frame: the source bones' rotations relative to the segment's first
// joint, interpolated at c (retarget.h, between, flexible). `delta` holds the source's changes.
Mat3 Bend(const Profile& pr, const std::vector<Mat3>& delta, double c) {
  auto sample = [&](std::size_t i) {
    return pr.joint[i] < 0 ? Mat3::Identity()
                           : Mat3(delta[U(pr.start)].transpose() * delta[U(pr.joint[i])]);
  };
  std::size_t i = 0;
  while (i + 2 < pr.at.size() && pr.at[i + 1] <= c) ++i;
  const double a = pr.at[i], b = pr.at[i + 1];
  const double t = b > a ? std::clamp((c - a) / (b - a), 0.0, 1.0) : 1.0;
  if (t == 0.0) return sample(i);
  if (t == 1.0) return sample(i + 1);
  return Slerp(sample(i), sample(i + 1), t);
}

}  // namespace

void TransferFrame(const Plan& plan, const figure::Figure& source, const figure::Figure& target,
                   const skeleton::Pose& source_pose, std::span<const double> source_values,
                   std::span<const double> reference, std::span<double> out) {
  const skeleton::Skeleton& ss = source.skeleton();
  const skeleton::Skeleton& ts = target.skeleton();
  const int ns = ss.size(), nt = ts.size();
  const Mat3& C = plan.axes;
  const skeleton::Pose& sref = plan.source_ref.pose;
  const skeleton::Pose& tref = plan.target_ref.pose;

  // The source's changes from its reference pose, in target axes.
  std::vector<Mat3> delta(U(ns));
  for (int s = 0; s < ns; ++s) {
    delta[U(s)] =
        C * source_pose.world_R_joint[U(s)] * sref.world_R_joint[U(s)].transpose() * C.transpose();
  }
  // E_k: first every joint but the twist joints, then those (they read their two roles').
  std::vector<Mat3> e(U(nt), Mat3::Identity());
  std::vector<bool> driven(U(nt), false);
  for (int k = 0; k < nt; ++k) {
    const JointPlan& jp = plan.joints[U(k)];
    switch (jp.rule) {
      case Rule::kHub:
      case Rule::kEnd:
      case Rule::kPaired:
        e[U(k)] = delta[U(jp.source)];
        break;
      case Rule::kLimb: {
        const Vec3 now =
            C * (source_pose.p_world[U(jp.source_next)] - source_pose.p_world[U(jp.source)]);
        const Mat3& d = delta[U(jp.source)];
        e[U(k)] = now.norm() > rotation::kTiny
                      ? Mat3(rotation::MinimalRotation(d * jp.chord, now) * d)
                      : d;
        break;
      }
      case Rule::kFlexible: {
        const Profile& pr = plan.profiles[U(jp.profile)];
        e[U(k)] = delta[U(pr.start)] * Bend(pr, delta, jp.share);
        break;
      }
      case Rule::kRigid:
        e[U(k)] = delta[U(plan.joints[U(jp.anchor)].source)];
        break;
      case Rule::kTwist:
      case Rule::kKept:
        continue;
    }
    driven[U(k)] = true;
  }
  for (int k = 0; k < nt; ++k) {
    const JointPlan& jp = plan.joints[U(k)];
    if (jp.rule != Rule::kTwist) continue;
    const Mat3& ea = e[U(jp.anchor)];
    const double tau = rotation::TwistAbout(ea.transpose() * e[U(jp.anchor_next)], jp.chord);
    e[U(k)] = ea * Eigen::AngleAxisd(jp.share * tau, jp.chord).toRotationMatrix();
    driven[U(k)] = true;
  }

  // Local values in file order, on the rotations actually written above each joint.
  const std::span<const double> euler_reference = plan.same_skeleton ? source_values : reference;
  std::vector<Mat3> world(U(nt));
  std::vector<Vec3> at(U(nt));
  auto place = [&](int k) {
    const int p = ts.joint(k).parent;
    const Mat3 local = ts.LocalRotation(k, out);
    const Vec3 t = ts.LocalTranslation(k, out);
    world[U(k)] = p == kNoParent ? local : Mat3(world[U(p)] * local);
    at[U(k)] = p == kNoParent ? t : Vec3(at[U(p)] + world[U(p)] * t);
  };
  for (int k = 0; k < nt; ++k) {
    const JointPlan& jp = plan.joints[U(k)];
    const int p = ts.joint(k).parent;
    if (driven[U(k)] && jp.settable) {
      const Mat3 want = e[U(k)] * jp.align * tref.world_R_joint[U(k)];
      const Mat3 local = p == kNoParent ? want : Mat3(world[U(p)].transpose() * want);
      ts.SetLocalRotation(k, local, euler_reference, out);
    }
    if (k == plan.paired_root) {
      const Vec3 want = ToTarget(plan, source_pose.p_world[U(jp.source)]);
      ts.SetLocalTranslation(k, want, out);
    }
    place(k);
  }
  // The hips: their hip joints' midpoint where the source's, scaled, is.
  if (plan.placer >= 0) {
    const Vec3 mid = 0.5 * (source_pose.p_world[U(plan.source_left_hip)] +
                            source_pose.p_world[U(plan.source_right_hip)]);
    const Vec3 want = ToTarget(plan, mid) - world[U(plan.hips)] * plan.hips_mid_local;
    const Vec3 shift = want - at[U(plan.hips)];
    const int p = ts.joint(plan.placer).parent;
    const Vec3 local_shift = p == kNoParent ? shift : Vec3(world[U(p)].transpose() * shift);
    ts.SetLocalTranslation(plan.placer, ts.LocalTranslation(plan.placer, out) + local_shift, out);
  }
  if (plan.same_skeleton) {
    for (std::size_t c = 0; c < out.size(); ++c) {
      if (std::abs(out[c] - source_values[c]) <= kSameValue) out[c] = source_values[c];
    }
  }
}

std::vector<double> Resample(const skeleton::Skeleton& s, const bvh::Clip& clip,
                             double frame_time) {
  const int n = clip.num_frames;
  const std::size_t nc = U(clip.num_channels);
  const double duration = (n - 1) * clip.frame_time;
  const int m = static_cast<int>(std::floor(duration / frame_time + 1e-9)) + 1;
  std::vector<double> out(U(m) * nc);
  std::vector<double> a(nc), b(nc);
  for (int i = 0; i < m; ++i) {
    const double x = std::min(i * frame_time / clip.frame_time, static_cast<double>(n - 1));
    const int f = std::min(static_cast<int>(std::floor(x)), std::max(n - 2, 0));
    const double u = n > 1 ? std::clamp(x - f, 0.0, 1.0) : 0.0;
    bvh::DecodeFrame(clip, f, a);
    bvh::DecodeFrame(clip, std::min(f + 1, n - 1), b);
    const std::span<double> row(out.data() + U(i) * nc, nc);
    for (std::size_t c = 0; c < nc; ++c) row[c] = (1 - u) * a[c] + u * b[c];
    for (int j = 0; j < s.size(); ++j) {
      if (!s.joint(j).euler_order) continue;
      const Mat3 r = Slerp(s.LocalRotation(j, a), s.LocalRotation(j, b), u);
      s.SetLocalRotation(j, r, a, row);
    }
  }
  return out;
}

}  // namespace mwarp::retarget::detail
