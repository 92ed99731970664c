// Every seed and every committed crasher of the fuzz harnesses runs through its target (a crash
// or broken property aborts the test). A new crasher found by scripts/fuzz.sh is minimised
// (fuzz_<harness> -minimize_crash=1) and committed to tests/fuzz/regressions/<harness>/.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz/targets.h"
#include "io/io.h"

namespace mwarp::fuzz {
namespace {

using Target = int (*)(const std::uint8_t*, std::size_t);

// The files of one folder, sorted (deterministic order).
std::vector<std::filesystem::path> FilesIn(const std::string& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename() != ".gitkeep") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Runs `target` on every file; returns how many ran.
int Replay(const std::string& harness, Target target, const std::string& kind) {
  int n = 0;
  for (const auto& path : FilesIn(std::string(MWARP_FUZZ_DIR) + "/" + kind + "/" + harness)) {
    SCOPED_TRACE(path.string());
    const std::string bytes = io::ReadWholeFile(path.string());
    EXPECT_EQ(target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
    ++n;
  }
  return n;
}

TEST(FuzzReplay, BvhSeeds) { EXPECT_GE(Replay("bvh", FuzzBvh, "corpus"), 10); }
TEST(FuzzReplay, ConstraintSeeds) {
  EXPECT_GE(Replay("constraints", FuzzConstraints, "corpus"), 10);
}
TEST(FuzzReplay, EditSeeds) { EXPECT_GE(Replay("edit", FuzzEdit, "corpus"), 5); }
TEST(FuzzReplay, BvhRegressions) { Replay("bvh", FuzzBvh, "regressions"); }
TEST(FuzzReplay, ConstraintRegressions) { Replay("constraints", FuzzConstraints, "regressions"); }
// Found while building the catalogue: a goal at 1e308 overflowed the arm solver into NaN
// (assertion in warp/windows.cc) and a root moved by 1e308 reached the writer as Inf.
TEST(FuzzReplay, EditRegressions) { EXPECT_GE(Replay("edit", FuzzEdit, "regressions"), 2); }

}  // namespace
}  // namespace mwarp::fuzz
