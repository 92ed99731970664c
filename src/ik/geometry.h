// Internal to src/ik: the rotation helpers of core/rotation.h under ik::internal, and the
// two-bone reach bound (not part of ik.h).
#pragma once

#include <algorithm>
#include <cmath>

#include "core/rotation.h"
#include "core/types.h"

namespace mwarp::ik::internal {

using namespace mwarp::rotation;  // NOLINT(google-build-using-namespace): the solvers' vocabulary

// Shortest distance between the ends of two bones of lengths lu and ll whose interior angle is
// at least the angle of cosine cos_min_interior (law of cosines).
inline double MinReach(double lu, double ll, double cos_min_interior) {
  return std::sqrt(std::max(0.0, lu * lu + ll * ll - 2.0 * lu * ll * cos_min_interior));
}

}  // namespace mwarp::ik::internal
