#include "io/io.h"

#include <dirent.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <new>
#include <optional>
#include <span>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "core/error.h"
#include "hash/sha256.h"

namespace mwarp::io {

namespace {

namespace fs = std::filesystem;

// ---- small helpers -----------------------------------------------------------------------------

// strerror_r comes in two shapes (XSI returns int, GNU returns the text); both are thread-safe.
[[maybe_unused]] const char* StrerrorText(int /*xsi_result*/, const char* buffer) { return buffer; }
[[maybe_unused]] const char* StrerrorText(const char* gnu_result, const char* /*buffer*/) {
  return gnu_result;
}
std::string Reason(int err) {
  char buffer[256] = {};
  return StrerrorText(::strerror_r(err, buffer, sizeof buffer), buffer);
}

class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&& o) noexcept {
    Reset(std::exchange(o.fd_, -1));
    return *this;
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { Reset(); }
  int get() const { return fd_; }
  void Reset(int fd = -1) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
  }
  // Closes the descriptor now; the errno of a failed close(), or 0.
  int Close() {
    const int fd = std::exchange(fd_, -1);
    return fd >= 0 && ::close(fd) != 0 && errno != EINTR ? errno : 0;
  }

 private:
  int fd_ = -1;
};

// 0, or the errno of the failed write.
int WriteAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), std::min<std::size_t>(bytes.size(), 1 << 30));
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return 0;
}

// 0, or the errno of the failed write: `views` in order, up to IOV_MAX pieces per writev(2) (an
// edit's output is thousands of pieces of the input and rewritten lines).
int WriteViews(int fd, std::span<const std::string_view> views) {
  constexpr std::size_t kMaxBatch = 1024;  // IOV_MAX on Linux
  constexpr std::size_t kMaxBytes = std::size_t{1} << 30;
  std::vector<struct iovec> iov;
  std::size_t next = 0;
  std::size_t skip = 0;  // bytes of views[next] already written
  while (next < views.size()) {
    iov.clear();
    std::size_t bytes = 0;
    for (std::size_t k = next; k < views.size() && iov.size() < kMaxBatch && bytes < kMaxBytes;
         ++k) {
      const std::string_view v = views[k].substr(k == next ? skip : 0);
      const std::size_t take = std::min(v.size(), kMaxBytes - bytes);
      if (take == 0 && !v.empty()) break;
      iov.push_back({const_cast<char*>(v.data()), take});
      bytes += take;
    }
    if (bytes == 0) {  // only empty views left
      ++next;
      skip = 0;
      continue;
    }
    const ssize_t n = ::writev(fd, iov.data(), static_cast<int>(iov.size()));
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;
    std::size_t left = static_cast<std::size_t>(n);
    while (next < views.size()) {  // past what was written
      const std::size_t rest = views[next].size() - skip;
      if (left < rest) {
        skip += left;
        break;
      }
      left -= rest;
      ++next;
      skip = 0;
    }
  }
  return 0;
}

// A failed write of `path`: the file size limit is a resource, everything else an I/O error.
[[noreturn]] void ThrowWriteError(const std::string& path, int err) {
  if (err == EFBIG) {
    struct rlimit limit {};
    std::string detail;
    if (::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
      detail = " (the file size limit, ulimit -f, is " + std::to_string(limit.rlim_cur) + " bytes)";
    }
    throw ResourceError(path + ": error: cannot write: " + Reason(err) + detail);
  }
  throw IoError(path + ": error: cannot write: " + Reason(err));
}

bool IsDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}
bool IsHex8(std::string_view s) {
  return s.size() == 8 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}
template <typename T>
bool ParseNumber(std::string_view s, T* out) {
  if (!IsDigits(s)) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Up to `limit` bytes of a small file (/proc entries, commit records); nullopt if it cannot be
// opened or read.
std::optional<std::string> ReadSmall(int dirfd, const char* path, std::size_t limit) {
  UniqueFd fd(::openat(dirfd, path, O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK));
  if (fd.get() < 0) return std::nullopt;
  std::string s;
  char buffer[4096];
  while (s.size() < limit) {
    const ssize_t n = ::read(fd.get(), buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      return std::nullopt;
    }
    if (n == 0) break;
    s.append(buffer, static_cast<std::size_t>(n));
  }
  return s;
}

// `path` is `folder` or lies inside it (both absolute, normalised).
bool Under(std::string_view path, std::string_view folder) {
  return path.substr(0, folder.size()) == folder &&
         (path.size() == folder.size() || path[folder.size()] == '/');
}

// ---- owners: who made a temporary file, and are they still running? --------------------------

struct Owner {
  std::string tag;               // 8 hex digits: this boot and pid namespace
  long pid = 0;                  // process id in that namespace
  unsigned long long start = 0;  // start time, clock ticks after boot; 0 = unknown (no /proc)
  std::string Text() const { return tag + "-" + std::to_string(pid) + "-" + std::to_string(start); }
};

// /proc/<pid>/stat: "pid (comm) state ppid ... starttime(22) ..."; comm may hold spaces and ')'.
struct ProcStat {
  char state = '?';
  unsigned long long start = 0;
};
std::optional<ProcStat> ReadProcStat(long pid) {
  const std::string path = "/proc/" + std::to_string(pid) + "/stat";
  const std::optional<std::string> text = ReadSmall(AT_FDCWD, path.c_str(), 4096);
  if (!text) return std::nullopt;
  const std::size_t close = text->rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::string_view rest = std::string_view(*text).substr(close + 1);
  ProcStat st;
  for (int field = 3; field <= 22; ++field) {
    while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
    const std::size_t end = std::min(rest.find(' '), rest.size());
    const std::string_view value = rest.substr(0, end);
    if (value.empty()) return std::nullopt;
    if (field == 3) st.state = value.front();
    if (field == 22 && !ParseNumber(value, &st.start)) return std::nullopt;
    rest.remove_prefix(end);
  }
  return st;
}

// SHA-256 of the boot id and the pid namespace: two owners with the same tag share one process
// table, so a pid and a start time identify a process among them.
const std::string& SystemTag() {
  static const std::string tag = [] {
    std::string id = ReadSmall(AT_FDCWD, "/proc/sys/kernel/random/boot_id", 256).value_or("");
    while (!id.empty() && (id.back() == '\n' || id.back() == ' ')) id.pop_back();
    if (id.empty()) {
      char host[256] = {};
      ::gethostname(host, sizeof host - 1);
      id = host;
    }
    struct stat ns {};
    if (::stat("/proc/self/ns/pid", &ns) == 0) id += "/pidns:" + std::to_string(ns.st_ino);
    return hash::Sha256Hex(id).substr(0, 8);
  }();
  return tag;
}

// This system's boot time (seconds since the epoch, /proc/stat "btime"); 0 if unknown.
long long BootTime() {
  static const long long boot = [] {
    const std::string text = ReadSmall(AT_FDCWD, "/proc/stat", 1 << 20).value_or("");
    const std::size_t at = text.find("\nbtime ");
    long long t = 0;
    if (at != std::string::npos) {
      const std::size_t begin = at + 7, end = text.find('\n', begin);
      if (!ParseNumber(std::string_view(text).substr(begin, end - begin), &t)) t = 0;
    }
    return t;
  }();
  return boot;
}

// This process (recomputed after a fork: the pid changes).
Owner Self() {
  static std::mutex mutex;
  static long cached_pid = 0;
  static unsigned long long cached_start = 0;
  const long pid = ::getpid();
  std::lock_guard<std::mutex> lock(mutex);
  if (pid != cached_pid) {
    const std::optional<ProcStat> st = ReadProcStat(pid);
    cached_pid = pid;
    cached_start = st ? st->start : 0;
  }
  return Owner{SystemTag(), pid, cached_start};
}

// True only when the owner certainly no longer runs (`file` is the file it left, for its mtime).
bool OwnerGone(const Owner& owner, const struct stat& file) {
  const Owner self = Self();
  if (owner.tag != self.tag) {
    // Another boot, pid namespace or machine: its process table is not ours to read. A file last
    // written before this system booted has no running owner here.
    const long long boot = BootTime();
    return boot > 0 && file.st_mtime < boot;
  }
  if (owner.pid == self.pid) return self.start != 0 && owner.start != self.start;
  if (const std::optional<ProcStat> st = ReadProcStat(owner.pid)) {
    return st->state == 'Z' || st->state == 'X' || st->start != owner.start;
  }
  // No /proc entry: gone unless the process exists all the same (/proc hidden: hidepid).
  return ::kill(static_cast<pid_t>(owner.pid), 0) != 0 && errno == ESRCH;
}

// ---- names
// ---------------------------------------------------------------------------------------

constexpr std::string_view kMark = ".mwarp-";
std::atomic<std::uint64_t> g_sequence{0};

std::string Hash8(std::string_view s) { return hash::Sha256Hex(s).substr(0, 8); }

std::size_t NameMax(int dirfd) {
  const long n = ::fpathconf(dirfd, _PC_NAME_MAX);
  return n > 0 && n < NAME_MAX ? static_cast<std::size_t>(n) : NAME_MAX;
}

// "." + the target's name (cut at a UTF-8 boundary to fit) + ".mwarp-" + suffix; "" when even
// an empty name would not fit NAME_MAX.
std::string Compose(std::string_view target, const std::string& suffix, std::size_t name_max) {
  const std::size_t fixed = 1 + kMark.size() + suffix.size();
  if (fixed > name_max) return {};
  std::size_t n = std::min(target.size(), name_max - fixed);
  while (n > 0 && n < target.size() && (static_cast<unsigned char>(target[n]) & 0xC0) == 0x80) --n;
  std::string name = ".";
  name += target.substr(0, n);
  name += kMark;
  name += suffix;
  return name;
}

std::string TempName(std::string_view target, const Owner& self, std::uint64_t seq,
                     std::size_t name_max) {
  return Compose(target, Hash8(target) + "-" + self.Text() + "-" + std::to_string(seq), name_max);
}
std::string RecordName(std::string_view primary, const Owner& self, std::uint64_t seq,
                       std::size_t name_max) {
  return Compose(primary, self.Text() + "-" + std::to_string(seq) + ".commit", name_max);
}
std::string LockName(std::string_view target, std::size_t name_max) {
  return Compose(target, Hash8(target) + ".lock", name_max);
}

struct ParsedName {
  enum class Kind { kNone, kTemp, kRecord, kLock } kind = Kind::kNone;
  std::string_view stem;         // the (possibly shortened) target name
  std::string_view target_hash;  // kTemp, kLock
  Owner owner;                   // kTemp, kRecord
};

ParsedName ParseName(std::string_view name) {
  ParsedName p;
  const std::size_t mark = name.rfind(kMark);
  if (name.empty() || name.front() != '.' || mark == std::string_view::npos || mark == 0) return p;
  std::string_view rest = name.substr(mark + kMark.size());
  std::vector<std::string_view> fields;
  bool record = false, lock = false;
  if (rest.size() > 7 && rest.substr(rest.size() - 7) == ".commit") {
    record = true;
    rest.remove_suffix(7);
  } else if (rest.size() > 5 && rest.substr(rest.size() - 5) == ".lock") {
    lock = true;
    rest.remove_suffix(5);
  }
  while (true) {
    const std::size_t dash = rest.find('-');
    fields.push_back(rest.substr(0, dash));
    if (dash == std::string_view::npos) break;
    rest.remove_prefix(dash + 1);
  }
  const std::string_view stem = name.substr(1, mark - 1);
  if (lock) {
    if (fields.size() != 1 || !IsHex8(fields[0])) return p;
    p.kind = ParsedName::Kind::kLock;
    p.stem = stem;
    p.target_hash = fields[0];
    return p;
  }
  const std::size_t at = record ? 0 : 1;  // a temporary file starts with the target's hash
  std::uint64_t seq = 0;
  if (fields.size() != at + 4 || (!record && !IsHex8(fields[0])) || !IsHex8(fields[at]) ||
      !ParseNumber(fields[at + 1], &p.owner.pid) || !ParseNumber(fields[at + 2], &p.owner.start) ||
      !ParseNumber(fields[at + 3], &seq)) {
    return p;
  }
  p.kind = record ? ParsedName::Kind::kRecord : ParsedName::Kind::kTemp;
  p.stem = stem;
  if (!record) p.target_hash = fields[0];
  p.owner.tag = std::string(fields[at]);
  return p;
}

// A temporary file's name names `target`: same hash, and its stem is the target's name or the
// start of it.
bool NamesTarget(const ParsedName& p, std::string_view target) {
  return target.substr(0, p.stem.size()) == p.stem && p.target_hash == Hash8(target);
}

// ---- the signal handler's list ------------------------------------------------------------------

// One file that a signal must deal with. The strings are set before the node is linked and not
// changed until it is unlinked, so the handler may read them.
struct CleanupNode {
  enum class Kind { kTemp, kRecord, kLock };
  CleanupNode(Kind k, int fd, std::string n, std::string t = {})
      : kind(k), dirfd(fd), name(std::move(n)), target(std::move(t)) {}
  const Kind kind;
  const int dirfd;                // the folder
  const std::string name;         // the file in it
  const std::string target;       // kTemp: the name it is renamed to
  bool rename_on_signal = false;  // kTemp past its commit point: the handler renames it
  CleanupNode* prev = nullptr;
  CleanupNode* next = nullptr;
  bool linked = false;
};

constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGABRT};
std::atomic_flag g_list_lock = ATOMIC_FLAG_INIT;
CleanupNode* g_list = nullptr;  // guarded by g_list_lock

