#include "io/io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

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
  }
}

void AtomicOutputs::Commit() {
  // 1. Every file output to a temporary file beside its target.
  for (Pending& p : pending_) {
    if (p.path == "-") continue;
    const std::filesystem::path target(p.path);
    const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : ".";
    std::string temp = (dir / ("." + target.filename().string() + ".mwarp-XXXXXX")).string();
    const int fd = ::mkstemp(temp.data());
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
  // 2. Standard output, then the renames.
  for (Pending& p : pending_) {
    if (p.path != "-") continue;
    if (!WriteAll(STDOUT_FILENO, p.bytes)) {
      const std::string reason = Reason();
      RemoveTemporaries();
      throw IoError("-: error: cannot write to standard output: " + reason);
    }
  }
  for (Pending& p : pending_) {
    if (p.path == "-") continue;
    if (::rename(p.temp.c_str(), p.path.c_str()) != 0) {
      const std::string reason = Reason();
      RemoveTemporaries();
      throw IoError(p.path + ": error: cannot replace the file: " + reason);
    }
    p.temp.clear();
  }
  pending_.clear();
}

}  // namespace mwarp::io
