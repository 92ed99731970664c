// Reading a JSON input file costs a bounded multiple of reading its bytes: the readers are linear
// in their input. (The old reader, nlohmann's callback parser, rescanned the parent container
// after every object: 100,000 constraints took 2.1 s here, 400,000 empty objects 62 s.)
//
// Measured in this process, as CPU time of the process (so that other processes on the shared
// machine do not count): the time to read and validate a generated file (~10 MB) against the time
// to read the same file and hash its bytes with FNV-1a (one dependent multiply per byte: about the
// least work that looks at every byte, compiled with the same options). Each side is the fastest
// of 5 runs.
//
// The bound, kMaxRatio = 50. Measured ratios of this reader on this project's machine: Release
// 4.5-6.3, Debug 6-16, AddressSanitizer (RelWithDebInfo) 10-17. A quadratic reader cannot come
// near: with 100,000 objects in one array it does at least n^2/2 = 5e9 steps of at least a cycle
// each, while reading and hashing 9.4 MB takes about 4 cycles a byte (the multiply's latency), 4e7
// cycles: a ratio of at least 125 on any machine (the old reader measured 155 here: 2.1 s). 50
// sits between the two, leaving the linear reader's slowest build a margin of 3 and a quadratic
// one 2.5 below its floor; for the three files of 3.3 million empty objects the old reader's ratio
// would be in the tens of thousands.
#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "constraints/constraints.h"
#include "core/error.h"
#include "figure/roles.h"
#include "ik/ik.h"
#include "io/io.h"
#include "json/generated_json.h"
#include "load/load.h"

namespace mwarp {
namespace {

constexpr double kMaxRatio = 50;

// CPU seconds of this process (user and system: reading a file is system time).
double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

double FastestSeconds(int runs, const std::function<void()>& f) {
  double best = 1e30;
  for (int i = 0; i < runs; ++i) {
    const double start = CpuSeconds();
    f();
    best = std::min(best, CpuSeconds() - start);
  }
  return best;
}

class LinearTime : public ::testing::Test {
 protected:
  // Writes `text` to a temporary file; returns its path.
  std::string Write(const std::string& text) {
    path_ = (std::filesystem::temp_directory_path() /
             ("mwarp_linear_time_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".json"))
                .string();
    std::ofstream(path_, std::ios::binary) << text;
    return path_;
  }
  void TearDown() override {
    if (!path_.empty()) std::filesystem::remove(path_);
  }

  // Seconds to read the file and hash every byte (the fastest of 5 runs).
  double ReadSeconds() const {
    std::uint64_t sink = 0;
    const double t = FastestSeconds(5, [&] {
      const std::string bytes = io::ReadWholeFile(path_);
      std::uint64_t h = 14695981039346656037ull;  // FNV-1a
      for (char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
      sink += h;
    });
    EXPECT_NE(sink, 0u);
    return t;
  }

  // Checks t_validate / t_read against kMaxRatio and prints both.
  void ExpectLinear(double read, double validate, std::size_t bytes) {
    const double ratio = validate / read;
    std::printf(
        "%.1f MB: read and hash %.2f ms, read and validate %.2f ms (%.0f MB/s): ratio %.1f\n",
        static_cast<double>(bytes) / 1e6, read * 1e3, validate * 1e3,
        static_cast<double>(bytes) / 1e6 / validate, ratio);
    EXPECT_LT(ratio, kMaxRatio) << "read and hash " << read * 1e3 << " ms, read and validate "
                                << validate * 1e3 << " ms";
  }

  std::string path_;
};

TEST_F(LinearTime, HundredThousandConstraints) {
  const std::string text = testdata::GenerateConstraintFile(100'000);
  ASSERT_GT(text.size(), 9'000'000u);
  const std::string path = Write(text);
  const double read = ReadSeconds();
  const double validate = FastestSeconds(5, [&] {
    const constraints::ConstraintSet set = load::ReadConstraints(path);
    ASSERT_EQ(set.constraints.size(), 100'000u);
  });
  ExpectLinear(read, validate, text.size());
}

TEST_F(LinearTime, EmptyObjectsToTheFirstError) {
  // 3.3 million empty objects (10 MB), the issue's worst case: read in full, then rejected.
  const std::string text = testdata::GenerateEmptyObjects(3'300'000);
  const std::string path = Write(text);
  const double read = ReadSeconds();
  const double validate = FastestSeconds(5, [&] {
    try {
      load::ReadConstraints(path);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(
          e.message(),
          "constraints[0].effector: missing; expected one of left_hand, right_hand, left_foot, "
          "right_foot, head, root");
    }
  });
  ExpectLinear(read, validate, text.size());
}

TEST_F(LinearTime, LimitsFileWithLargeSources) {
  // A valid limits file whose free-form "sources" hold 3.3 million empty objects.
  std::string text = R"({"version": 2,
    "collar": {"cone_axis": [1, 0, 0], "swing_max_deg": 30},
    "shoulder": {"cone_axis": [1, 0, 1], "swing_max_deg": 130},
    "elbow": {"interior_min_deg": 40}, "wrist": {"swing_max_deg": 75},
    "sources": {"many": [)";
  for (int i = 0; i < 3'300'000; ++i) text += i ? ",{}" : "{}";
  text += "]}}";
  const std::string path = Write(text);
  const double read = ReadSeconds();
  const double validate = FastestSeconds(5, [&] {
    const figure::JointLimits l = figure::ParseJointLimits(io::ReadWholeFile(path), path);
    EXPECT_NEAR(l.elbow_interior_min, 40 * kDegToRad, 1e-15);
  });
  ExpectLinear(read, validate, text.size());
}

TEST_F(LinearTime, RolesFileToTheFirstError) {
  // A roles file with a key it does not allow, whose value is 3.3 million empty objects: read in
  // full, then rejected.
  std::string text = R"({"roles": {"chest": "Spine"}, "extra": [)";
  for (int i = 0; i < 3'300'000; ++i) text += i ? ",{}" : "{}";
  text += "]}";
  const std::string path = Write(text);
  const double read = ReadSeconds();
  const double validate = FastestSeconds(5, [&] {
    try {
      figure::ParseRolesFile(io::ReadWholeFile(path), path);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.message(), "extra: unknown key; expected one of roles");
    }
  });
  ExpectLinear(read, validate, text.size());
}

}  // namespace
}  // namespace mwarp