sigset_t CleanupSignalSet() {
  sigset_t set;
  sigemptyset(&set);
  for (int sig : kCleanupSignals) sigaddset(&set, sig);
  return set;
}

// The list's lock from normal code: the clean-up signals are blocked on this thread first, so the
// handler never spins on a lock its own thread holds.
class ListGuard {
 public:
  ListGuard() {
    const sigset_t set = CleanupSignalSet();
    ::pthread_sigmask(SIG_BLOCK, &set, &old_);
    while (g_list_lock.test_and_set(std::memory_order_acquire)) std::this_thread::yield();
  }
  ~ListGuard() {
    g_list_lock.clear(std::memory_order_release);
    ::pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  ListGuard(const ListGuard&) = delete;
  ListGuard& operator=(const ListGuard&) = delete;

 private:
  sigset_t old_;
};

void Link(CleanupNode* n) {
  ListGuard guard;
  n->prev = nullptr;
  n->next = g_list;
  if (g_list != nullptr) g_list->prev = n;
  g_list = n;
  n->linked = true;
}

void Unlink(CleanupNode* n) {
  if (n == nullptr) return;
  ListGuard guard;
  if (!n->linked) return;
  if (n->prev != nullptr) n->prev->next = n->next;
  if (n->next != nullptr) n->next->prev = n->prev;
  if (g_list == n) g_list = n->next;
  n->linked = false;
}

extern "C" void CleanUpAndReraise(int sig) {
  const int saved_errno = errno;
  while (g_list_lock.test_and_set(std::memory_order_acquire)) {
  }
  // Commits past their commit point are finished, everything else of ours is removed; the commit
  // records only after the renames, the lock files last.
  for (CleanupNode* n = g_list; n != nullptr; n = n->next) {
    if (n->kind == CleanupNode::Kind::kTemp && n->rename_on_signal) {
      ::renameat(n->dirfd, n->name.c_str(), n->dirfd, n->target.c_str());
    }
  }
  for (CleanupNode::Kind kind :
       {CleanupNode::Kind::kTemp, CleanupNode::Kind::kRecord, CleanupNode::Kind::kLock}) {
    for (CleanupNode* n = g_list; n != nullptr; n = n->next) {
      if (n->kind == kind && !n->rename_on_signal) ::unlinkat(n->dirfd, n->name.c_str(), 0);
    }
  }
  g_list_lock.clear(std::memory_order_release);
  ::signal(sig, SIG_DFL);
  ::raise(sig);  // delivered with the default action when the handler returns
  errno = saved_errno;
}

// Outputs written to a file descriptor, whole, one at a time.
std::mutex g_descriptor_mutex;

// ---- where an output goes
// -------------------------------------------------------------------------

struct Target {
  enum class Kind { kDescriptor, kInPlace, kReplace };
  Kind kind = Kind::kReplace;
  int descriptor = -1;        // kDescriptor
  UniqueFd dir;               // kInPlace, kReplace: the folder holding the final name
  bool dir_readable = false;  // opened for reading (fsync, listing) rather than O_PATH
  std::string dir_path;       // its absolute path, symbolic links resolved
  std::string name;           // the final name in it
  std::size_t name_max = NAME_MAX;
  bool exists = false;
  struct stat st {};  // the existing file (kReplace: regular)
};

// "/dev/stdout", "/proc/self/fd/3" ...: the descriptor they stand for.
std::optional<int> DescriptorPath(const std::string& lexical) {
  if (lexical == "/dev/stdin") return 0;
  if (lexical == "/dev/stdout") return 1;
  if (lexical == "/dev/stderr") return 2;
  const std::string self_fd = "/proc/" + std::to_string(::getpid()) + "/fd/";
  for (const std::string_view prefix :
       {std::string_view("/dev/fd/"), std::string_view("/proc/self/fd/"),
        std::string_view("/proc/thread-self/fd/"), std::string_view(self_fd)}) {
    if (lexical.size() > prefix.size() && lexical.compare(0, prefix.size(), prefix) == 0) {
      int fd = -1;
      if (ParseNumber(std::string_view(lexical).substr(prefix.size()), &fd)) return fd;
    }
  }
  return std::nullopt;
}

std::string LexicalAbsolute(const std::string& path) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  return (ec ? fs::path(path) : abs).lexically_normal().string();
}

