// io: a process killed between the renames of a commit leaves a commit record, and the next
// commit on any of its targets rolls it forward (also across folders, also when that recovery is
// itself killed); a record without its commit point is discarded; a catchable signal between the
// renames finishes the commit in the handler.
//
// The kill lands at an exact place: this executable defines renameat() and unlinkat() (the
// linker takes them before the C library's, for the io code linked in here), which forward to the
// system calls but first raise a signal in a forked child when told to. Nothing in src/ knows.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/io.h"

namespace {

// 0: off. Otherwise raise g_signal before the g_kill_at_rename-th renameat() call, or before the
// first unlinkat() of a name ending in ".commit" when g_kill_at_record_removal is set.
std::atomic<int> g_kill_at_rename{0};
std::atomic<int> g_renames{0};
std::atomic<bool> g_kill_at_record_removal{false};
std::atomic<int> g_signal{SIGKILL};

}  // namespace

extern "C" int renameat(int olddirfd, const char* oldpath, int newdirfd, const char* newpath) {
  if (g_kill_at_rename.load() > 0 && g_renames.fetch_add(1) + 1 == g_kill_at_rename.load()) {
    ::raise(g_signal.load());
  }
  return static_cast<int>(::syscall(SYS_renameat2, olddirfd, oldpath, newdirfd, newpath, 0));
}

extern "C" int unlinkat(int dirfd, const char* path, int flags) {
  const std::size_t n = std::strlen(path);
  if (g_kill_at_record_removal.load() && n > 7 && std::strcmp(path + n - 7, ".commit") == 0) {
    ::raise(g_signal.load());
  }
  return static_cast<int>(::syscall(SYS_unlinkat, dirfd, path, flags));
}

