// Shared by the edit tests: a clip with its skeleton and detected roles, and a constraint maker.
#pragma once

#include <string>

#include "bvh/bvh.h"
#include "constraints/constraints.h"
#include "roles/roles.h"
#include "skeleton/skeleton.h"

namespace mwarp::edit::testing {

struct Loaded {
  bvh::Clip clip;
  skeleton::Skeleton skeleton;
  roles::RoleMap roles;
  // Reads `path` (a missing file throws IoError, failing the test).
  explicit Loaded(const std::string& path)
      : clip(bvh::ReadFile(path)),
        skeleton(clip, skeleton::DetectPositionPolicy(clip)),
        roles(roles::DetectRoles(skeleton)) {}
};

inline Loaded Walk() { return Loaded(std::string(MWARP_SOURCE_DIR) + "/data/walk.bvh"); }
inline Loaded Shared(const std::string& file) {
  return Loaded(std::string(MWARP_SHARED_MOCAP_DIR) + "/" + file);
}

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

}  // namespace mwarp::edit::testing