// "a FIFO", "a character device" ...: what a file of this mode is, for messages.
std::string FileKind(mode_t mode) {
  switch (mode & S_IFMT) {
    case S_IFIFO:
      return "a FIFO";
    case S_IFCHR:
      return "a character device";
    case S_IFBLK:
      return "a block device";
    case S_IFSOCK:
      return "a socket";
    case S_IFDIR:
      return "a directory";
    case S_IFLNK:
      return "a symbolic link";
    default:
      return "a regular file";
  }
}

// The absolute path of an open folder.
std::string FolderPath(int dirfd, const std::string& spelt) {
  char buffer[PATH_MAX + 1];
  const std::string link = "/proc/self/fd/" + std::to_string(dirfd);
  const ssize_t n = ::readlink(link.c_str(), buffer, PATH_MAX);
  if (n > 0 && buffer[0] == '/') return std::string(buffer, static_cast<std::size_t>(n));
  char* real = ::realpath(spelt.c_str(), nullptr);
  if (real == nullptr) return LexicalAbsolute(spelt);
  std::string s = real;
  std::free(real);
  return s;
}

// The folder at `path`, for reading when permitted (fsync, listing), else only for *at() calls.
UniqueFd OpenFolder(const std::string& path, bool* readable) {
  UniqueFd fd(::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  *readable = fd.get() >= 0;
  if (fd.get() < 0 && errno == EACCES)
    fd.Reset(::open(path.c_str(), O_PATH | O_DIRECTORY | O_CLOEXEC));
  return fd;
}

constexpr std::string_view kKernelFolders[] = {"/dev", "/proc", "/sys"};
constexpr std::string_view kSystemFolders[] = {"/etc", "/boot",  "/usr",   "/bin",    "/sbin",
                                               "/lib", "/lib32", "/lib64", "/libx32", "/run"};

bool InKernelFolder(const std::string& p) {
  if (Under(p, "/dev/shm")) return false;  // a tmpfs for ordinary files
  return std::any_of(std::begin(kKernelFolders), std::end(kKernelFolders),
                     [&](std::string_view f) { return Under(p, f); });
}
std::optional<std::string_view> SystemFolder(const std::string& p) {
  if (Under(p, "/run/user")) return std::nullopt;  // per-user runtime folders (XDG_RUNTIME_DIR)
  for (std::string_view f : kSystemFolders) {
    if (Under(p, f)) return f;
  }
  return std::nullopt;
}

// The next hop of a symbolic link found at `t` (absolute, or relative to its folder), unless the
// link lies in a sticky world-writable folder and belongs to neither this user nor the folder's
// owner.
std::string ReadLinkHop(const std::string& path, const Target& t) {
  struct stat dir_st {};
  if (::fstat(t.dir.get(), &dir_st) == 0 && (dir_st.st_mode & S_ISVTX) &&
      (dir_st.st_mode & S_IWOTH) && t.st.st_uid != ::geteuid() && t.st.st_uid != dir_st.st_uid) {
    throw IoError(path + ": error: refusing to follow the symbolic link " + t.dir_path + "/" +
                  t.name +
                  ": it lies in a sticky world-writable folder and belongs to "
                  "another user");
  }
  std::string link(PATH_MAX, '\0');
  const ssize_t n = ::readlinkat(t.dir.get(), t.name.c_str(), link.data(), link.size());
  if (n < 0) throw IoError(path + ": error: cannot read the symbolic link: " + Reason(errno));
  link.resize(static_cast<std::size_t>(n));
  return link.front() == '/' ? link : t.dir_path + "/" + link;
}

// Resolve's walk to the final name: opens its folder into `t` (name, folder, its path, NAME_MAX,
// the name's lstat) and follows symbolic links by hand, at most 40 (the link stays; its target
// is what is written), but not one planted in a sticky world-writable folder by a third user
// (fs.protected_symlinks). Returns false when a hop is a descriptor path (`t` then says which).
bool FollowToFinalName(const std::string& path, Target* t) {
  std::string current = path;
  for (int hops = 0;; ++hops) {
    if (hops > 40) {
      throw IoError(path + ": error: cannot resolve: " + Reason(ELOOP));
    }
    if (const std::optional<int> fd = DescriptorPath(LexicalAbsolute(current))) {
      t->kind = Target::Kind::kDescriptor;
      t->descriptor = *fd;
      return false;
    }
    const fs::path p(current);
    t->name = p.filename().string();
    const std::string folder = p.has_parent_path() ? p.parent_path().string() : ".";
    if (t->name.empty() || t->name == "." || t->name == "..") {
      throw IoError(path + ": error: is a directory, expected a file");
    }
    t->dir = OpenFolder(folder, &t->dir_readable);
    if (t->dir.get() < 0) {
      throw IoError(path + ": error: cannot create a temporary file in " + folder + ": " +
                    Reason(errno));
    }
    t->dir_path = FolderPath(t->dir.get(), folder);
    t->name_max = NameMax(t->dir.get());
    if (::fstatat(t->dir.get(), t->name.c_str(), &t->st, AT_SYMLINK_NOFOLLOW) != 0) {
      if (errno != ENOENT) throw IoError(path + ": error: cannot write: " + Reason(errno));
      t->exists = false;
      return true;
    }
    t->exists = true;
    if (!S_ISLNK(t->st.st_mode)) return true;
    current = ReadLinkHop(path, *t);
  }
}

// What an existing final name `full` may be: a regular file (false: replaced), a character
// device other than the memory and kernel-log ones, a FIFO or a socket (true: written in place);
// a directory or a block device is an IoError.
bool WrittenInPlace(const std::string& path, const std::string& full, const Target& t) {
  const mode_t type = t.st.st_mode & S_IFMT;
  if (type == S_IFDIR) throw IoError(path + ": error: is a directory, expected a file");
  if (type == S_IFBLK) {
    throw IoError(path + ": error: " + full + " is a block device; refusing to write to it");
  }
  if (type == S_IFCHR) {
    const unsigned minor_id = minor(t.st.st_rdev);
    if (major(t.st.st_rdev) == 1 && minor_id != 3 && minor_id != 5 && minor_id != 7 &&
        minor_id != 8 && minor_id != 9) {
      throw IoError(path + ": error: " + full +
                    " is a memory or kernel-log device; refusing to write to it");
    }
  }
  return type != S_IFREG;
}

// Where a regular file may not be created or replaced: inside a kernel file system (by its
// spelling `spelt` or where it resolves, `full`), or in a system folder reached only through a
// symbolic link.
void CheckReplaceable(const std::string& path, const std::string& full, const std::string& spelt) {
  if (InKernelFolder(full) || InKernelFolder(spelt)) {
    throw IoError(path + ": error: refusing to create or replace the regular file " + full +
                  ": inside /dev, /proc and /sys only devices, FIFOs and descriptor paths "
                  "(/dev/stdout, /proc/self/fd/N) are written");
  }
  if (const std::optional<std::string_view> sys = SystemFolder(full)) {
    if (!Under(spelt, *sys)) {
      throw IoError(path + ": error: refusing to write " + full +
                    ": the path reaches the system "
                    "folder " +
                    std::string(*sys) +
                    " through a symbolic link (name it directly "
                    "to mean it)");
    }
  }
}

Target Resolve(const std::string& path) {
  Target t;
  if (path == "-") {
    t.kind = Target::Kind::kDescriptor;
    t.descriptor = STDOUT_FILENO;
    return t;
  }
  const std::string spelt = LexicalAbsolute(path);
  if (!FollowToFinalName(path, &t)) return t;
  const std::string full = t.dir_path == "/" ? "/" + t.name : t.dir_path + "/" + t.name;
  if (t.exists && WrittenInPlace(path, full, t)) {
    t.kind = Target::Kind::kInPlace;  // character device, FIFO, socket
    return t;
  }
  CheckReplaceable(path, full, spelt);
  t.kind = Target::Kind::kReplace;
  return t;
}

// ---- locks
// ------------------------------------------------------------------------------------------

// The advisory lock of one target: `.<name>.mwarp-<hash>.lock` in its folder.
struct Lock {
  std::string dir_path;
  std::string name;  // the lock file's name
  int dirfd = -1;    // borrowed from a Target, or own_dir
  UniqueFd own_dir;  // a folder opened for a commit record's target
  UniqueFd fd;       // the locked file, once held
  std::unique_ptr<CleanupNode> node;
  bool operator<(const Lock& o) const {
    return std::tie(dir_path, name) < std::tie(o.dir_path, o.name);
  }
  bool operator==(const Lock& o) const { return dir_path == o.dir_path && name == o.name; }
};

void Acquire(Lock* lock) {
  const std::string shown = lock->dir_path + "/" + lock->name;
  while (true) {
    UniqueFd fd(::openat(lock->dirfd, lock->name.c_str(),
                         O_RDONLY | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666));
    if (fd.get() < 0) {
      throw IoError(shown + ": error: cannot create the lock file: " + Reason(errno));
    }
    while (::flock(fd.get(), LOCK_EX) != 0) {
      if (errno != EINTR) throw IoError(shown + ": error: cannot lock: " + Reason(errno));
    }
    // The previous holder may have removed (or another process replaced) the file meanwhile:
    // then this lock guards nothing; take the one that is there now.
    struct stat held {
    }, now{};
    if (::fstat(fd.get(), &held) == 0 &&
        ::fstatat(lock->dirfd, lock->name.c_str(), &now, AT_SYMLINK_NOFOLLOW) == 0 &&
        held.st_dev == now.st_dev && held.st_ino == now.st_ino) {
      lock->fd = std::move(fd);
      break;
    }
  }
  lock->node = std::make_unique<CleanupNode>(CleanupNode::Kind::kLock, lock->dirfd, lock->name);
  Link(lock->node.get());
}

void Release(Lock* lock) {
  if (lock->fd.get() < 0) return;
  Unlink(lock->node.get());
  lock->node.reset();
  ::unlinkat(lock->dirfd, lock->name.c_str(), 0);  // before unlocking: waiters see it is gone
  lock->fd.Reset();
}

// ---- commit records
// -------------------------------------------------------------------------------

struct Record {
  struct Entry {
    std::size_t folder = 0;  // index into folders
    std::string temp;
    std::string target;
    std::string before;  // Identity() of the target when the record was written
  };
  std::vector<std::string> folders;  // absolute paths; [0] holds the commit point
  std::vector<Entry> entries;
};

// What a target is, to tell whether a later commit replaced it: "none", or
// "<dev>:<inode>:<ctime s>.<ctime ns>" (the change time tells a reused inode number apart).
std::string Identity(int dirfd, const std::string& name) {
  struct stat st {};
  if (::fstatat(dirfd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) return "none";
  return std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino) + ":" +
         std::to_string(st.st_ctim.tv_sec) + "." + std::to_string(st.st_ctim.tv_nsec);
}

void PutField(std::string* s, std::string_view v) {
  *s += std::to_string(v.size());
  *s += ':';
  *s += v;
}

std::string Serialize(const Record& r) {
  std::string s = "mwarp-commit 1\n";
  for (const std::string& f : r.folders) {
    s += "F ";
    PutField(&s, f);
    s += '\n';
  }
  for (const Record::Entry& e : r.entries) {
    s += "E " + std::to_string(e.folder) + ' ';
    PutField(&s, e.temp);
    s += ' ';
    PutField(&s, e.target);
    s += ' ';
    PutField(&s, e.before);
    s += '\n';
  }
  s += "end\n";
  return s;
}

class Reader {
 public:
  explicit Reader(std::string_view s) : s_(s) {}
  bool Literal(std::string_view lit) {
    if (s_.substr(0, lit.size()) != lit) return false;
    s_.remove_prefix(lit.size());
    return true;
  }
  bool Number(std::size_t* n) {
    std::size_t len = 0;
    while (len < s_.size() && s_[len] >= '0' && s_[len] <= '9') ++len;
    if (!ParseNumber(s_.substr(0, len), n)) return false;
    s_.remove_prefix(len);
    return true;
  }
  bool Field(std::string* out) {
    std::size_t len = 0;
    if (!Number(&len) || !Literal(":") || len > s_.size()) return false;
    *out = std::string(s_.substr(0, len));
    s_.remove_prefix(len);
    return true;
  }
  bool AtEnd() const { return s_.empty(); }

 private:
  std::string_view s_;
};

// nullopt unless the record is complete (ends with "end").
std::optional<Record> ParseRecord(std::string_view text) {
  Reader in(text);
  if (!in.Literal("mwarp-commit 1\n")) return std::nullopt;
  Record r;
  while (true) {
    if (in.Literal("F ")) {
      std::string f;
      if (!in.Field(&f) || !in.Literal("\n")) return std::nullopt;
      r.folders.push_back(std::move(f));
    } else if (in.Literal("E ")) {
      Record::Entry e;
      if (!in.Number(&e.folder) || !in.Literal(" ") || !in.Field(&e.temp) || !in.Literal(" ") ||
          !in.Field(&e.target) || !in.Literal(" ") || !in.Field(&e.before) || !in.Literal("\n") ||
          e.folder >= r.folders.size()) {
        return std::nullopt;
      }
      r.entries.push_back(std::move(e));
    } else if (in.Literal("end\n") && in.AtEnd() && !r.folders.empty()) {
      return r;
    } else {
      return std::nullopt;
    }
  }
}

// Creates the commit record `name` in `dirfd` holding `bytes`. Not fsync()ed: it guards against
// the process dying (the page cache outlives it), not against power loss (io.h), and two more
// journal commits per run would cost more than the edit of a small clip (README "Hardening").
int WriteRecord(int dirfd, const std::string& name, std::string_view bytes) {
  UniqueFd fd(
      ::openat(dirfd, name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0644));
  if (fd.get() < 0) return errno;
  if (const int err = WriteAll(fd.get(), bytes)) return err;
  return fd.Close();
}

std::vector<std::string> ListFolder(int dirfd) {
  std::vector<std::string> names;
  const int fd = ::openat(dirfd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return names;
  DIR* dir = ::fdopendir(fd);
  if (dir == nullptr) {
    ::close(fd);
    return names;
  }
  while (const dirent* e = ::readdir(dir)) {
    const std::string_view n = e->d_name;
    if (n.size() > kMark.size() && n.front() == '.' && n.find(kMark) != std::string_view::npos) {
      names.emplace_back(n);
    }
  }
  ::closedir(dir);
  return names;
}

// ---- a commit's state
// ----------------------------------------------------------------------------

// The locks a commit holds, the folders it opened for them and the records it wrote. The
// destructor releases everything that is still held.
struct CommitLocks {
  std::vector<Lock> locks;  // sorted, distinct
  ~CommitLocks() { ReleaseAll(); }
  void ReleaseAll() {
    for (auto it = locks.rbegin(); it != locks.rend(); ++it) Release(&*it);
  }
  bool Holds(const std::string& dir_path, const std::string& lock_name) const {
    return std::any_of(locks.begin(), locks.end(), [&](const Lock& l) {
      return l.dir_path == dir_path && l.name == lock_name;
    });
  }
};

struct RecordFile {
  int dirfd = -1;
  std::string name;
  std::unique_ptr<CleanupNode> node;
};

}  // namespace

// ---- AtomicOutputs
// -------------------------------------------------------------------------------

struct AtomicOutputs::Pending {
  std::string path;
  std::string bytes;                    // owned bytes (Add with a string)
  std::vector<std::string_view> views;  // or the caller's pieces (Add with views)
  Target target;
  std::string temp;                        // the temporary file's name in target.dir, once made
  std::unique_ptr<CleanupNode> temp_node;  // linked while the temporary file may exist
  UniqueFd temp_fd;  // the temporary file, open from its writing to its fsync (SyncTemporaries)

  Pending(std::string p, std::string b) : path(std::move(p)), bytes(std::move(b)) {}
  Pending(std::string p, std::vector<std::string_view> v)
      : path(std::move(p)), views(std::move(v)) {}
  int Write(int fd) const {
    if (const int err = WriteAll(fd, bytes)) return err;
    return WriteViews(fd, views);
  }
  Pending(const Pending&) = delete;
  Pending& operator=(const Pending&) = delete;
  ~Pending() { RemoveTemp(); }
  void RemoveTemp() {
    temp_fd.Reset();
    if (!temp_node) return;
    ::unlinkat(target.dir.get(), temp.c_str(), 0);
    Unlink(temp_node.get());
    temp_node.reset();
    temp.clear();
  }
};

namespace {

using Pending = AtomicOutputs::Pending;

// Finishes or discards the interrupted commit described by `record` (found as `found_name` in
// `found_dir`); the caller holds every lock of its targets.
void Recover(const Record& record, const std::string& found_name,
             const std::vector<std::pair<std::string, int>>& open_folders) {
  std::vector<UniqueFd> owned;
  std::vector<int> dirfds;
  for (const std::string& f : record.folders) {
    int fd = -1;
    for (const auto& [path, dirfd] : open_folders) {
      if (path == f) fd = dirfd;
    }
    if (fd < 0) {
      bool readable = false;
      owned.push_back(OpenFolder(f, &readable));
      fd = owned.back().get();
    }
    dirfds.push_back(fd);
  }
  const std::optional<std::string> primary =
      dirfds[0] >= 0 ? ReadSmall(dirfds[0], found_name.c_str(), 1 << 20) : std::nullopt;
  if (primary && ParseRecord(*primary)) {  // past the commit point: roll forward
    for (const Record::Entry& e : record.entries) {
      const int fd = dirfds[e.folder];
      struct stat st {};
      if (fd < 0 || ::fstatat(fd, e.temp.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) continue;
      // Renamed already, or (a commit that did not see this record) replaced since: that part
      // is superseded, never put back over newer bytes.
      if (Identity(fd, e.target) != e.before) {
        ::unlinkat(fd, e.temp.c_str(), 0);
        continue;
      }
      if (::renameat(fd, e.temp.c_str(), fd, e.target.c_str()) != 0 && errno != ENOENT) {
        throw IoError(record.folders[e.folder] + "/" + e.target +
                      ": error: cannot finish an interrupted commit (" + e.temp +
                      "): " + Reason(errno));
      }
    }
    for (int fd : dirfds) {
      if (fd >= 0) ::fsync(fd);
    }
  }
  for (std::size_t i = record.folders.size(); i-- > 0;) {  // the commit point last
    if (dirfds[i] >= 0) ::unlinkat(dirfds[i], found_name.c_str(), 0);
  }
}

// One pass over the folders of the held locks: interrupted commits that touch a held target are
// recovered when all their targets are held, otherwise their locks are returned (to be taken
// before the next pass); then the held targets' temporary files whose owner is gone are removed.
std::vector<Lock> RecoverAndClean(const CommitLocks& held,
                                  const std::vector<std::pair<std::string, int>>& folders,
                                  const std::vector<std::pair<std::string, std::string>>& targets) {
  std::vector<Lock> missing;
  for (const auto& [dir_path, dirfd] : folders) {
    const std::vector<std::string> names = ListFolder(dirfd);
    const std::size_t name_max = NameMax(dirfd);
    // Commit records first: their temporary files must be renamed, not removed.
    for (const std::string& name : names) {
      const ParsedName p = ParseName(name);
      if (p.kind != ParsedName::Kind::kRecord) continue;
      struct stat st {};
      if (::fstatat(dirfd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode)) {
        continue;
      }
      const std::optional<std::string> text = ReadSmall(dirfd, name.c_str(), 1 << 20);
      const std::optional<Record> record = text ? ParseRecord(*text) : std::nullopt;
      if (!record) {
        // Incomplete: written by a process that died before its commit point (or that is
        // writing it right now, for targets we do not hold).
        if (OwnerGone(p.owner, st)) ::unlinkat(dirfd, name.c_str(), 0);
        continue;
      }
      // Complete, and naming a target whose lock is held: its owner cannot be committing (it
      // would hold that lock), even if it still shows in /proc while it exits.
      bool touches_held = false;
      std::vector<Lock> needed;
      for (const Record::Entry& e : record->entries) {
        const std::string& folder = record->folders[e.folder];
        bool readable = false;
        Lock lock;
        lock.dir_path = folder;
        if (folder == dir_path) {
          lock.dirfd = dirfd;
          lock.name = LockName(e.target, name_max);
        } else {
          lock.own_dir = OpenFolder(folder, &readable);
          lock.dirfd = lock.own_dir.get();
          if (lock.dirfd < 0) continue;  // that folder is gone: nothing to rename there
          lock.name = LockName(e.target, NameMax(lock.dirfd));
        }
        if (held.Holds(lock.dir_path, lock.name)) {
          touches_held = true;
        } else {
          needed.push_back(std::move(lock));
        }
      }
      if (!touches_held) continue;  // another commit's business
      if (needed.empty()) {
        Recover(*record, name, folders);
      } else {
        for (Lock& l : needed) missing.push_back(std::move(l));
      }
    }
    if (!missing.empty()) continue;
    for (const std::string& name : names) {
      const ParsedName p = ParseName(name);
      if (p.kind != ParsedName::Kind::kTemp) continue;
      // dir_path by an init-capture: clang before 16 cannot capture a structured binding.
      const bool ours =
          std::any_of(targets.begin(), targets.end(), [&p, &dir = dir_path](const auto& t) {
            return t.first == dir && NamesTarget(p, t.second);
          });
      struct stat st {};
      if (!ours || ::fstatat(dirfd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) continue;
      if (OwnerGone(p.owner, st)) ::unlinkat(dirfd, name.c_str(), 0);
    }
  }
  return missing;
}

// Takes the locks of `targets` (in the global order) and of every interrupted commit that touches
// one of them, finishes those commits and removes the targets' stale temporary files. `folders`
// receives the targets' readable folders (path, descriptor), for fsync after the renames.
void LockRecoverAndClean(const std::vector<const Target*>& targets, CommitLocks* held,
                         std::vector<std::pair<std::string, int>>* folders) {
  std::vector<std::pair<std::string, std::string>> names;  // folder path, target name
  std::vector<Lock> wanted;
  for (const Target* t : targets) {
    Lock lock;
    lock.dir_path = t->dir_path;
    lock.name = LockName(t->name, t->name_max);
    lock.dirfd = t->dir.get();
    wanted.push_back(std::move(lock));
    names.emplace_back(t->dir_path, t->name);
    const bool known = std::any_of(folders->begin(), folders->end(),
                                   [&](const auto& f) { return f.first == t->dir_path; });
    if (!known && t->dir_readable) folders->emplace_back(t->dir_path, t->dir.get());
  }
  while (true) {
    std::sort(wanted.begin(), wanted.end());
    wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
    held->locks = std::move(wanted);
    for (Lock& l : held->locks) Acquire(&l);
    std::vector<Lock> missing = RecoverAndClean(*held, *folders, names);
    if (missing.empty()) return;
    held->ReleaseAll();
    wanted = std::move(held->locks);
    for (Lock& l : missing) wanted.push_back(std::move(l));
  }
}

}  // namespace

void Recover(const std::vector<std::string>& paths) {
  InstallSignalHandlers();
  std::vector<Target> resolved;
  resolved.reserve(paths.size());
  for (const std::string& path : paths) {
    Target t = Resolve(path);
    if (t.kind == Target::Kind::kReplace) resolved.push_back(std::move(t));
  }
  std::vector<const Target*> targets;
  for (const Target& t : resolved) targets.push_back(&t);
  if (targets.empty()) return;
  CommitLocks held;
  std::vector<std::pair<std::string, int>> folders;
  LockRecoverAndClean(targets, &held, &folders);
}

namespace {

// Asks for transparent huge pages over the whole 2 MiB pages inside [data, data + size) of a fresh
// allocation (a hint: nothing happens where the kernel has none or the range holds no such page).
void AdviseHugePages(char* data, std::size_t size) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + size) & ~(kHuge - 1);
  if (first >= last) return;
  ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

}  // namespace

std::string ReadWholeFile(const std::string& path) {
  const bool stdin_path = path == "-";
  UniqueFd owned;
  int fd = STDIN_FILENO;
  if (!stdin_path) {
    // A descriptor path is the stream it stands for; any other path must be a regular file, and
    // is opened without waiting (a FIFO without a writer would block open() for ever).
    const bool stream = DescriptorPath(LexicalAbsolute(path)).has_value();
    owned.Reset(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | (stream ? 0 : O_NONBLOCK)));
    if (owned.get() < 0) throw IoError(path + ": error: cannot open for reading: " + Reason(errno));
    fd = owned.get();
    struct stat opened {};
    if (!stream && ::fstat(fd, &opened) == 0 && !S_ISREG(opened.st_mode) &&
        !S_ISDIR(opened.st_mode)) {
      throw IoError(path + ": error: is " + FileKind(opened.st_mode) +
                    ", not a regular file; to read a stream give '-' and redirect it (< " + path +
                    ")");
    }
    if (!stream) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  }
  struct stat st {};
  const bool have_stat = ::fstat(fd, &st) == 0;
  if (have_stat && S_ISDIR(st.st_mode)) {
    throw IoError(path + ": error: is a directory, expected a file");
  }
  // A regular file says how long it is; anything else (pipe, terminal, device, /proc file, whose
  // size reads 0) is read up to kMaxUnsizedInput.
  const bool sized = have_stat && S_ISREG(st.st_mode) && st.st_size > 0;
  std::string bytes;
  try {
    if (sized) {
      // Straight into the string, whole: no 64 KB buffer appended piece by piece, and the
      // string's memory in huge pages where the kernel has them (a 100 MB clip takes 50 page
      // faults instead of 25,000).
      const auto size = static_cast<std::size_t>(st.st_size);
      bytes.reserve(size);
      AdviseHugePages(bytes.data(), size);
      bytes.resize(size);
      std::size_t got = 0;
      while (got < size) {
        const ssize_t n =
            ::read(fd, bytes.data() + got, std::min<std::size_t>(size - got, std::size_t{1} << 30));
        if (n < 0) {
          if (errno == EINTR) continue;
          throw IoError(path + ": error: cannot read: " + Reason(errno));
        }
        if (n == 0) break;
        got += static_cast<std::size_t>(n);
      }
      if (got < size) {  // the file became shorter since fstat()
        bytes.resize(got);
        return bytes;
      }
      // A file that grew since fstat() is read on to its end below, as any other source.
    }
    char buffer[1 << 16];
    while (true) {
      const ssize_t n = ::read(fd, buffer, sizeof buffer);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw IoError(path + ": error: cannot read: " + Reason(errno));
      }
      if (n == 0) break;
      if (!sized && bytes.size() + static_cast<std::size_t>(n) > kMaxUnsizedInput) {
        throw ResourceError(path + ": error: input without a size (a pipe, device or /proc file) " +
                            "is longer than the maximum of " + std::to_string(kMaxUnsizedInput) +
                            " bytes; save it to a file first");
      }
      bytes.append(buffer, static_cast<std::size_t>(n));
    }
  } catch (const std::bad_alloc&) {
    throw ResourceError(
        path + ": error: out of memory reading " +
        (sized ? std::to_string(st.st_size) : "more than " + std::to_string(bytes.size())) +
        " bytes");
  }
  return bytes;
}

