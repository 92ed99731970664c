// Running a program from a benchmark: its wall time and peak resident memory. Header-only, POSIX.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace mwarp::bench {

struct Run {
  double seconds = 0;      // wall time
  double peak_rss_mb = 0;  // the child's peak RSS (getrusage ru_maxrss), MiB
};

// Runs argv (argv[0] a path) in `dir` (empty: this process's folder) with standard output to
// /dev/null, and waits. Throws unless it exits 0 or 4 (mwarp: some constraints unmet, outputs
// written).
inline Run Spawn(const std::vector<std::string>& args, const std::filesystem::path& dir = {}) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  if (!dir.empty()) posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
    posix_spawn_file_actions_destroy(&actions);
    throw std::runtime_error("cannot start " + args[0]);
  }
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  Run r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.peak_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  if (!WIFEXITED(status) || (WEXITSTATUS(status) != 0 && WEXITSTATUS(status) != 4)) {
    throw std::runtime_error(args[0] + " failed with status " + std::to_string(status));
  }
  return r;
}

}  // namespace mwarp::bench
