// io: atomic outputs leave either the complete new file or the old one, and never a temporary file;
// where outputs may go (descriptors, devices, FIFOs, symbolic links, system folders); modes and
// long names; bounded reads; many threads committing at once (also to one destination pair, with
// a reader that takes the documented locks and checks the pair mid-run); stale temporaries of
// killed processes; the signal handler for every thread's files.
#include "io/io.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "hash/sha256.h"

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

// Names in `dir` that hold ".mwarp-" (temporaries, records, locks).
std::vector<std::string> MwarpFiles(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".mwarp-") != std::string::npos) out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string Joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The owner tag as README/io.h define it, computed here from /proc on its own.
std::string ExpectedTag() {
  std::string boot = Slurp("/proc/sys/kernel/random/boot_id");
  while (!boot.empty() && boot.back() == '\n') boot.pop_back();
  struct stat ns {};
  EXPECT_EQ(::stat("/proc/self/ns/pid", &ns), 0);
  return hash::Sha256Hex(boot + "/pidns:" + std::to_string(ns.st_ino)).substr(0, 8);
}

unsigned long long StartTime(pid_t pid) {
  const std::string stat = Slurp("/proc/" + std::to_string(pid) + "/stat");
  std::istringstream in(stat.substr(stat.rfind(')') + 2));
  std::string field;
  for (int i = 3; i <= 22; ++i) in >> field;  // field 22: starttime
  return std::stoull(field);
}

std::string TempNameFor(const std::string& target, const std::string& tag, long pid,
                        unsigned long long start, int seq) {
  return "." + target + ".mwarp-" + hash::Sha256Hex(target).substr(0, 8) + "-" + tag + "-" +
         std::to_string(pid) + "-" + std::to_string(start) + "-" + std::to_string(seq);
}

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
  // Names in dir_ other than `keep`.
  std::vector<std::string> Others(const std::vector<std::string>& keep) const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      if (std::find(keep.begin(), keep.end(), name) == keep.end()) out.push_back(name);
    }
    return out;
  }
  std::string Message(const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return e.what();
    }
    return "(no exception)";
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

// Pieces are written in order without a copy of their own: to a replaced file, and in place to a
// FIFO's reader (a pipe stays a pipe), with an empty piece among them.
TEST_F(IoTest, PiecesAreWrittenInOrder) {
  const std::string big(3 << 20, 'x');  // larger than one write() to a pipe
  const std::string a = "HIERARCHY\n", c = "\nend";
  fs::path file = dir_ / "p.bvh";
  std::ofstream(file) << "old";
  {
    AtomicOutputs out;
    out.Add(file.string(), std::vector<std::string_view>{a, "", big, c});
    out.Commit();
  }
  EXPECT_EQ(Slurp(file), a + big + c);
  EXPECT_TRUE(Others({"p.bvh"}).empty());
  fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string read;
  std::thread reader([&] { read = Slurp(fifo); });
  AtomicOutputs out;
  out.Add(fifo.string(), std::vector<std::string_view>{a, big, c});
  out.Commit();
  reader.join();
  EXPECT_EQ(read, a + big + c);
}

// More pieces than one writev(2) takes (IOV_MAX, 1024), of every size from empty to larger than a
// pipe's buffer, come out in order: to a replaced file and through a FIFO (partial writes).
TEST_F(IoTest, ThousandsOfPiecesAreWrittenInOrder) {
  std::mt19937 rng(25);
  std::vector<std::string> owned;
  for (int i = 0; i < 5000; ++i) {
    const std::size_t n = i % 997 == 0 ? (200u << 10) : rng() % 40;
    owned.push_back(std::string(n, static_cast<char>('a' + i % 26)));
  }
  std::string expected;
  std::vector<std::string_view> pieces;
  for (const std::string& o : owned) {
    expected += o;
    pieces.push_back(o);
  }
  fs::path file = dir_ / "many.bvh";
  {
    AtomicOutputs out;
    out.Add(file.string(), pieces);
    out.Commit();
  }
  EXPECT_EQ(Slurp(file), expected);
  fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string read;
  std::thread reader([&] { read = Slurp(fifo); });
  AtomicOutputs out;
  out.Add(fifo.string(), pieces);
  out.Commit();
  reader.join();
  EXPECT_EQ(read, expected);
}