bool SameFile(const std::string& a, const std::string& b) {
  if (a == "-" || b == "-") return false;
  std::error_code ec;
  return std::filesystem::equivalent(a, b, ec) && !ec;
}

void InstallSignalHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : kCleanupSignals) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0 || (old.sa_flags & SA_SIGINFO) ||
          old.sa_handler != SIG_DFL) {
        continue;
      }
      struct sigaction sa {};
      sa.sa_handler = CleanUpAndReraise;
      sa.sa_mask = CleanupSignalSet();
      ::sigaction(sig, &sa, nullptr);
    }
    struct sigaction old {};
    if (::sigaction(SIGXFSZ, nullptr, &old) == 0 && !(old.sa_flags & SA_SIGINFO) &&
        old.sa_handler == SIG_DFL) {
      ::signal(SIGXFSZ, SIG_IGN);  // exceeding the file size limit: write() fails with EFBIG
    }
  });
}

AtomicOutputs::AtomicOutputs() = default;

AtomicOutputs::~AtomicOutputs() { Abandon(); }

void AtomicOutputs::Add(const std::string& path, std::string bytes) {
  pending_.push_back(std::make_unique<Pending>(path, std::move(bytes)));
}

void AtomicOutputs::Add(const std::string& path, std::vector<std::string_view> pieces) {
  pending_.push_back(std::make_unique<Pending>(path, std::move(pieces)));
}

