// Constraints built by hand for the tests. Header-only; a target that includes it links
// mwarp::constraints.
#pragma once

#include "constraints/constraints.h"

namespace mwarp::testing {

inline constraints::Constraint MakeConstraint(int index, int frame, constraints::Effector e,
                                              const Vec3& target, bool offset, int k) {
  constraints::Constraint c;
  c.index = index;
  c.frame = frame;
  c.effector = e;
  c.target = target;
  c.is_offset = offset;
  c.k = k;
  return c;
}

}  // namespace mwarp::testing