// A file holding the huge pages ReadWholeFile asks for (2 MiB) is read whole, byte for byte.
TEST_F(IoTest, ReadWholeFileReadsLargeFilesExactly) {
  std::string bytes(5 << 20, '\0');  // at least one whole 2 MiB page wherever malloc puts it
  std::mt19937_64 rng(2525);
  for (std::size_t k = 0; k + 8 <= bytes.size(); k += 8) {
    const std::uint64_t w = rng();
    std::memcpy(bytes.data() + k, &w, 8);
  }
  Spit(dir_ / "big.bin", bytes);
  EXPECT_EQ(ReadWholeFile((dir_ / "big.bin").string()), bytes);
}

// Commits whose folder syncs wait in a FolderSyncs write their outputs whole, leave no temporary,
// and hold one descriptor per folder however many commits rename into it; past kMaxFolders
// folders a commit syncs its own.
TEST_F(IoTest, FolderSyncsTakeEachFolderOnce) {
  FolderSyncs syncs;
  const std::string names[] = {"a0", "a1", "a2"};
  for (int i = 0; i < 3; ++i) {
    AtomicOutputs out;
    out.Add((dir_ / (names[i] + ".bvh")).string(), names[i]);
    out.Add((dir_ / (names[i] + ".json")).string(), "report");
    out.Commit(&syncs);
  }
  syncs.Sync();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(Slurp(dir_ / (names[i] + ".bvh")), names[i]);
  }
  EXPECT_TRUE(MwarpFiles(dir_).empty()) << Joined(MwarpFiles(dir_));
  const int folder = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  ASSERT_GE(folder, 0);
  EXPECT_TRUE(syncs.Defer(folder));  // the folder the commits renamed into: already held
  std::vector<int> others;
  for (std::size_t k = 1; k < FolderSyncs::kMaxFolders; ++k) {
    const fs::path sub = dir_ / fs::path(std::string("d") + std::to_string(k));
    fs::create_directory(sub);
    others.push_back(::open(sub.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    ASSERT_GE(others.back(), 0);
    EXPECT_TRUE(syncs.Defer(others.back())) << k;
  }
  fs::create_directory(dir_ / "one_too_many");
  const int last = ::open((dir_ / "one_too_many").c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  ASSERT_GE(last, 0);
  EXPECT_FALSE(syncs.Defer(last));
  EXPECT_TRUE(syncs.Defer(others.front()));  // one it holds: still taken
  syncs.Sync();
  for (int fd : others) ::close(fd);
  ::close(last);
  ::close(folder);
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

// A path naming a device or FIFO is refused at once (a FIFO without a writer would block open()
// for ever); a stream (a descriptor path, "-") without a size is read up to kMaxUnsizedInput
// bytes: /dev/zero behind /dev/fd/N ends with a resource error; a /proc file (size 0 in stat)
// and a pipe are read whole.
TEST_F(IoTest, UnsizedSourcesAreBounded) {
  try {
    ReadWholeFile("/dev/zero");
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()),
              "/dev/zero: error: is a character device, not a regular file; to read a stream "
              "give '-' and redirect it (< /dev/zero)");
  }
  const fs::path fifo = dir_ / "no_writer.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    ReadWholeFile(fifo.string());  // returns at once: no writer is waited for
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("is a FIFO, not a regular file"), std::string::npos);
  }
  const int zero = ::open("/dev/zero", O_RDONLY | O_CLOEXEC);
  ASSERT_GE(zero, 0);
  const std::string zero_path = "/dev/fd/" + std::to_string(zero);
  try {
    ReadWholeFile(zero_path);
    FAIL() << "expected ResourceError";
  } catch (const ResourceError& e) {
    EXPECT_EQ(std::string(e.what()),
              zero_path +
                  ": error: input without a size (a pipe, device or /proc file) is "
                  "longer than the maximum of 1073741824 bytes; save it to a file first");
  }
  ::close(zero);
  EXPECT_NE(ReadWholeFile("/proc/self/status").find("\nPid:"), std::string::npos);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const std::string payload(300000, 'p');
  std::thread writer([&] {
    EXPECT_EQ(::write(fds[1], payload.data(), payload.size()),
              static_cast<ssize_t>(payload.size()));
    ::close(fds[1]);
  });
  EXPECT_EQ(ReadWholeFile("/proc/self/fd/" + std::to_string(fds[0])), payload);
  writer.join();
  ::close(fds[0]);
}