void AtomicOutputs::Abandon() { pending_.clear(); }

namespace {

// Commit, first: where each output goes; two outputs to one place is a caller's mistake.
void ResolveOutputs(const std::vector<std::unique_ptr<Pending>>& pending) {
  for (auto& p : pending) p->target = Resolve(p->path);
  for (std::size_t i = 0; i < pending.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const Target& a = pending[i]->target;
      const Target& b = pending[j]->target;
      const bool same = a.kind == b.kind && (a.kind == Target::Kind::kDescriptor
                                                 ? a.descriptor == b.descriptor
                                                 : a.dir_path == b.dir_path && a.name == b.name);
      if (same) {
        throw UsageError("two outputs name the same file: '" + pending[j]->path + "' and '" +
                         pending[i]->path + "'");
      }
    }
  }
}

// A new temporary file beside p's target, open for writing: a fresh name per attempt (O_EXCL),
// its node linked for the signal handler before the file can exist and unlinked when the attempt
// fails. 0600 while an existing file's mode is not yet copied; else 0666 minus the umask.
UniqueFd CreateTemporary(Pending* p, const Owner& self) {
  const Target& t = p->target;
  const bool keep_mode = t.exists;
  UniqueFd fd;
  for (int attempt = 0;; ++attempt) {
    std::string temp = TempName(t.name, self, g_sequence.fetch_add(1), t.name_max);
    if (temp.empty()) {
      throw IoError(p->path + ": error: cannot create a temporary file in " + t.dir_path + ": " +
                    Reason(ENAMETOOLONG));
    }
    p->temp_node =
        std::make_unique<CleanupNode>(CleanupNode::Kind::kTemp, t.dir.get(), temp, t.name);
    p->temp = std::move(temp);
    Link(p->temp_node.get());
    fd.Reset(::openat(t.dir.get(), p->temp.c_str(),
                      O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW,
                      keep_mode ? 0600 : 0666));
    if (fd.get() >= 0) return fd;
    const int err = errno;
    Unlink(p->temp_node.get());
    p->temp_node.reset();
    p->temp.clear();
    if (err != EEXIST || attempt >= 100) {
      throw IoError(p->path + ": error: cannot create a temporary file in " + t.dir_path + ": " +
                    Reason(err));
    }
  }
}

