// Where the tests' files are: the shared mocap corpus (../shared/mocap beside the checkout, read
// in place, never copied into the repository) and the checkout itself. A missing shared clip or
// folder fails the test, loudly (never a skip). Header-only; needs gtest and the definitions of
// the mwarp_test_support target (tests/CMakeLists.txt).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace mwarp::testing {

// The shared mocap folder.
inline std::filesystem::path MocapDir() { return MWARP_SHARED_MOCAP_DIR; }

// A shared clip by file name. ADD_FAILURE()s when it is missing (reading it then throws).
inline std::filesystem::path MocapPath(const std::string& name) {
  std::filesystem::path path = MocapDir() / name;
  if (!std::filesystem::exists(path)) {
    ADD_FAILURE() << "shared mocap clip missing: " << path
                  << " (tests need ../shared/mocap beside the checkout)";
  }
  return path;
}

// A file or folder of the checkout by its path from the top: "data/walk.bvh", "examples/",
// "tests/golden/" (a trailing '/' is kept).
inline std::filesystem::path SourcePath(const std::string& relative) {
  return std::filesystem::path(MWARP_SOURCE_DIR) / relative;
}

// Every *.bvh of the shared folder, sorted. ADD_FAILURE()s and returns nothing when the folder is
// missing.
inline std::vector<std::filesystem::path> AllMocapFiles() {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(MocapDir(), ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".bvh") {
      files.push_back(entry.path());
    }
  }
  if (ec) {
    ADD_FAILURE() << "shared mocap folder missing: " << MocapDir() << " (" << ec.message()
                  << "; tests need ../shared/mocap beside the checkout)";
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace mwarp::testing