// The umask as /proc says it (reading it with umask() would change it for a moment).
mode_t UmaskFromProc() {
  const std::string status = Slurp("/proc/self/status");
  const std::size_t at = status.find("Umask:\t");
  return static_cast<mode_t>(std::stoul(status.substr(at + 7, 4), nullptr, 8));
}

TEST_F(IoTest, ExistingModeIsKeptNewFilesGetTheUmask) {
  const fs::path a = dir_ / "a.bvh", b = dir_ / "b.bvh", c = dir_ / "c.bvh";
  Spit(a, "old");
  Spit(b, "old");
  ::chmod(a.c_str(), 0600);
  ::chmod(b.c_str(), 0751);
  const mode_t umask_before = UmaskFromProc();
  AtomicOutputs out;
  out.Add(a.string(), "new");
  out.Add(b.string(), "new");
  out.Add(c.string(), "new");
  out.Commit();
  struct stat st {};
  ASSERT_EQ(::stat(a.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  ASSERT_EQ(::stat(b.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0751u);
  ASSERT_EQ(::stat(c.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0666u & ~umask_before);
  EXPECT_EQ(UmaskFromProc(), umask_before);
  EXPECT_EQ(Slurp(a), "new");
}

// Target names up to NAME_MAX (255 bytes on Linux) work, with a second output beside them (so the
// commit record's name is shortened too); the temporary's name is cut, not the target's.
TEST_F(IoTest, NamesUpToNameMaxWork) {
  const long name_max = ::pathconf(dir_.c_str(), _PC_NAME_MAX);
  ASSERT_EQ(name_max, 255);
  for (std::size_t len = 240; len <= 255; ++len) {
    const std::string name = std::string(len - 4, 'n') + ".bvh";
    std::string utf8;  // two-byte characters, so that a cut could fall inside one
    while (utf8.size() + 2 <= len) utf8 += "\xc3\xa9";
    while (utf8.size() < len) utf8 += 'x';
    AtomicOutputs out;
    out.Add((dir_ / name).string(), "bvh " + std::to_string(len));
    out.Add((dir_ / utf8).string(), "utf8 " + std::to_string(len));
    ASSERT_NO_THROW(out.Commit()) << len;
    EXPECT_EQ(Slurp(dir_ / name), "bvh " + std::to_string(len));
    EXPECT_EQ(Slurp(dir_ / utf8), "utf8 " + std::to_string(len));
  }
  EXPECT_TRUE(MwarpFiles(dir_).empty()) << Joined(MwarpFiles(dir_));
  const std::string too_long = std::string(256, 'n');
  AtomicOutputs out;
  out.Add((dir_ / too_long).string(), "x");
  EXPECT_NE(Message([&] { out.Commit(); }).find("File name too long"), std::string::npos);
}

// A symbolic link to a regular file in another folder: the target is replaced (its temporary in
// the target's folder), the link stays a link.
TEST_F(IoTest, SymlinkToRegularFileReplacesTheTargetKeepsTheLink) {
  fs::create_directories(dir_ / "a");
  fs::create_directories(dir_ / "b");
  Spit(dir_ / "b" / "target.bvh", "old");
  ::chmod((dir_ / "b" / "target.bvh").c_str(), 0640);
  fs::create_symlink("../b/target.bvh", dir_ / "a" / "link.bvh");
  fs::create_symlink(dir_ / "a" / "link.bvh", dir_ / "link2.bvh");  // a chain of two
  AtomicOutputs out;
  out.Add((dir_ / "link2.bvh").string(), "new");
  out.Commit();
  EXPECT_TRUE(fs::is_symlink(dir_ / "a" / "link.bvh"));
  EXPECT_TRUE(fs::is_symlink(dir_ / "link2.bvh"));
  EXPECT_EQ(fs::read_symlink(dir_ / "a" / "link.bvh"), "../b/target.bvh");
  EXPECT_EQ(Slurp(dir_ / "b" / "target.bvh"), "new");
  EXPECT_EQ((fs::status(dir_ / "b" / "target.bvh").permissions() & fs::perms::all),
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_TRUE(MwarpFiles(dir_ / "a").empty());
  EXPECT_TRUE(MwarpFiles(dir_ / "b").empty());
  // A dangling link creates its target; a loop is an error.
  fs::create_symlink("b/new.bvh", dir_ / "dangling.bvh");
  AtomicOutputs out2;
  out2.Add((dir_ / "dangling.bvh").string(), "created");
  out2.Commit();
  EXPECT_EQ(Slurp(dir_ / "b" / "new.bvh"), "created");
  fs::create_symlink("loop2", dir_ / "loop1");
  fs::create_symlink("loop1", dir_ / "loop2");
  AtomicOutputs out3;
  out3.Add((dir_ / "loop1").string(), "x");
  EXPECT_NE(Message([&] { out3.Commit(); }).find("Too many levels of symbolic links"),
            std::string::npos);
}

TEST_F(IoTest, SymlinkIntoASystemFolderIsRefused) {
  const std::string hostname_before = Slurp("/etc/hostname");
  fs::create_symlink("/etc/hostname", dir_ / "existing.bvh");
  fs::create_symlink("/etc/mwarp_io_test_new.bvh", dir_ / "new.bvh");
  fs::create_symlink("/usr/lib", dir_ / "lib_folder");
  for (const std::string name : {"existing.bvh", "new.bvh", "lib_folder/x.bvh"}) {
    AtomicOutputs out;
    out.Add((dir_ / "ok.bvh").string(), "ok");
    out.Add((dir_ / name).string(), "evil");
    const std::string m = Message([&] { out.Commit(); });
    EXPECT_NE(m.find("through a symbolic link"), std::string::npos) << m;
    EXPECT_NE(m.find(name + ": error: refusing to write /"), std::string::npos) << m;
  }
  EXPECT_EQ(Slurp("/etc/hostname"), hostname_before);
  EXPECT_FALSE(fs::exists("/etc/mwarp_io_test_new.bvh"));
  EXPECT_FALSE(fs::exists("/usr/lib/x.bvh"));
  EXPECT_FALSE(fs::exists(dir_ / "ok.bvh"));
  EXPECT_TRUE(MwarpFiles("/etc").empty());
}

TEST_F(IoTest, KernelFoldersGetNoRegularFiles) {
  const std::string comm_before = Slurp("/proc/self/comm");
  for (const std::string path : {"/dev/mwarp_io_test.bvh", "/proc/self/comm", "/sys/mwarp.bvh"}) {
    AtomicOutputs out;
    out.Add(path, "x");
    const std::string m = Message([&] { out.Commit(); });
    EXPECT_NE(m.find(path + ": error: refusing to create or replace the regular file"),
              std::string::npos)
        << m;
  }
  fs::create_symlink("/dev/mwarp_io_test.bvh", dir_ / "to_dev.bvh");
  AtomicOutputs out;
  out.Add((dir_ / "to_dev.bvh").string(), "x");
  EXPECT_NE(Message([&] { out.Commit(); }).find("refusing to create"), std::string::npos);
  EXPECT_FALSE(fs::exists("/dev/mwarp_io_test.bvh"));
  EXPECT_EQ(Slurp("/proc/self/comm"), comm_before);
  EXPECT_TRUE(MwarpFiles("/dev").empty());
}

// /proc/self/fd/N and /dev/fd/N are the descriptor itself (a pipe stays a pipe).
TEST_F(IoTest, DescriptorPathsWriteToTheDescriptor) {
  int p1[2], p2[2];
  ASSERT_EQ(::pipe(p1), 0);
  ASSERT_EQ(::pipe(p2), 0);
  AtomicOutputs out;
  out.Add("/proc/self/fd/" + std::to_string(p1[1]), "through proc");
  out.Add("/dev/fd/" + std::to_string(p2[1]), "through dev");
  out.Add((dir_ / "file.bvh").string(), "file");
  out.Commit();
  ::close(p1[1]);
  ::close(p2[1]);
  char buffer[64] = {};
  EXPECT_EQ(::read(p1[0], buffer, sizeof buffer), 12);
  EXPECT_EQ(std::string(buffer, 12), "through proc");
  EXPECT_EQ(::read(p2[0], buffer, sizeof buffer), 11);
  EXPECT_EQ(std::string(buffer, 11), "through dev");
  ::close(p1[0]);
  ::close(p2[0]);
  EXPECT_EQ(Slurp(dir_ / "file.bvh"), "file");
  // A descriptor that is not open is an error.
  AtomicOutputs bad;
  bad.Add("/proc/self/fd/987", "x");
  EXPECT_NE(Message([&] { bad.Commit(); }).find("Bad file descriptor"), std::string::npos);
}

TEST_F(IoTest, FifoAndDevNullAreWrittenInPlace) {
  const fs::path fifo = dir_ / "out.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  fs::create_symlink(fifo, dir_ / "fifo_link.bvh");
  std::string received;
  std::thread reader([&] { received = Slurp(fifo); });
  AtomicOutputs out;
  out.Add((dir_ / "fifo_link.bvh").string(), std::string(200000, 'f'));
  out.Add("/dev/null", "nothing");
  out.Commit();
  reader.join();
  EXPECT_EQ(received, std::string(200000, 'f'));
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_TRUE(MwarpFiles(dir_).empty());
}

// Block devices and the memory / kernel-log devices are never written (nodes made here, as root).
TEST_F(IoTest, DangerousDevicesAreRefused) {
  ASSERT_EQ(::mknod((dir_ / "block").c_str(), S_IFBLK | 0600, makedev(7, 0)), 0)
      << "mknod needs root (CI runs as root)";
  ASSERT_EQ(::mknod((dir_ / "mem").c_str(), S_IFCHR | 0600, makedev(1, 1)), 0);
  ASSERT_EQ(::mknod((dir_ / "kmsg").c_str(), S_IFCHR | 0600, makedev(1, 11)), 0);
  ASSERT_EQ(::mknod((dir_ / "null").c_str(), S_IFCHR | 0600, makedev(1, 3)), 0);
  const std::pair<const char*, const char*> cases[] = {
      {"block", "is a block device; refusing to write to it"},
      {"mem", "is a memory or kernel-log device; refusing to write to it"},
      {"kmsg", "is a memory or kernel-log device; refusing to write to it"}};
  for (const auto& [name, expected] : cases) {
    AtomicOutputs out;
    out.Add((dir_ / name).string(), "x");
    const std::string m = Message([&] { out.Commit(); });
    EXPECT_NE(m.find(expected), std::string::npos) << m;
  }
  AtomicOutputs ok;
  ok.Add((dir_ / "null").string(), "x");
  ok.Commit();
  EXPECT_TRUE(fs::is_character_file(dir_ / "null"));
}

TEST_F(IoTest, TwoOutputsToOnePlaceIsAUsageError) {
  AtomicOutputs out;
  out.Add((dir_ / "a.bvh").string(), "1");
  out.Add((dir_ / "." / "a.bvh").string(), "2");
  EXPECT_THROW(out.Commit(), UsageError);
  AtomicOutputs out2;
  out2.Add("-", "1");
  out2.Add("/dev/stdout", "2");
  EXPECT_THROW(out2.Commit(), UsageError);
  EXPECT_TRUE(Others({}).empty());
}

// ---- many threads ----------------------------------------------------------------------------

// Bytes whose every line names one writer and round; CheckWhole says whether a file is one
// writer's complete output.
std::string Payload(int writer, int round, std::size_t lines) {
  std::string s;
  const std::string line = "writer " + std::to_string(writer) + " round " + std::to_string(round);
  s += line + " lines " + std::to_string(lines) + "\n";
  for (std::size_t i = 0; i < lines; ++i) s += line + "\n";
  return s;
}
bool CheckWhole(const std::string& s) {
  const std::size_t eol = s.find('\n');
  if (eol == std::string::npos) return false;
  const std::string first = s.substr(0, eol);
  const std::size_t at = first.find(" lines ");
  if (at == std::string::npos) return false;
  const std::string line = first.substr(0, at);
  const std::size_t lines = std::stoul(first.substr(at + 7));
  std::string expected = first + "\n";
  for (std::size_t i = 0; i < lines; ++i) expected += line + "\n";
  return s == expected;
}

// Takes a target's lock as io.h documents it (an outside reader's view of the protocol).
int LockTarget(const fs::path& dir, const std::string& target) {
  const fs::path lock =
      dir / ("." + target + ".mwarp-" + hash::Sha256Hex(target).substr(0, 8) + ".lock");
  while (true) {
    const int fd = ::open(lock.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) return -1;
    if (::flock(fd, LOCK_EX) != 0) return -1;
    struct stat held {
    }, now{};
    if (::fstat(fd, &held) == 0 && ::stat(lock.c_str(), &now) == 0 && held.st_ino == now.st_ino) {
      return fd;
    }
    ::close(fd);
  }
}
void UnlockTarget(const fs::path& dir, const std::string& target, int fd) {
  ::unlink(
      (dir / ("." + target + ".mwarp-" + hash::Sha256Hex(target).substr(0, 8) + ".lock")).c_str());
  ::close(fd);
}

// 12 threads commit at once into one folder: each its own file, and all the same pair
// (shared.bvh + shared.json, the "report" naming the BVH's SHA-256). A reader holding the two
// locks sees, every time, a pair from one commit, each file whole. At the end every file is one
// writer's complete output and nothing else is left in the folder.
TEST_F(IoTest, ManyThreadsCommitAtOnceToOneFolderAndOneDestination) {
  constexpr int kThreads = 12, kRounds = 25;
  std::atomic<bool> stop{false};
  std::atomic<int> checks{0}, bad_checks{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937 rng(static_cast<unsigned>(t));
      for (int r = 0; r < kRounds; ++r) {
        const std::string bvh = Payload(t, r, 1 + rng() % 3000);
        const std::string report = "sha256 " + hash::Sha256Hex(bvh) + "\n" + Payload(t, r, 5);
        AtomicOutputs out;
        out.Add((dir_ / ("own_" + std::to_string(t) + ".bvh")).string(), Payload(t, r, 100));
        out.Add((dir_ / "shared.bvh").string(), bvh);
        out.Add((dir_ / "shared.json").string(), report);
        out.Commit();
      }
    });
  }
  std::thread reader([&] {
    while (!stop.load()) {
      // The global order: one folder, so by lock file name (".shared.bvh..." < ".shared.json...").
      const int a = LockTarget(dir_, "shared.bvh");
      const int b = LockTarget(dir_, "shared.json");
      if (a >= 0 && b >= 0 && fs::exists(dir_ / "shared.json")) {
        const std::string bvh = Slurp(dir_ / "shared.bvh");
        const std::string report = Slurp(dir_ / "shared.json");
        const bool ok =
            CheckWhole(bvh) && report.substr(0, 72) == "sha256 " + hash::Sha256Hex(bvh) + "\n";
        ++checks;
        if (!ok) ++bad_checks;
      }
      if (b >= 0) UnlockTarget(dir_, "shared.json", b);
      if (a >= 0) UnlockTarget(dir_, "shared.bvh", a);
      std::this_thread::yield();
    }
  });
  for (std::thread& t : threads) t.join();
  stop = true;
  reader.join();
  EXPECT_EQ(bad_checks.load(), 0) << "of " << checks.load() << " checks under the locks";
  EXPECT_GT(checks.load(), 0);
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(Slurp(dir_ / ("own_" + std::to_string(t) + ".bvh")), Payload(t, kRounds - 1, 100));
  }
  const std::string bvh = Slurp(dir_ / "shared.bvh");
  EXPECT_TRUE(CheckWhole(bvh));
  EXPECT_EQ(Slurp(dir_ / "shared.json").substr(0, 72), "sha256 " + hash::Sha256Hex(bvh) + "\n");
  EXPECT_TRUE(MwarpFiles(dir_).empty()) << Joined(MwarpFiles(dir_));
}

// Threads writing to one descriptor: each output arrives whole.
TEST_F(IoTest, ThreadsWritingOneDescriptorDoNotInterleave) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::string received;
  std::thread reader([&] {
    char buffer[1 << 16];
    ssize_t n;
    while ((n = ::read(fds[0], buffer, sizeof buffer)) > 0)
      received.append(buffer, static_cast<std::size_t>(n));
  });
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      AtomicOutputs out;
      out.Add("/dev/fd/" + std::to_string(fds[1]), Payload(t, 0, 5000));
      out.Commit();
    });
  }
  for (std::thread& t : threads) t.join();
  ::close(fds[1]);
  reader.join();
  ::close(fds[0]);
  std::size_t at = 0;
  for (int i = 0; i < 8; ++i) {
    const std::size_t size = Payload(0, 0, 5000).size();  // every writer's output has this size
    ASSERT_LE(at + size, received.size());
    EXPECT_TRUE(CheckWhole(received.substr(at, size))) << "output " << i;
    at += size;
  }
  EXPECT_EQ(at, received.size());
}