// A replaced output's bytes in its temporary file, with the existing target's mode (and owner
// and group, where permitted), left open for SyncTemporaries.
void WriteTemporary(Pending* p, const Owner& self) {
  const Target& t = p->target;
  const bool keep_mode = t.exists;
  UniqueFd fd = CreateTemporary(p, self);
  if (const int err = p->Write(fd.get())) ThrowWriteError(p->path, err);
  if (keep_mode) {
    // Owner and group first (changing them clears set-id bits), where permitted.
    if ((t.st.st_uid != ::geteuid() || t.st.st_gid != ::getegid()) &&
        ::fchown(fd.get(), t.st.st_uid, t.st.st_gid) != 0) {
      [[maybe_unused]] const int ignored = ::fchown(fd.get(), static_cast<uid_t>(-1), t.st.st_gid);
    }
    if (::fchmod(fd.get(), t.st.st_mode & 07777) != 0) {
      throw IoError(p->path + ": error: cannot set the file mode: " + Reason(errno));
    }
  }
  p->temp_fd = std::move(fd);
}

// The temporary files of one commit fsync()ed and closed: complete and on disk before any rename.
// One sync point for all of them: the write-back of every file is started first
// (sync_file_range, a hint), so that their blocks are allocated in one journal transaction and the
// first fsync() commits it for all; each file is still fsync()ed, and its result checked.
void SyncTemporaries(const std::vector<Pending*>& replaced) {
  if (replaced.size() >= 2) {
    for (Pending* p : replaced) {
      [[maybe_unused]] const int hint =
          ::sync_file_range(p->temp_fd.get(), 0, 0, SYNC_FILE_RANGE_WRITE);
    }
  }
  for (Pending* p : replaced) {
    if (::fsync(p->temp_fd.get()) != 0) ThrowWriteError(p->path, errno);
    if (const int err = p->temp_fd.Close()) ThrowWriteError(p->path, err);
  }
}

// An output that is not replaced, written where it is: a descriptor whole under the process-wide
// mutex, a device or FIFO opened without O_CREAT (and refused if it became a regular file).
void WriteInPlace(Pending* p) {
  const Target& t = p->target;
  if (t.kind == Target::Kind::kDescriptor) {
    std::lock_guard<std::mutex> lock(g_descriptor_mutex);
    if (const int err = p->Write(t.descriptor)) ThrowWriteError(p->path, err);
  } else if (t.kind == Target::Kind::kInPlace) {
    UniqueFd fd(
        ::openat(t.dir.get(), t.name.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NOFOLLOW));
    if (fd.get() < 0) {
      throw IoError(p->path + ": error: cannot open for writing: " + Reason(errno));
    }
    struct stat now {};
    if (::fstat(fd.get(), &now) != 0 || S_ISREG(now.st_mode)) {
      throw IoError(p->path + ": error: changed into a regular file while being written");
    }
    if (const int err = p->Write(fd.get())) ThrowWriteError(p->path, err);
    if (const int err = fd.Close()) ThrowWriteError(p->path, err);
  }
}

// Removes a commit's records when it goes out of scope (after the renames, or on an error), the
// commit point last: they were written in the opposite order.
struct RecordsGuard {
  std::vector<RecordFile>* records;
  ~RecordsGuard() {
    for (RecordFile& r : *records) {
      if (!r.node) continue;
      ::unlinkat(r.dirfd, r.name.c_str(), 0);
      Unlink(r.node.get());
    }
  }
};

// With two or more renames: the commit record, in every folder involved, the one beside the
// first target (the commit point) last; each is in `records` (for RecordsGuard) before it is
// written. Past the commit point a signal finishes the renames rather than undoing them.
void WriteCommitRecords(const std::vector<Pending*>& replaced, const Owner& self,
                        std::vector<RecordFile>* records) {
  Record record;
  std::vector<const Target*> record_dirs;
  std::size_t name_max = NAME_MAX;
  for (Pending* p : replaced) {
    const Target& t = p->target;
    auto at = std::find(record.folders.begin(), record.folders.end(), t.dir_path);
    if (at == record.folders.end()) {
      record.folders.push_back(t.dir_path);
      record_dirs.push_back(&t);
      at = record.folders.end() - 1;
      name_max = std::min(name_max, t.name_max);
    }
    record.entries.push_back({static_cast<std::size_t>(at - record.folders.begin()), p->temp,
                              t.name, Identity(t.dir.get(), t.name)});
  }
  const std::string name =
      RecordName(replaced.front()->target.name, self, g_sequence.fetch_add(1), name_max);
  if (name.empty()) {
    throw IoError(replaced.front()->path +
                  ": error: cannot write a commit record: " + Reason(ENAMETOOLONG));
  }
  const std::string text = Serialize(record);
  for (std::size_t k = record_dirs.size(); k-- > 0;) {  // [0], the commit point, last
    const Target& t = *record_dirs[k];
    RecordFile r;
    r.dirfd = t.dir.get();
    r.name = name;
    r.node = std::make_unique<CleanupNode>(CleanupNode::Kind::kRecord, r.dirfd, name);
    Link(r.node.get());
    records->push_back(std::move(r));
    if (const int err = WriteRecord(t.dir.get(), name, text)) {
      throw IoError(t.dir_path + "/" + name +
                    ": error: cannot write a commit record: " + Reason(err));
    }
  }
  ListGuard guard;  // past the commit point: a signal finishes the renames
  for (Pending* p : replaced) p->temp_node->rename_on_signal = true;
}

