#include "io/io.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.h"

namespace mwarp::io {

namespace {

std::string Reason() { return std::strerror(errno); }

bool WriteAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  return true;
}

// Temporary files that exist right now, for the signal handler: fixed storage, no allocation, so
// that the handler touches nothing but these bytes, unlink(), signal() and raise(), all
// async-signal-safe. A slot is marked used before mkstemp() fills its name in, and freed only after
// the file was renamed or removed (unlink of a name that no longer exists is harmless).
constexpr int kSlots = 16;
constexpr std::size_t kSlotPath = 4096;
struct TempSlot {
  volatile sig_atomic_t used = 0;
  char path[kSlotPath] = {};
};
TempSlot g_slots[kSlots];
// SIGABRT too: a failed MWARP_ASSERT inside Commit() must not leave temporaries behind.
constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGABRT};

extern "C" void RemoveTemporariesAndReraise(int sig) {
  for (TempSlot& slot : g_slots) {
    if (slot.used) ::unlink(slot.path);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// Installs the handler for each signal whose disposition is the default (an ignored signal, as
// SIGHUP under nohup, stays ignored). Once per process.
void InstallSignalCleanup() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  for (int sig : kCleanupSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction sa {};
    sa.sa_handler = RemoveTemporariesAndReraise;
    sigemptyset(&sa.sa_mask);
    for (int other : kCleanupSignals) sigaddset(&sa.sa_mask, other);
    ::sigaction(sig, &sa, nullptr);
  }
}

// A free slot holding `name` (a mkstemp template), or -1 when the name is too long or all are in
// use (the file is then still removed on every failure, just not on a signal).
int TakeSlot(const std::string& name) {
  if (name.size() >= kSlotPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    TempSlot& slot = g_slots[i];
    if (slot.used) continue;
    std::memcpy(slot.path, name.c_str(), name.size() + 1);
    std::atomic_signal_fence(std::memory_order_seq_cst);
    slot.used = 1;
    return i;
  }
  return -1;
}

void FreeSlot(int i) {
  if (i >= 0) g_slots[i].used = 0;
}

mode_t CurrentUmask() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return mask;
}

}  // namespace

std::string ReadWholeFile(const std::string& path) {
  const bool stdin_path = path == "-";
  const int fd = stdin_path ? STDIN_FILENO : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path + ": error: cannot open for reading: " + Reason());
  struct stat st {};
  if (!stdin_path && ::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    throw IoError(path + ": error: is a directory, expected a file");
  }
  std::string bytes;
  if (!stdin_path && st.st_size > 0) bytes.reserve(static_cast<size_t>(st.st_size));
  char buffer[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = Reason();
      if (!stdin_path) ::close(fd);
      throw IoError(path + ": error: cannot read: " + reason);
    }
    if (n == 0) break;
    bytes.append(buffer, static_cast<size_t>(n));
  }
  if (!stdin_path) ::close(fd);
  return bytes;
}

bool SameFile(const std::string& a, const std::string& b) {
  if (a == "-" || b == "-") return false;
  std::error_code ec;
  return std::filesystem::equivalent(a, b, ec) && !ec;
}

AtomicOutputs::~AtomicOutputs() { RemoveTemporaries(); }

void AtomicOutputs::Add(const std::string& path, std::string bytes) {
  pending_.push_back({path, std::move(bytes), {}});
}

void AtomicOutputs::RemoveTemporaries() {
  for (Pending& p : pending_) {
    if (!p.temp.empty()) ::unlink(p.temp.c_str());
    p.temp.clear();
    FreeSlot(p.slot);
    p.slot = -1;
  }
}

void AtomicOutputs::Commit() {
  // Outputs that are not regular files (standard output, /dev/null, /dev/full, a pipe) cannot be
  // replaced by a rename: they are written directly, after every temporary file is complete.
  for (Pending& p : pending_) {
    struct stat st {};
    p.direct = p.path == "-" || (::stat(p.path.c_str(), &st) == 0 && !S_ISREG(st.st_mode));
  }
  // 1. Every regular file output to a temporary file beside its target. A signal that stops the
  // process from here on removes the temporary files (InstallSignalCleanup).
  InstallSignalCleanup();
  for (Pending& p : pending_) {
    if (p.direct) continue;
    const std::filesystem::path target(p.path);
    const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : ".";
    std::string name = ".";  // built piecewise: gcc 12 warns falsely (-Wrestrict) on "." + string
    name += target.filename().string();
    name += ".mwarp-XXXXXX";
    std::string temp = (dir / name).string();
    p.slot = TakeSlot(temp);
    const int fd = ::mkstemp(p.slot >= 0 ? g_slots[p.slot].path : temp.data());
    if (p.slot >= 0) temp = g_slots[p.slot].path;
    if (fd < 0) {
      const std::string reason = Reason();
      RemoveTemporaries();
      throw IoError(p.path + ": error: cannot create a temporary file in " + dir.string() + ": " +
                    reason);
    }
    p.temp = temp;
    const bool ok = WriteAll(fd, p.bytes) && ::fsync(fd) == 0;
    const std::string reason = ok ? "" : Reason();
    ::fchmod(fd, 0666 & ~CurrentUmask());  // mkstemp makes 0600; give the usual mode
    if (::close(fd) != 0 || !ok) {
      const std::string why = ok ? Reason() : reason;
      RemoveTemporaries();
      throw IoError(p.path + ": error: cannot write: " + why);
    }
  }
  // 2. The direct outputs, then the renames.
  for (Pending& p : pending_) {
    if (!p.direct) continue;
    const bool is_stdout = p.path == "-";
    const int fd =
        is_stdout ? STDOUT_FILENO : ::open(p.path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    bool ok = fd >= 0 && WriteAll(fd, p.bytes);
    std::string reason = ok ? "" : Reason();
    if (fd >= 0 && !is_stdout && ::close(fd) != 0 && ok) {
      ok = false;
      reason = Reason();
    }
    if (!ok) {
      RemoveTemporaries();
      throw IoError(p.path + ": error: cannot write: " + reason);
    }
  }
  for (Pending& p : pending_) {
    if (p.direct) continue;
    if (::rename(p.temp.c_str(), p.path.c_str()) != 0) {
      const std::string reason = Reason();
      RemoveTemporaries();
      throw IoError(p.path + ": error: cannot replace the file: " + reason);
    }
    p.temp.clear();
    FreeSlot(p.slot);
    p.slot = -1;
  }
  pending_.clear();
}

}  // namespace mwarp::io
