// Clips loaded for the tests: a shared clip by name, and a clip (shared or the project's
// data/walk.bvh) with its skeleton and detected roles. Header-only; a target that includes it
// links mwarp::bvh, mwarp::skeleton and mwarp::figure.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "bvh/bvh.h"
#include "figure/figure.h"
#include "figure/roles.h"
#include "load/load.h"
#include "skeleton/skeleton.h"
#include "support/paths.h"

namespace mwarp::testing {

// Reads and parses a shared clip by file name. ADD_FAILURE()s and throws when it is missing.
inline bvh::Clip LoadMocap(const std::string& name) {
  return load::ReadClip(MocapPath(name).string());
}

struct Loaded {
  bvh::Clip clip;
  skeleton::Skeleton skeleton;
  figure::RoleMap roles;
  figure::Figure figure;  // of `clip`, with `skeleton`, `roles` and the built-in limits
  // Reads `path` (a missing file throws IoError, failing the test).
  explicit Loaded(const std::string& path)
      : clip(load::ReadClip(path)),
        skeleton(clip, skeleton::DetectPositionPolicy(clip)),
        roles(figure::DetectRoles(skeleton)),
        figure(clip, skeleton, roles) {}
  // The figure points at the clip: a Loaded stays where it is made (Walk() and Shared() return
  // it by guaranteed copy elision).
  Loaded(const Loaded&) = delete;
  Loaded& operator=(const Loaded&) = delete;
};

// The clip at `path`, read lazily (bvh::Decode::kLazy, as `mwarp edit` reads) once per test
// binary and kept: a request can point at it (edit::Request::clip) from any thread.
inline const bvh::Clip& ClipAt(const std::string& path) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<const bvh::Clip>> clips;
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<const bvh::Clip>& c = clips[path];
  if (!c) c = std::make_unique<const bvh::Clip>(load::ReadClip(path, bvh::Decode::kLazy));
  return *c;
}

// The project's data/walk.bvh.
inline Loaded Walk() { return Loaded(SourcePath("data/walk.bvh").string()); }
// A shared clip by file name (ADD_FAILURE()s first when it is missing).
inline Loaded Shared(const std::string& file) { return Loaded(MocapPath(file).string()); }

}  // namespace mwarp::testing