// ---- processes: stale temporaries and signals --------------------------------------------------

// Waits (by polling, bounded by a count, not a clock) until `dir` holds `n` temporary files.
bool WaitForTemporaries(const fs::path& dir, std::size_t n) {
  for (int i = 0; i < 4000; ++i) {
    std::size_t found = 0;
    for (const std::string& name : MwarpFiles(dir)) {
      if (name.find(".lock") == std::string::npos && fs::file_size(dir / name) > 0) ++found;
    }
    if (found >= n) return true;
    ::usleep(5000);
  }
  return false;
}

// A child commits `names` (complete temporaries) beside a FIFO nobody reads, so it stops inside
// Commit with the temporaries in place; `threads` children threads do so at once.
pid_t StartStuckCommits(const fs::path& dir, int threads) {
  for (int t = 0; t < threads; ++t) {
    ::mkfifo((dir / ("stuck_" + std::to_string(t) + ".fifo")).c_str(), 0600);
  }
  const pid_t child = ::fork();
  if (child == 0) {
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t) {
      workers.emplace_back([&dir, t] {
        AtomicOutputs out;
        out.Add((dir / ("out_" + std::to_string(t) + ".bvh")).string(), "partial");
        out.Add((dir / ("stuck_" + std::to_string(t) + ".fifo")).string(), "never read");
        out.Commit();
      });
    }
    for (std::thread& w : workers) w.join();
    ::_exit(0);
  }
  return child;
}