namespace mwarp::io {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Spit(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

std::vector<std::string> MwarpFiles(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".mwarp-") != std::string::npos) out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::size_t Count(const std::vector<std::string>& names, std::string_view suffix) {
  return static_cast<std::size_t>(std::count_if(names.begin(), names.end(), [&](const auto& n) {
    return n.size() >= suffix.size() &&
           n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0;
  }));
}

class IoKillTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("mwarp_io_kill_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    x_ = dir_ / "x.bvh";
    y_ = dir_ / "y.json";
    Spit(x_, "X0");
    Spit(y_, "Y0");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // In a child: commit {x: X1, y: Y1}, raising `sig` before rename number `at` (or, with at = 0,
  // before the commit record is removed). Returns the child's wait status.
  int CommitInChild(const fs::path& x, const fs::path& y, int at, int sig = SIGKILL) {
    const pid_t child = ::fork();
    if (child == 0) {
      g_signal = sig;
      g_renames = 0;
      if (at > 0) g_kill_at_rename = at;
      if (at == 0) g_kill_at_record_removal = true;
      AtomicOutputs out;
      out.Add(x.string(), "X1");
      out.Add(y.string(), "Y1");
      out.Commit();
      ::_exit(0);
    }
    int status = 0;
    EXPECT_EQ(::waitpid(child, &status, 0), child);
    return status;
  }
  static void CommitOne(const fs::path& p, const std::string& bytes) {
    AtomicOutputs out;
    out.Add(p.string(), bytes);
    out.Commit();
  }
  fs::path dir_, x_, y_;
};

bool KilledBy(int status, int sig) { return WIFSIGNALED(status) && WTERMSIG(status) == sig; }

TEST_F(IoKillTest, KillBetweenTheRenamesIsRolledForwardByTheNextCommit) {
  ASSERT_TRUE(KilledBy(CommitInChild(x_, y_, 2), SIGKILL));
  // The mix a kill leaves: x new, y old, the record and y's temporary (and the lock files).
  EXPECT_EQ(Slurp(x_), "X1");
  EXPECT_EQ(Slurp(y_), "Y0");
  const std::vector<std::string> left = MwarpFiles(dir_);
  EXPECT_EQ(Count(left, ".commit"), 1u);
  // The next commit writes only x: y gets the interrupted commit's bytes first.
  CommitOne(x_, "X2");
  EXPECT_EQ(Slurp(x_), "X2");
  EXPECT_EQ(Slurp(y_), "Y1");
  EXPECT_TRUE(MwarpFiles(dir_).empty());
}

TEST_F(IoKillTest, KillBeforeTheFirstRenameIsRolledForward) {
  ASSERT_TRUE(KilledBy(CommitInChild(x_, y_, 1), SIGKILL));
  EXPECT_EQ(Slurp(x_), "X0");
  EXPECT_EQ(Slurp(y_), "Y0");
  CommitOne(y_, "Y2");
  EXPECT_EQ(Slurp(x_), "X1");
  EXPECT_EQ(Slurp(y_), "Y2");
  EXPECT_TRUE(MwarpFiles(dir_).empty());
}

TEST_F(IoKillTest, KillBeforeTheRecordIsRemovedLeavesNothingToRedo) {
  ASSERT_TRUE(KilledBy(CommitInChild(x_, y_, 0), SIGKILL));
  EXPECT_EQ(Slurp(x_), "X1");
  EXPECT_EQ(Slurp(y_), "Y1");
  CommitOne(x_, "X2");
  EXPECT_EQ(Slurp(x_), "X2");
  EXPECT_EQ(Slurp(y_), "Y1");
  EXPECT_TRUE(MwarpFiles(dir_).empty());
}

// Targets in two folders: a record in each; a commit on the second folder's target alone takes
// the first folder's lock as well and renames there too.
TEST_F(IoKillTest, InterruptedCommitAcrossFoldersIsRolledForwardFromEitherFolder) {
  fs::create_directories(dir_ / "a");
  fs::create_directories(dir_ / "b");
  const fs::path x = dir_ / "a" / "x.bvh", y = dir_ / "b" / "y.json";
  Spit(x, "X0");
  Spit(y, "Y0");
  ASSERT_TRUE(KilledBy(CommitInChild(x, y, 1), SIGKILL));
  EXPECT_EQ(Count(MwarpFiles(dir_ / "a"), ".commit"), 1u);
  EXPECT_EQ(Count(MwarpFiles(dir_ / "b"), ".commit"), 1u);
  CommitOne(y, "Y2");
  EXPECT_EQ(Slurp(x), "X1");
  EXPECT_EQ(Slurp(y), "Y2");
  EXPECT_TRUE(MwarpFiles(dir_ / "a").empty());
  EXPECT_TRUE(MwarpFiles(dir_ / "b").empty());
}

// The recovering process is killed too, in the middle of its roll-forward: the one after it
// finishes the job.
TEST_F(IoKillTest, KilledRecoveryIsFinishedByTheNextCommit) {
  ASSERT_TRUE(KilledBy(CommitInChild(x_, y_, 1), SIGKILL));
  const pid_t child = ::fork();
  if (child == 0) {
    g_renames = 0;
    g_kill_at_rename = 2;  // after rolling x forward, before y
    CommitOne(x_, "X2");
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(KilledBy(status, SIGKILL));
  EXPECT_EQ(Slurp(x_), "X1");
  EXPECT_EQ(Slurp(y_), "Y0");
  CommitOne(x_, "X3");
  EXPECT_EQ(Slurp(x_), "X3");
  EXPECT_EQ(Slurp(y_), "Y1");
  EXPECT_TRUE(MwarpFiles(dir_).empty());
}

// A record cut short (the process died while writing it): no commit point, so the commit is
// discarded: its temporaries are removed, the targets stay as they were.
TEST_F(IoKillTest, RecordWithoutItsCommitPointIsDiscarded) {
  ASSERT_TRUE(KilledBy(CommitInChild(x_, y_, 1), SIGKILL));
  for (const std::string& name : MwarpFiles(dir_)) {
    if (Count({name}, ".commit") == 0) continue;
    const std::string text = Slurp(dir_ / name);
    Spit(dir_ / name, text.substr(0, text.size() - 4));  // without "end\n"
  }
  CommitOne(x_, "X2");
  EXPECT_EQ(Slurp(x_), "X2");
  EXPECT_EQ(Slurp(y_), "Y0");
  // y's temporary belongs to y: the next commit on y removes it.
  CommitOne(y_, "Y2");
  EXPECT_EQ(Slurp(y_), "Y2");
  EXPECT_TRUE(MwarpFiles(dir_).empty());
}

// A target replaced after the kill by a writer that did not see the record (another program, or
// a commit that could not list the folder): rolling forward must not put the older bytes back.
TEST_F(IoKillTest, RollForwardNeverOverwritesANewerTarget) {
  ASSERT_TRUE(KilledBy(CommitInChild(x_, y_, 2), SIGKILL));
  Spit(dir_ / "other.tmp", "Y-other");
  fs::rename(dir_ / "other.tmp", y_);
  CommitOne(x_, "X2");
  EXPECT_EQ(Slurp(x_), "X2");
  EXPECT_EQ(Slurp(y_), "Y-other");
  EXPECT_TRUE(MwarpFiles(dir_).empty());
}

// SIGTERM between the renames: past the commit point, the handler finishes the commit.
TEST_F(IoKillTest, SignalBetweenTheRenamesFinishesTheCommit) {
  io::InstallSignalHandlers();  // inherited by the child
  ASSERT_TRUE(KilledBy(CommitInChild(x_, y_, 2, SIGTERM), SIGTERM));
  EXPECT_EQ(Slurp(x_), "X1");
  EXPECT_EQ(Slurp(y_), "Y1");
  EXPECT_TRUE(MwarpFiles(dir_).empty());
}

// SIGTERM before the commit record exists (the first rename comes after it): nothing happens.
TEST_F(IoKillTest, SignalBeforeTheCommitPointLeavesTheTargets) {
  io::InstallSignalHandlers();
  ASSERT_EQ(Count(MwarpFiles(dir_), ".commit"), 0u);
  // With one output there is no record: a signal before its rename removes its temporary.
  const pid_t child = ::fork();
  if (child == 0) {
    g_signal = SIGTERM;
    g_renames = 0;
    g_kill_at_rename = 1;
    CommitOne(x_, "X1");
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(KilledBy(status, SIGTERM));
  EXPECT_EQ(Slurp(x_), "X0");
  EXPECT_TRUE(MwarpFiles(dir_).empty());
}

}  // namespace
}  // namespace mwarp::io