// Renames every temporary file over its target, in order. A failed rename stops the signal
// handler from finishing the others and names the targets already replaced.
void RenameTemporaries(const std::vector<Pending*>& replaced) {
  std::string done;
  for (Pending* p : replaced) {
    Target& t = p->target;
    if (::renameat(t.dir.get(), p->temp.c_str(), t.dir.get(), t.name.c_str()) != 0) {
      const int err = errno;
      {
        ListGuard guard;
        for (Pending* q : replaced) {
          if (q->temp_node) q->temp_node->rename_on_signal = false;
        }
      }
      throw IoError(p->path + ": error: cannot replace the file: " + Reason(err) +
                    (done.empty() ? "" : " (already replaced: " + done + ")"));
    }
    Unlink(p->temp_node.get());
    p->temp_node.reset();
    p->temp.clear();
    done += (done.empty() ? "" : ", ") + p->path;
  }
}

// The renames of the replaced outputs, holding every target's lock (interrupted commits to them
// finished and their stale temporaries removed first), between the commit records (two or more
// renames), then the folders fsync()ed (or left to `folder_syncs`). Leaving, the records go first,
// then the locks.
void RenameIntoPlace(const std::vector<Pending*>& replaced, const Owner& self,
                     FolderSyncs* folder_syncs) {
  std::vector<const Target*> targets;
  for (Pending* p : replaced) targets.push_back(&p->target);
  CommitLocks held;
  std::vector<std::pair<std::string, int>> folders;
  LockRecoverAndClean(targets, &held, &folders);
  std::vector<RecordFile> records;
  RecordsGuard records_guard{&records};
  if (replaced.size() >= 2) WriteCommitRecords(replaced, self, &records);
  RenameTemporaries(replaced);
  for (const auto& [path, dirfd] : folders) {
    if (folder_syncs == nullptr || !folder_syncs->Defer(dirfd)) ::fsync(dirfd);
  }
  // records_guard removes the records (the commit point last), then `held` unlocks.
}

}  // namespace

void AtomicOutputs::Commit(FolderSyncs* folder_syncs) {
  InstallSignalHandlers();
  try {
    ResolveOutputs(pending_);
    // Every replaced output to its temporary file, complete and on disk, before anything else.
    const Owner self = Self();
    std::vector<Pending*> replaced;
    for (auto& p : pending_) {
      if (p->target.kind == Target::Kind::kReplace) {
        WriteTemporary(p.get(), self);
        replaced.push_back(p.get());
      }
    }
    SyncTemporaries(replaced);
    // Then the outputs that are not replaced: descriptors and devices/FIFOs, written in place.
    for (auto& p : pending_) {
      if (p->target.kind != Target::Kind::kReplace) WriteInPlace(p.get());
    }
    // Last the renames, holding every target's lock.
    if (!replaced.empty()) RenameIntoPlace(replaced, self, folder_syncs);
  } catch (...) {
    Abandon();
    throw;
  }
  pending_.clear();
}

// ---- folder syncs left to one point ----

struct FolderSyncs::State {
  std::mutex mutex;
  struct Folder {
    dev_t dev;
    ino_t ino;
    UniqueFd fd;
    bool dirty;
  };
  std::vector<Folder> folders;
};

FolderSyncs::FolderSyncs() : state_(std::make_unique<State>()) {}

FolderSyncs::~FolderSyncs() { Sync(); }

bool FolderSyncs::Defer(int dirfd) {
  struct stat st {};
  if (::fstat(dirfd, &st) != 0) return false;
  const std::lock_guard<std::mutex> lock(state_->mutex);
  for (State::Folder& f : state_->folders) {
    if (f.dev == st.st_dev && f.ino == st.st_ino) {
      f.dirty = true;
      return true;
    }
  }
  if (state_->folders.size() >= kMaxFolders) return false;
  UniqueFd fd(::fcntl(dirfd, F_DUPFD_CLOEXEC, 0));
  if (fd.get() < 0) return false;
  state_->folders.push_back({st.st_dev, st.st_ino, std::move(fd), true});
  return true;
}

void FolderSyncs::Sync() {
  const std::lock_guard<std::mutex> lock(state_->mutex);
  for (State::Folder& f : state_->folders) {
    if (!f.dirty) continue;
    ::fsync(f.fd.get());
    f.dirty = false;
  }
}

// ---- places and identities of paths --------------------------------------------------------

namespace {

std::string JoinPlace(const std::string& folder, std::string_view name) {
  std::string s = folder;
  if (s.empty() || s.back() != '/') s += '/';
  s += name;
  return s;
}

// The folder of an absolute, normalised place ("/a/b" -> "/a", "/a" -> "/").
std::string ParentPlace(const std::string& place) {
  const std::size_t slash = place.rfind('/');
  return slash == 0 || slash == std::string::npos ? "/" : place.substr(0, slash);
}

std::string DeviceInode(const struct stat& st) {
  return std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
}

constexpr int kMaxHops = 40;  // symbolic links followed per path, as the kernel's MAXSYMLINKS

}  // namespace

std::string PathResolver::Where(const std::string& path) {
  if (path.empty() || path == "-") return path;
  std::string absolute = path;
  if (path.front() != '/') {
    std::error_code ec;
    absolute = JoinPlace(fs::current_path(ec).string(), path);
  }
  const fs::path p(absolute);
  const std::string name = p.filename().string();
  if (name.empty() || name == "." || name == "..") return WhereFolder(absolute, 0);
  return WhereIn(WhereFolder(p.parent_path().string(), 0), name, 0);
}

