#include "figure/figure.h"

#include <utility>

namespace mwarp::figure {

namespace {

std::atomic<std::int64_t> figures_built{0};
std::atomic<std::int64_t> anatomies_built{0};
std::atomic<std::int64_t> pose_passes{0};

std::vector<double> ReferenceFrame(const bvh::Clip& clip) {
  std::vector<double> frame(static_cast<std::size_t>(clip.num_channels), 0.0);
  if (clip.num_frames > 0) bvh::DecodeFrame(clip, 0, frame);
  return frame;
}

RoleMap MapRoles(const skeleton::Skeleton& s, const Spec& spec) {
  RoleMap map = DetectRoles(s);
  for (const RoleSource& r : spec.roles) ApplyOverrides(s, r.table, r.source, r.json_path, &map);
  return map;
}

}  // namespace

Figure::Figure(const bvh::Clip& clip, const Spec& spec)
    : clip_(&clip),
      skeleton_(clip, skeleton::ChoosePolicy(clip, spec.position_channels)),
      roles_(MapRoles(skeleton_, spec)),
      limits_(spec.limits) {
  Init();
}

Figure::Figure(const bvh::Clip& clip, skeleton::Skeleton skeleton, const RoleMap& roles,
               const JointLimits& limits)
    : clip_(&clip), skeleton_(std::move(skeleton)), roles_(roles), limits_(limits) {
  Init();
}

Figure::~Figure() = default;

void Figure::Init() {
  reference_ = ReferenceFrame(*clip_);
  if (clip_->num_frames > 0) measures_ = Measure(skeleton_, roles_, reference_);
  figures_built.fetch_add(1, std::memory_order_relaxed);
}

const Anatomy& Figure::anatomy() const {
  std::call_once(anatomy_once_, [this] {
    const bvh::Clip& clip = *clip_;
    const std::size_t nc = static_cast<std::size_t>(clip.num_channels);
    const std::vector<int> frames = HingeSampleFrames(clip.num_frames);
    std::vector<double> motion(frames.size() * nc);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      bvh::DecodeFrame(clip, frames[i], std::span<double>(motion).subspan(i * nc, nc));
    }
    anatomy_ = std::make_unique<const Anatomy>(skeleton_, roles_, reference_, motion);
    anatomies_built.fetch_add(1, std::memory_order_relaxed);
  });
  return *anatomy_;
}

const std::vector<skeleton::Pose>& Figure::CapturedPoses() const {
  std::call_once(poses_once_, [this] {
    const bvh::Clip& clip = *clip_;
    poses_.resize(static_cast<std::size_t>(clip.num_frames));
    std::vector<double> frame(static_cast<std::size_t>(clip.num_channels));
    for (int f = 0; f < clip.num_frames; ++f) {
      std::span<const double> values;
      if (clip.decoded) {
        values = clip.Frame(f);
      } else {
        bvh::DecodeFrame(clip, f, frame);
        values = frame;
      }
      skeleton::ComputePose(skeleton_, values, &poses_[static_cast<std::size_t>(f)]);
    }
    pose_passes.fetch_add(1, std::memory_order_relaxed);
  });
  return poses_;
}

std::int64_t Figure::FiguresBuilt() { return figures_built.load(); }
std::int64_t Figure::AnatomiesBuilt() { return anatomies_built.load(); }
std::int64_t Figure::PosePassesComputed() { return pose_passes.load(); }

}  // namespace mwarp::figure
