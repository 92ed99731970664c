// What every layer of the pipeline uses (pipeline.h): the changed frames and the result's values,
// the report's constraint records, the chain solvers, the fits of the displacement tracks, and
// the span a point may fade over.
#include "edit/pipeline.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "warp/warp.h"

namespace mwarp::edit::internal {

using constraints::Chain;
using constraints::Constraint;

// The frames some layer changed, ascending (those the store holds whose values differ).
std::vector<std::int64_t> Pipeline::ChangedFrames() {
  std::vector<std::int64_t> out;
  for (const std::int64_t f : store_.Frames()) {
    const std::span<const double> a = Original(f);
    const std::span<double> b = Current(f);
    for (std::size_t c = 0; c < nc_; ++c) {
      if (!SameBits(a[c], b[c])) {
        out.push_back(f);
        break;
      }
    }
  }
  return out;
}

// The edited values: the changed frames' rows, and every frame's when asked for.
void Pipeline::Results() {
  const std::vector<std::int64_t> changed = ChangedFrames();
  result_.changes.frames.reserve(changed.size());
  result_.changes.rows.reserve(changed.size() * nc_);
  result_.changes.original.reserve(changed.size() * nc_);
  if (!decimals_.empty()) result_.changes.decimals.reserve(changed.size());
  for (const std::int64_t f : changed) {
    result_.changes.frames.push_back(static_cast<int>(f));
    if (const auto d = decimals_.find(f); d != decimals_.end()) {
      result_.changes.decimals.push_back(d->second);
    } else if (!decimals_.empty()) {
      result_.changes.decimals.push_back(bvh::kShortest);
    }
    const std::span<double> row = Current(f);
    result_.changes.rows.insert(result_.changes.rows.end(), row.begin(), row.end());
    const std::span<const double> was = Original(f);
    result_.changes.original.insert(result_.changes.original.end(), was.begin(), was.end());
  }
  if (!options_.full_values) return;
  result_.values.resize(static_cast<std::size_t>(nf_) * nc_);
  for (std::int64_t f = 0; f < nf_; ++f) {
    bvh::DecodeFrame(
        clip_, static_cast<int>(f),
        std::span<double>(result_.values).subspan(static_cast<std::size_t>(f) * nc_, nc_));
  }
  for (std::size_t i = 0; i < changed.size(); ++i) {
    std::copy_n(result_.changes.rows.begin() + static_cast<std::ptrdiff_t>(i * nc_), nc_,
                result_.values.begin() +
                    static_cast<std::ptrdiff_t>(static_cast<std::size_t>(changed[i]) * nc_));
  }
}

report::ConstraintRecord& Pipeline::Record(const Constraint& c) {
  report::ConstraintRecord& r =
      result_.report.constraint_records[static_cast<std::size_t>(c.index)];
  r.index = c.index;
  r.frame = c.frame;
  r.k = c.k;
  r.window_first = static_cast<int>(std::max<std::int64_t>(0, std::int64_t{c.frame} - c.k));
  r.window_last = static_cast<int>(std::min<std::int64_t>(nf_ - 1, std::int64_t{c.frame} + c.k));
  r.effector = std::string(constraints::EffectorName(c.effector));
  return r;
}

const ik::ArmSolver& Pipeline::Arm(figure::Side s) {
  auto& p = arms_[figure::SideIndex(s)];
  if (!p) p = std::make_unique<ik::ArmSolver>(figure_, s);
  return *p;
}

const ik::LegSolver& Pipeline::Leg(figure::Side s) {
  auto& p = legs_[figure::SideIndex(s)];
  if (!p) p = std::make_unique<ik::LegSolver>(figure_, s);
  return *p;
}

const ik::HeadSolver& Pipeline::Head() {
  if (!head_) head_ = std::make_unique<ik::HeadSolver>(figure_);
  return *head_;
}

std::vector<int> Pipeline::ChainJoints(const Constraint& c) {
  auto joints = [](const auto& chain) { return std::vector<int>(chain.begin(), chain.end()); };
  switch (ChainOf(c.effector)) {
    case Chain::kArm:
      return joints(Arm(SideOf(c.effector)).chain());
    case Chain::kLeg:
      return joints(Leg(SideOf(c.effector)).chain());
    case Chain::kHead:
      return joints(Head().chain());
    case Chain::kRoot:
      break;
  }
  MWARP_ASSERT(false, "root constraints have no chain");
  return {};
}

// Fits a track's points and writes base + displacement into the current values (base: the
// original, or `base` for a position channel on top of another layer); frames the previous fit
// wrote and this one does not go back to the base. A rotation track writes each frame's rotation
// original x exp(d) in the joint's channel order, on the branch and wraps of the frame before
// (moved as the capture moves), so its channels follow the capture's own continuity.
void Pipeline::Fit(Track* t, const std::map<std::int64_t, double>* base) {
  const std::vector<std::size_t> channels = TrackChannels(*t);
  // Back to the base first: this fit's windows may be narrower than the last one's.
  for (const auto& [a, b] : t->written) {
    for (std::int64_t f = a; f <= b; ++f) {
      for (std::size_t c : channels) Value(f, c) = BaseAt(base, f, c);
    }
  }
  t->written.clear();
  if (t->points.empty()) return;
  const std::vector<warp::ChannelDisplacement> d = FitComponents(*t);
  // Every component has the same points, so the same windows: the first one's say where to write.
  for (const warp::WindowGroup& g : d[0].groups) {
    t->written.emplace_back(g.first, g.last);
    for (std::int64_t f = g.first; f <= g.last; ++f) {
      const std::size_t i = static_cast<std::size_t>(f);
      if (t->joint < 0) {
        const double delta = d[0].per_frame[i];
        // Adding +0.0 would turn a -0.0 into +0.0: only real changes touch a value.
        Value(f, t->channel) =
            delta != 0.0 ? BaseAt(base, f, t->channel) + delta : BaseAt(base, f, t->channel);
        continue;
      }
      const Vec3 v(d[0].per_frame[i], d[1].per_frame[i], d[2].per_frame[i]);
      if (v.isZero(0.0)) continue;  // the original values, bit for bit
      WriteRotation(t->joint, channels, v, f, /*follows=*/f > g.first);
    }
  }
}

// The channels a track writes: a rotation track its joint's rotation channels (in CHANNELS
// order), a position track its one channel.
std::vector<std::size_t> Pipeline::TrackChannels(const Track& t) const {
  std::vector<std::size_t> channels;
  if (t.joint >= 0) {
    for (const auto& [axis, ch] : skeleton_.joint(t.joint).rotation_channels) {
      (void)axis;
      channels.push_back(static_cast<std::size_t>(ch));
    }
  } else {
    channels.push_back(t.channel);
  }
  return channels;
}

// What a displacement adds to at frame f, channel c: `base`'s value where it has one, else the
// original's.
double Pipeline::BaseAt(const std::map<std::int64_t, double>* base, std::int64_t f, std::size_t c) {
  if (base) {
    if (const auto it = base->find(f); it != base->end()) return it->second;
  }
  return Original(f)[c];
}

// The track's curves, one per component (three for a rotation vector, one for a position), each
// fitted to the same points; the report keeps the worst fit of the edit.
std::vector<warp::ChannelDisplacement> Pipeline::FitComponents(const Track& t) {
  const int components = t.joint >= 0 ? 3 : 1;
  std::vector<warp::ChannelDisplacement> d;
  for (int k = 0; k < components; ++k) {
    std::vector<warp::WindowedPoint> pts;
    pts.reserve(t.points.size());
    for (const auto& [f, p] : t.points) pts.push_back({f, p.d[k], p.radius});
    d.push_back(warp::FitChannelDisplacement(pts, nf_, options_.fit));
    report::Report& rep = result_.report;
    rep.max_fit_levels = std::max(rep.max_fit_levels, d.back().max_levels);
    rep.max_fit_residual = std::max(rep.max_fit_residual, d.back().max_residual);
    rep.fit_tolerance_met = rep.fit_tolerance_met && d.back().tolerance_met;
  }
  return d;
}

// Writes joint j's rotation original x exp(v) at frame f. Its Euler branch and wraps are those of
// a reference frame: the original, or, when f `follows` a frame this fit wrote, that frame's
// written values moved as the capture moves from it to f.
void Pipeline::WriteRotation(int joint, const std::vector<std::size_t>& channels, const Vec3& v,
                             std::int64_t f, bool follows) {
  const std::span<const double> orig = Original(f);
  std::vector<double>& ref = reference_;
  ref.assign(orig.begin(), orig.end());
  if (follows) {
    const std::span<const double> prev_orig = Original(f - 1);
    for (std::size_t c : channels) ref[c] = Value(f - 1, c) + (orig[c] - prev_orig[c]);
  }
  skeleton_.SetLocalRotation(joint, skeleton_.LocalRotation(joint, orig) * Exp(v), ref, Current(f));
}

// The displacement point that gives joint j the rotation it has in `frame` (rotation tracks).
Track::Point Pipeline::RotationPoint(int j, std::span<const double> frame, std::int64_t f,
                                     int radius) {
  const Mat3 now = skeleton_.LocalRotation(j, frame);
  const Mat3 orig = skeleton_.LocalRotation(j, Original(f));
  return {Log(orig.transpose() * now), radius};
}

Track& Pipeline::RotationTrack(int joint) {
  Track& t = chains_[joint];
  t.joint = joint;
  return t;
}

// The widest radius a point at frame m may have so that its window stays inside the union of
// the windows of `constraints` (the frames those constraints may change anyway). A joint that
// only some keys of a chain move (the collar and chest reaching, the hips bringing a foot into
// reach) then fades in and out over the chain's whole span, as one smooth displacement, instead
// of within the few frames of the keys that needed it.
int Pipeline::SpanRadius(int m, int k, const std::vector<const Constraint*>& constraints) const {
  std::vector<std::pair<std::int64_t, std::int64_t>> w;
  for (const Constraint* c : constraints) {
    w.emplace_back(std::max<std::int64_t>(0, c->frame - c->k),
                   std::min<std::int64_t>(nf_ - 1, std::int64_t{c->frame} + c->k));
  }
  std::sort(w.begin(), w.end());
  std::int64_t first = -1, last = -2;
  for (const auto& [a, b] : w) {
    if (a > last + 1) {
      if (first <= m && m <= last) break;
      first = a;
      last = b;
    } else {
      last = std::max(last, b);
    }
  }
  if (!(first <= m && m <= last)) return k;
  return std::max<int>(k, static_cast<int>(std::min(m - first, last - m)));
}

}  // namespace mwarp::edit::internal
