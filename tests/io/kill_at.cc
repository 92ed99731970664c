// LD_PRELOAD library for tests/io/pair_test.sh: stops a real `mwarp edit` at an exact place in
// its commit. MWARP_TEST_KILL_AT=rename:N raises SIGKILL before the process's N-th renameat()
// (1: after the commit point, before the first rename; 2: between the renames of a BVH and its
// report; also inside a recovery's roll-forward), MWARP_TEST_KILL_AT=record-removal before the
// first unlinkat() of a commit record (after both renames). Unset: calls pass straight through.
#include <dlfcn.h>
#include <signal.h>

#include <atomic>
#include <cstdlib>
#include <cstring>

namespace {

int KillAtRename() {
  static const int n = [] {
    const char* v = std::getenv("MWARP_TEST_KILL_AT");
    return v != nullptr && std::strncmp(v, "rename:", 7) == 0 ? std::atoi(v + 7) : 0;
  }();
  return n;
}

bool KillAtRecordRemoval() {
  static const bool on = [] {
    const char* v = std::getenv("MWARP_TEST_KILL_AT");
    return v != nullptr && std::strcmp(v, "record-removal") == 0;
  }();
  return on;
}

std::atomic<int> g_renames{0};

}  // namespace

extern "C" int renameat(int olddirfd, const char* oldpath, int newdirfd, const char* newpath) {
  using Fn = int (*)(int, const char*, int, const char*);
  static const Fn real = reinterpret_cast<Fn>(::dlsym(RTLD_NEXT, "renameat"));
  if (KillAtRename() > 0 && g_renames.fetch_add(1) + 1 == KillAtRename()) ::raise(SIGKILL);
  return real(olddirfd, oldpath, newdirfd, newpath);
}

extern "C" int unlinkat(int dirfd, const char* path, int flags) {
  using Fn = int (*)(int, const char*, int);
  static const Fn real = reinterpret_cast<Fn>(::dlsym(RTLD_NEXT, "unlinkat"));
  const std::size_t n = std::strlen(path);
  if (KillAtRecordRemoval() && n > 7 && std::strcmp(path + n - 7, ".commit") == 0) {
    ::raise(SIGKILL);
  }
  return real(dirfd, path, flags);
}
