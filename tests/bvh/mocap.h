// Test helpers for the shared mocap corpus (../shared/mocap). Missing files fail the test, loudly.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "bvh/bvh.h"

namespace mwarp::bvh::testing {

inline std::filesystem::path MocapDir() { return MWARP_SHARED_MOCAP_DIR; }

// Every *.bvh in the shared folder, sorted. Empty if the folder is missing (callers assert).
inline std::vector<std::filesystem::path> AllMocapFiles() {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(MocapDir(), ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".bvh") {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Reads and parses a shared clip by file name. ADD_FAILURE()s and rethrows when it is missing.
inline Clip LoadMocap(const std::string& name) {
  const std::filesystem::path path = MocapDir() / name;
  if (!std::filesystem::exists(path)) {
    ADD_FAILURE() << "shared mocap clip missing: " << path
                  << " (tests need ../shared/mocap beside the checkout)";
  }
  return ReadFile(path.string());
}

}  // namespace mwarp::bvh::testing
