// The human clips of ../shared/mocap with their anatomy, loaded once per test binary. A missing
// folder or a clip that no longer parses is a test failure (never a skip). Header-only; a target
// that includes it links mwarp::ik (and mwarp::bvh).
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "figure/anatomy.h"
#include "figure/figure.h"
#include "figure/roles.h"
#include "load/load.h"
#include "skeleton/skeleton.h"
#include "support/paths.h"

namespace mwarp::testing {

struct LoadedClip {
  std::string name;  // file name
  bvh::Clip clip;
  std::unique_ptr<skeleton::Skeleton> skeleton;
  figure::RoleMap roles;
  // The clip's figure (skeleton, roles, built-in limits), and its anatomy (hinges measured on the
  // clip's motion).
  std::unique_ptr<const figure::Figure> figure;
  const figure::Anatomy* anatomy = nullptr;
};

// Every clip whose detected roles cover both arm chains (chest, collars, shoulders, elbows,
// wrists), sorted by name. The pybvh parser fixtures without arms are the only clips expected to
// be left out.
inline const std::vector<LoadedClip>& HumanClips() {
  static const std::vector<LoadedClip> clips = [] {
    std::vector<LoadedClip> out;
    using figure::Role;
    for (const std::filesystem::path& p : AllMocapFiles()) {
      LoadedClip c;
      c.name = p.filename().string();
      c.clip = load::ReadClip(p.string());
      c.skeleton =
          std::make_unique<skeleton::Skeleton>(c.clip, skeleton::DetectPositionPolicy(c.clip));
      c.roles = figure::DetectRoles(*c.skeleton);
      bool arms = true;
      for (Role r : {Role::kChest, Role::kLeftCollar, Role::kLeftShoulder, Role::kLeftElbow,
                     Role::kLeftWrist, Role::kRightCollar, Role::kRightShoulder, Role::kRightElbow,
                     Role::kRightWrist}) {
        arms = arms && c.roles[r] >= 0;
      }
      if (!arms) continue;
      out.push_back(std::move(c));
    }
    // The figures point at their clips: built once the clips stay where they are.
    for (LoadedClip& c : out) {
      c.figure = std::make_unique<const figure::Figure>(c.clip, *c.skeleton, c.roles);
      c.anatomy = &c.figure->anatomy();
    }
    return out;
  }();
  return clips;
}

// 25 of the 27 clips in ../shared/mocap (SOURCES.md) are human figures with arms (all but the
// two synthetic pybvh fixtures); the count guards against silently testing fewer.
inline constexpr std::size_t kExpectedHumanClips = 25;

}  // namespace mwarp::testing
