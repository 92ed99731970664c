// Layer 6 of edit.h: the changed values rounded to the decimals they are written with.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "edit/pipeline.h"

namespace mwarp::edit::internal {

using constraints::Constraint;

// The written numbers (EditOptions::numbers). kInput: every changed value of a frame is rounded
// to the decimals of its line (bvh::LineDecimals), so the report measures what the file will
// hold; a constrained frame where that rounding would make a met constraint unmet takes one
// more decimal at a time (up to 17, then shortest, the exact value). The decimals are kept for
// the writer (decimals_).
void Pipeline::RoundToInput() {
  if (options_.numbers != NumberFormat::kInput) return;
  std::map<std::int64_t, std::vector<const Constraint*>> keys;
  for (const Constraint& c : set_.constraints) keys[c.frame].push_back(&c);
  skeleton::Pose pose;
  const figure::BodyMeasures& body = figure_.measures();
  std::vector<double> exact(nc_);
  for (const std::int64_t f : ChangedFrames()) {
    int d = bvh::LineDecimals(clip_, static_cast<int>(f));
    const std::span<double> now = Current(f);
    const std::span<const double> was = Original(f);
    std::copy(now.begin(), now.end(), exact.begin());
    const auto it = keys.find(f);
    std::vector<bool> met;  // the frame's constraints, met by the exact values
    if (it != keys.end()) {
      for (const Constraint* c : it->second) met.push_back(Evaluate(*c, exact, &pose, body).met);
    }
    for (; d != bvh::kShortest; d = d < 17 ? d + 1 : bvh::kShortest) {
      for (std::size_t c = 0; c < nc_; ++c) {
        now[c] = SameBits(exact[c], was[c]) ? was[c] : bvh::RoundToDecimals(exact[c], d);
      }
      bool kept = true;
      for (std::size_t i = 0; kept && i < met.size(); ++i) {
        kept = !met[i] || Evaluate(*it->second[i], now, &pose, body).met;
      }
      if (kept) break;
    }
    if (d == bvh::kShortest) std::copy(exact.begin(), exact.end(), now.begin());
    decimals_[f] = d;
  }
}

}  // namespace mwarp::edit::internal