// 40 threads, each with a temporary file (more than the old 16-slot table): SIGTERM on the
// process removes every one of them, whichever thread the handler runs on.
TEST_F(IoTest, SignalRemovesEveryThreadsTemporaries) {
  const pid_t child = StartStuckCommits(dir_, 40);
  ASSERT_GT(child, 0);
  const bool ready = WaitForTemporaries(dir_, 40);
  ::kill(child, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(ready) << Joined(MwarpFiles(dir_));
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << status;
  EXPECT_TRUE(MwarpFiles(dir_).empty()) << Joined(MwarpFiles(dir_));
  EXPECT_FALSE(fs::exists(dir_ / "out_0.bvh"));
}

// SIGKILL leaves temporaries; they record their owner; the next commit to that target removes
// those whose owner is gone (also a reused pid: same pid, other start time) and keeps the rest.
TEST_F(IoTest, StaleTemporariesOfGoneOwnersAreRemovedByTheNextCommit) {
  const pid_t child = StartStuckCommits(dir_, 2);
  ASSERT_GT(child, 0);
  const bool ready = WaitForTemporaries(dir_, 2);
  ASSERT_TRUE(ready);
  const unsigned long long child_start = StartTime(child);
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const std::string tag = ExpectedTag();
  const std::vector<std::string> left = MwarpFiles(dir_);
  ASSERT_EQ(left.size(), 2u) << Joined(left);
  for (int t = 0; t < 2; ++t) {
    const std::string target = "out_" + std::to_string(t) + ".bvh";
    const std::string prefix = "." + target + ".mwarp-" + hash::Sha256Hex(target).substr(0, 8) +
                               "-" + tag + "-" + std::to_string(child) + "-" +
                               std::to_string(child_start) + "-";
    EXPECT_TRUE(std::any_of(left.begin(), left.end(),
                            [&](const std::string& n) { return n.rfind(prefix, 0) == 0; }))
        << prefix << " not in " << Joined(left);
  }
  // Made-up temporaries for out_0.bvh: a reused pid (ours, another start time) and another
  // system's, written before this boot: gone; ours (alive) and another system's written now: kept.
  const std::string target = "out_0.bvh";
  const pid_t self = ::getpid();
  const std::string reused = TempNameFor(target, tag, self, StartTime(self) + 1, 7);
  const std::string alive = TempNameFor(target, tag, self, StartTime(self), 1000000);
  const std::string foreign_old = TempNameFor(target, "0badc0de", 1, 1, 1);
  const std::string foreign_new = TempNameFor(target, "0badc0de", 2, 2, 2);
  const std::string other_target = TempNameFor("out_9.bvh", tag, self, StartTime(self) + 1, 8);
  for (const std::string& n : {reused, alive, foreign_old, foreign_new, other_target}) {
    Spit(dir_ / n, "x");
  }
  const struct timespec times[2] = {{1, 0}, {1, 0}};  // 1970: before any boot
  ASSERT_EQ(::utimensat(AT_FDCWD, (dir_ / foreign_old).c_str(), times, 0), 0);
  AtomicOutputs out;
  out.Add((dir_ / target).string(), "next run");
  out.Commit();
  const std::vector<std::string> after = MwarpFiles(dir_);
  std::vector<std::string> expected = {alive, foreign_new, other_target};
  // out_1.bvh's stale temporary is not out_0.bvh's business.
  for (const std::string& n : left) {
    if (n.rfind(".out_1.bvh", 0) == 0) expected.push_back(n);
  }
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(after, expected) << Joined(after);
  EXPECT_EQ(Slurp(dir_ / target), "next run");
  // Recover() cleans out_1.bvh without writing it.
  Recover({(dir_ / "out_1.bvh").string()});
  EXPECT_FALSE(fs::exists(dir_ / "out_1.bvh"));
  for (const std::string& n : MwarpFiles(dir_)) EXPECT_NE(n.rfind(".out_1.bvh", 0), 0u) << n;
}

// SIGXFSZ is ignored, so the file size limit is a ResourceError (EFBIG) and leaves nothing.
TEST_F(IoTest, FileSizeLimitIsAResourceError) {
  const pid_t child = ::fork();
  if (child == 0) {
    InstallSignalHandlers();
    struct rlimit limit = {4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    AtomicOutputs out;
    out.Add((dir_ / "big.bvh").string(), std::string(100000, 'b'));
    try {
      out.Commit();
    } catch (const ResourceError& e) {
      const std::string m = e.what();
      ::_exit(m.find("big.bvh: error: cannot write: File too large (the file size limit, ulimit "
                     "-f, is 4096 bytes)") != std::string::npos
                  ? 42
                  : 1);
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(3);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 42) << status;
  EXPECT_TRUE(Others({}).empty()) << Joined(Others({}));
}

}  // namespace
}  // namespace mwarp::io