// `name` in the folder whose place is `folder_where`: followed when it is a symbolic link.
std::string PathResolver::WhereIn(const std::string& folder_where, const std::string& name,
                                  int hops) {
  const std::string full = JoinPlace(folder_where, name);
  struct stat st {};
  if (hops >= kMaxHops || ::lstat(full.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return full;
  std::string link(PATH_MAX, '\0');
  const ssize_t n = ::readlink(full.c_str(), link.data(), link.size());
  if (n <= 0) return full;
  link.resize(static_cast<std::size_t>(n));
  const fs::path target(link.front() == '/' ? link : JoinPlace(folder_where, link));
  const std::string target_name = target.filename().string();
  if (target_name.empty() || target_name == "." || target_name == "..") {
    return WhereFolder(target.string(), hops + 1);
  }
  return WhereIn(WhereFolder(target.parent_path().string(), hops + 1), target_name, hops + 1);
}

// The place of a folder spelt `folder` (absolute): the kernel's answer when it exists, else its
// parent's place and its name (followed if it is a dangling link).
std::string PathResolver::WhereFolder(const std::string& folder, int hops) {
  if (hops == 0) {
    const auto it = folders_.find(folder);
    if (it != folders_.end()) return it->second;
  }
  std::string where;
  if (char* real = ::realpath(folder.c_str(), nullptr)) {
    where = real;
    std::free(real);
  } else {
    const fs::path normal = fs::path(folder).lexically_normal();
    std::string text = normal.string();
    while (text.size() > 1 && text.back() == '/') text.pop_back();
    if (text == "/" || text.empty() || hops >= kMaxHops) {
      where = text.empty() ? "/" : text;
    } else {
      const fs::path n(text);
      where = WhereIn(WhereFolder(n.parent_path().string(), hops), n.filename().string(), hops);
    }
  }
  if (hops == 0) folders_.emplace(folder, where);
  return where;
}

std::string PathResolver::Identity(const std::string& path) {
  if (path.empty() || path == "-" || DescriptorPath(LexicalAbsolute(path))) return "";
  const std::string where = Where(path);
  struct stat st {};
  if (::stat(where.c_str(), &st) == 0) return DeviceInode(st);
  // Not there yet: its deepest existing folder, and the names below it.
  std::string folder = ParentPlace(where);
  std::vector<std::string> missing = {fs::path(where).filename().string()};
  while (true) {
    const auto it = ids_.find(folder);
    std::string id;
    if (it != ids_.end()) {
      id = it->second;
    } else if (::stat(folder.c_str(), &st) == 0 || folder == "/") {
      id = DeviceInode(st);
      ids_.emplace(folder, id);
    }
    if (!id.empty()) {
      for (auto m = missing.rbegin(); m != missing.rend(); ++m) id += "/" + *m;
      return id;
    }
    missing.push_back(fs::path(folder).filename().string());
    folder = ParentPlace(folder);
  }
}

bool IsInside(std::string_view place, std::string_view folder) {
  if (folder == "/") return !place.empty() && place.front() == '/';
  return Under(place, folder);
}

void CheckOutputPath(const std::string& path) {
  if (path.empty() || path == "-" || DescriptorPath(LexicalAbsolute(path))) return;
  PathResolver resolver;
  const std::string where = resolver.Where(path);
  struct stat st {};
  if (::stat(ParentPlace(where).c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    Resolve(path);  // the folder exists: every rule, as a commit will apply them
    return;
  }
  CheckReplaceable(path, where, LexicalAbsolute(path));
}

void MakeOutputFolders(const std::string& path) {
  CheckOutputPath(path);
  if (path.empty() || path == "-" || DescriptorPath(LexicalAbsolute(path))) return;
  PathResolver resolver;
  const std::string folder = ParentPlace(resolver.Where(path));
  struct stat st {};
  if (::stat(folder.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return;
  // The deepest existing folder (the place has no symbolic link in its existing part), then
  // each missing one created in its parent and opened without following a link.
  std::vector<std::string> missing;
  std::string existing = folder;
  while (::stat(existing.c_str(), &st) != 0) {
    if (errno != ENOENT || existing == "/") {
      throw IoError(existing + ": error: cannot create the folder: " + Reason(errno));
    }
    missing.push_back(fs::path(existing).filename().string());
    existing = ParentPlace(existing);
  }
  if (!S_ISDIR(st.st_mode)) {
    throw IoError(existing + ": error: cannot create a folder in it: " + Reason(ENOTDIR));
  }
  bool readable = false;
  UniqueFd dir = OpenFolder(existing, &readable);
  if (dir.get() < 0) {
    throw IoError(existing + ": error: cannot open the folder: " + Reason(errno));
  }
  std::string at = existing;
  for (auto m = missing.rbegin(); m != missing.rend(); ++m) {
    at = JoinPlace(at, *m);
    if (::mkdirat(dir.get(), m->c_str(), 0777) != 0 && errno != EEXIST) {
      throw IoError(at + ": error: cannot create the folder: " + Reason(errno));
    }
    UniqueFd next(::openat(dir.get(), m->c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
    if (next.get() < 0 && errno == EACCES) {
      next.Reset(::openat(dir.get(), m->c_str(), O_PATH | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
    }
    if (next.get() < 0) {
      throw IoError(at + ": error: cannot open the folder it created: " + Reason(errno));
    }
    dir = std::move(next);
  }
  CheckOutputPath(path);  // the folders exist now: every rule, as a commit will apply them
}

// ---- Journal ---------------------------------------------------------------------------------

struct Journal::State {
  Target target;  // the results file: replaced at the end
  std::string lock_name, journal_name;
  UniqueFd lock, journal;
  std::unique_ptr<CleanupNode> lock_node;
  bool committed = false;
  State() = default;
  State(const State&) = delete;
  State& operator=(const State&) = delete;
  ~State() {
    if (lock.get() < 0) return;
    Unlink(lock_node.get());
    ::unlinkat(target.dir.get(), lock_name.c_str(), 0);  // before unlocking, as a commit lock
    lock.Reset();
  }
};

namespace {

// The run lock of a Journal's target, taken without waiting.
void TakeRunLock(const std::string& path, Journal::State* s) {
  const int dirfd = s->target.dir.get();
  const std::string shown = s->target.dir_path + "/" + s->lock_name;
  while (true) {
    UniqueFd fd(
        ::openat(dirfd, s->lock_name.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666));
    if (fd.get() < 0) {
      throw IoError(shown + ": error: cannot create the lock file: " + Reason(errno));
    }
    if (::flock(fd.get(), LOCK_EX | LOCK_NB) != 0) {
      if (errno == EINTR) continue;
      if (errno != EWOULDBLOCK) throw IoError(shown + ": error: cannot lock: " + Reason(errno));
      char holder[32] = {};
      const ssize_t n = ::pread(fd.get(), holder, sizeof holder - 1, 0);
      std::string pid(holder, n > 0 ? static_cast<std::size_t>(n) : 0);
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      throw IoError(path + ": error: another run (" + (IsDigits(pid) ? "pid " + pid : "mwarp") +
                    ") is writing this results file; run one at a time, or give each shard its "
                    "own results file (results-I.jsonl) and --merge them");
    }
    struct stat held {
    }, now{};
    if (::fstat(fd.get(), &held) == 0 &&
        ::fstatat(dirfd, s->lock_name.c_str(), &now, AT_SYMLINK_NOFOLLOW) == 0 &&
        held.st_dev == now.st_dev && held.st_ino == now.st_ino) {
      s->lock = std::move(fd);
      break;
    }
  }
  s->lock_node = std::make_unique<CleanupNode>(CleanupNode::Kind::kLock, dirfd, s->lock_name);
  Link(s->lock_node.get());
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(s->lock.get(), 0) == 0) {
    [[maybe_unused]] const ssize_t written = ::pwrite(s->lock.get(), pid.data(), pid.size(), 0);
  }
}

// The whole of an open file from its start.
std::string ReadAll(int fd, const std::string& shown) {
  std::string text;
  char buffer[1 << 16];
  for (off_t at = 0;;) {
    const ssize_t n = ::pread(fd, buffer, sizeof buffer, at);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(shown + ": error: cannot read: " + Reason(errno));
    }
    if (n == 0) return text;
    text.append(buffer, static_cast<std::size_t>(n));
    at += n;
  }
}

}  // namespace

Journal::Journal(const std::string& path, bool keep)
    : path_(path), state_(std::make_unique<State>()) {
  InstallSignalHandlers();
  MakeOutputFolders(path);
  State& s = *state_;
  s.target = Resolve(path);
  if (s.target.kind != Target::Kind::kReplace) {
    throw IoError(path +
                  ": error: a results file must be a regular file (it is replaced when the run "
                  "ends and read back by --resume), not a device, FIFO or descriptor");
  }
  const Target& t = s.target;
  s.lock_name = Compose(t.name, Hash8(t.name) + ".run", t.name_max);
  s.journal_name = Compose(t.name, Hash8(t.name) + ".journal", t.name_max);
  if (s.lock_name.empty() || s.journal_name.empty()) {
    throw IoError(path + ": error: cannot create the journal: " + Reason(ENAMETOOLONG));
  }
  TakeRunLock(path, &s);
  const std::string shown = t.dir_path + "/" + s.journal_name;
  s.journal.Reset(::openat(t.dir.get(), s.journal_name.c_str(),
                           O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC | O_NOFOLLOW, 0666));
  struct stat st {};
  if (s.journal.get() < 0 || ::fstat(s.journal.get(), &st) != 0 || !S_ISREG(st.st_mode)) {
    throw IoError(shown + ": error: cannot open the journal: " +
                  Reason(s.journal.get() < 0 ? errno : EINVAL));
  }
  if (!keep) {
    if (::ftruncate(s.journal.get(), 0) != 0) ThrowWriteError(shown, errno);
    return;
  }
  const std::string text = ReadAll(s.journal.get(), shown);
  const std::size_t end = text.rfind('\n');
  previous_ = end == std::string::npos ? "" : text.substr(0, end + 1);
  // A line cut short by a kill: end it, so that the next line starts on its own.
  if (!text.empty() && text.back() != '\n') Append("\n");
}

Journal::~Journal() = default;

std::string Journal::Peek(const std::string& path) {
  try {
    const Target t = Resolve(path);
    if (t.kind != Target::Kind::kReplace) return "";
    const std::string name = Compose(t.name, Hash8(t.name) + ".journal", t.name_max);
    const std::optional<std::string> text =
        name.empty() ? std::nullopt : ReadSmall(t.dir.get(), name.c_str(), kMaxUnsizedInput);
    const std::size_t end = text ? text->rfind('\n') : std::string::npos;
    return end == std::string::npos ? "" : text->substr(0, end + 1);
  } catch (const IoError&) {
    return "";  // no folder yet: no journal
  }
}

void Journal::Append(std::string_view text) {
  if (const int err = WriteAll(state_->journal.get(), text)) {
    ThrowWriteError(path_ + " (its journal " + state_->journal_name + ")", err);
  }
}

void Journal::Commit(std::string bytes) {
  AtomicOutputs out;
  out.Add(path_, std::move(bytes));
  out.Commit();
  ::unlinkat(state_->target.dir.get(), state_->journal_name.c_str(), 0);
  state_->journal.Reset();
  state_->committed = true;
}

}  // namespace mwarp::io
