// io: atomic outputs leave either the complete new file or the old one, and never a temporary file.
#include "io/io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace mwarp::io {
namespace {

namespace fs = std::filesystem;

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("mwarp_io_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::string Slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Names in dir_ other than `keep`.
  std::vector<std::string> Others(const std::vector<std::string>& keep) const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      if (std::find(keep.begin(), keep.end(), name) == keep.end()) out.push_back(name);
    }
    return out;
  }
  fs::path dir_;
};

TEST_F(IoTest, CommitWritesEveryOutputAndNoTemporary) {
  fs::path a = dir_ / "a.bvh", b = dir_ / "b.json";
  std::ofstream(a) << "old";
  AtomicOutputs out;
  out.Add(a.string(), "new a");
  out.Add(b.string(), "new b");
  out.Commit();
  EXPECT_EQ(Slurp(a), "new a");
  EXPECT_EQ(Slurp(b), "new b");
  EXPECT_TRUE(Others({"a.bvh", "b.json"}).empty());
}

TEST_F(IoTest, FailedOutputLeavesEveryTargetUntouched) {
  fs::path a = dir_ / "a.bvh";
  std::ofstream(a) << "old";
  AtomicOutputs out;
  out.Add(a.string(), "new a");
  out.Add((dir_ / "missing_dir" / "r.json").string(), "report");
  try {
    out.Commit();
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("missing_dir/r.json: error: cannot create a temporary"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(Slurp(a), "old");
  EXPECT_TRUE(Others({"a.bvh"}).empty());
}

TEST_F(IoTest, DevFullIsAnErrorAndLeavesNoTemporary) {
  fs::path a = dir_ / "a.bvh";
  AtomicOutputs out;
  out.Add(a.string(), "new a");
  out.Add("/dev/full", std::string(1 << 16, 'x'));
  try {
    out.Commit();
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full: error: cannot write: No space left"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(a));
  EXPECT_TRUE(Others({}).empty());
  EXPECT_TRUE(fs::is_character_file("/dev/full"));  // written in place, never renamed over
}

TEST_F(IoTest, DestructorWithoutCommitWritesNothing) {
  {
    AtomicOutputs out;
    out.Add((dir_ / "a").string(), "x");
  }
  EXPECT_TRUE(Others({}).empty());
}

TEST_F(IoTest, SameFileSeesThroughSymlinksAndSpellings) {
  fs::path a = dir_ / "a.bvh";
  std::ofstream(a) << "x";
  fs::create_symlink(a, dir_ / "link.bvh");
  EXPECT_TRUE(SameFile(a.string(), (dir_ / "link.bvh").string()));
  fs::create_directories(dir_ / "sub");
  EXPECT_TRUE(SameFile(a.string(), (dir_ / "sub" / ".." / "a.bvh").string()));
  EXPECT_TRUE(SameFile(a.string(), (dir_ / "." / "a.bvh").string()));
  EXPECT_FALSE(SameFile(a.string(), (dir_ / "other.bvh").string()));
  EXPECT_FALSE(SameFile("-", "-"));
}

TEST_F(IoTest, ReadWholeFileErrorsNameThePath) {
  const std::string missing = (dir_ / "nope.bvh").string();
  try {
    ReadWholeFile(missing);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()),
              missing + ": error: cannot open for reading: No such file or directory");
  }
  std::ofstream(dir_ / "f") << "bytes\r\n";
  EXPECT_EQ(ReadWholeFile((dir_ / "f").string()), "bytes\r\n");
}

}  // namespace
}  // namespace mwarp::io
