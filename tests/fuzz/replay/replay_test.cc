// Every seed and every committed crasher of the fuzz harnesses runs through its target (a crash
// or broken property aborts the test). A new crasher found by scripts/fuzz.sh is minimised
// (fuzz_<harness> -minimize_crash=1) and committed to tests/fuzz/regressions/<harness>/.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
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

// Runs `target` on every file; returns how many ran. With `max_seconds`, each run must end within
// it (the large-input harness: a reader quadratic in its input takes minutes on these files).
int Replay(const std::string& harness, Target target, const std::string& kind,
           double max_seconds = 0) {
  int n = 0;
  for (const auto& path : FilesIn(std::string(MWARP_FUZZ_DIR) + "/" + kind + "/" + harness)) {
    SCOPED_TRACE(path.string());
    const std::string bytes = io::ReadWholeFile(path.string());
    const auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (max_seconds > 0) {
      EXPECT_LT(seconds, max_seconds);
    }
    ++n;
  }
  return n;
}

TEST(FuzzReplay, BvhSeeds) { EXPECT_GE(Replay("bvh", FuzzBvh, "corpus"), 10); }
TEST(FuzzReplay, ConstraintSeeds) {
  EXPECT_GE(Replay("constraints", FuzzConstraints, "corpus"), 10);
}
TEST(FuzzReplay, EditSeeds) { EXPECT_GE(Replay("edit", FuzzEdit, "corpus"), 5); }
TEST(FuzzReplay, HeightMapSeeds) { EXPECT_GE(Replay("heightmap", FuzzHeightMap, "corpus"), 10); }
TEST(FuzzReplay, ManifestSeeds) { EXPECT_GE(Replay("manifest", FuzzManifest, "corpus"), 10); }
TEST(FuzzReplay, JsonSeeds) { EXPECT_GE(Replay("json", FuzzJson, "corpus"), 10); }
// Inputs expanded to up to 4 MiB: a linear reader takes well under a second even under
// AddressSanitizer; 10 s is the per-input limit of scripts/fuzz.sh's large-input run, doubled.
TEST(FuzzReplay, JsonLargeSeeds) {
  EXPECT_GE(Replay("json_large", FuzzJsonLarge, "corpus", 10), 10);
}
// The old reader's quadratic cases (minutes each): 4 MiB of empty objects, of constraints, and of
// nested arrays.
TEST(FuzzReplay, JsonLargeRegressions) {
  EXPECT_GE(Replay("json_large", FuzzJsonLarge, "regressions", 10), 3);
}
// ExpandLarge's shapes (targets.h), on a target size of 32 KiB (control bits 2-4 = 0).
std::string Repeat(const std::string& s, std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) out += s;
  return out;
}

TEST(FuzzExpandLarge, RepeatsNestsAndNumbers) {
  auto expand = [](std::uint8_t control, const std::vector<std::string>& pieces) {
    std::string bytes(1, static_cast<char>(control));
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      if (i > 0) bytes += '\0';
      bytes += pieces[i];
    }
    return ExpandLarge(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  };
  const std::size_t target = 32768;
  // 0: A B^n C with n = target / |B|.
  std::string expected = "[";
  expected += Repeat("{},", target / 3);
  expected += "{}]";
  EXPECT_EQ(expand(0, {"[", "{},", "{}]"}), expected);
  // 1: A^n B C^n with n = target / (|A| + |C|).
  expected = std::string(target / 2, '[');
  expected += '1';
  expected += std::string(target / 2, ']');
  EXPECT_EQ(expand(1, {"[", "1", "]"}), expected);
  // 2: copies of B joined by ',', '#' replaced by the index, up to the target size.
  const std::string numbered = expand(2, {"{", "\"k#\": #", "}"});
  EXPECT_EQ(numbered.substr(0, 21), "{\"k0\": 0,\"k1\": 1,\"k2\"");
  EXPECT_EQ(numbered.back(), '}');
  EXPECT_GE(numbered.size(), target);
  EXPECT_LT(numbered.size(), target + 32);
  // 3: A (B C)^n.
  expected = "x";
  expected += Repeat("abc", target / 3);
  EXPECT_EQ(expand(3, {"x", "ab", "c"}), expected);
  // Bits 2-4 scale the target: 32 KiB << k, up to 4 MiB.
  EXPECT_EQ(expand(0 | (7 << 2), {"", "ab", ""}).size(), std::size_t{4} << 20);
  EXPECT_EQ(expand(0 | (3 << 2), {"", "ab", ""}).size(), target << 3);
  EXPECT_EQ(expand(0, {"only A"}), "only A");
  EXPECT_EQ(ExpandLarge(nullptr, 0), "");
}

TEST(FuzzReplay, BvhRegressions) { Replay("bvh", FuzzBvh, "regressions"); }
TEST(FuzzReplay, ConstraintRegressions) { Replay("constraints", FuzzConstraints, "regressions"); }
// Found while building the catalogue: a goal at 1e308 overflowed the arm solver into NaN
// (assertion in warp/windows.cc) and a root moved by 1e308 reached the writer as Inf.
TEST(FuzzReplay, EditRegressions) { EXPECT_GE(Replay("edit", FuzzEdit, "regressions"), 2); }

}  // namespace
}  // namespace mwarp::fuzz
