// mwarp command line: CLI11 subcommands -> option structs -> cli::Run*() -> exit code.
//
// Errors: InputError prints its message once on standard error and exits 3, IoError exits 5,
// ResourceError and std::bad_alloc exit 7, a command-line error exits 2, anything else exits 1
// (see kExitCodes below and core/error.h). Help text that cannot be written (`--help >/dev/full`)
// exits 5.
//
// The commands live in src/cli (one file each, its options beside its run function); this file
// assembles them in help order, parses, and maps errors to exit codes. Adding a command: write
// src/cli/<name>.cc with Add<Name> (cli.h) and call it below.
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <new>
#include <string>
#include <system_error>
#include <vector>

#include "cli/cli.h"
#include "core/error.h"
#include "core/version.h"
#include "io/io.h"

namespace {

using mwarp::ExitCode;

constexpr const char* kExitCodes =
    "Exit codes:\n"
    "  0  success\n"
    "  1  mwarp diff: the clips differ\n"
    "  2  bad command line\n"
    "  3  bad input: a clip, constraint, roles or limits file is malformed or inconsistent\n"
    "  4  some constraints could not be met: output written anyway (with --strict: nothing "
    "written)\n"
    "  5  a file could not be read or written (nothing was written)\n"
    "  6  mwarp info: some of the 18 roles could not be mapped\n"
    "  7  resource exhausted: out of memory, the file size limit (ulimit -f), a thread or\n"
    "     process limit, or a stream (pipe, '-') longer than 1 GiB (nothing was written)\n"
    "  8  mwarp batch: some jobs failed (their outputs not written; every other job's were)\n"
    "  9  internal error (a bug in mwarp; a failed assertion aborts instead)\n";

int RunGuarded(const std::function<ExitCode()>& run) {
  try {
    return static_cast<int>(run());
  } catch (const mwarp::InputError& e) {
    spdlog::error("{}", e.what());
    return static_cast<int>(ExitCode::kBadInput);
  } catch (const mwarp::UsageError& e) {
    spdlog::error("error: {}", e.what());
    return static_cast<int>(ExitCode::kUsage);
  } catch (const mwarp::IoError& e) {  // "path: error: reason", like InputError
    spdlog::error("{}", e.what());
    return static_cast<int>(ExitCode::kIo);
  } catch (const mwarp::ResourceError& e) {  // "path: error: reason"
    spdlog::error("{}", e.what());
    return static_cast<int>(ExitCode::kResource);
  } catch (const std::bad_alloc&) {
    spdlog::error("error: out of memory");
    return static_cast<int>(ExitCode::kResource);
  } catch (const std::system_error& e) {
    // A thread that cannot be created (EAGAIN: a thread or process limit) or no memory for it.
    const std::error_code c = e.code();
    if (c == std::errc::resource_unavailable_try_again || c == std::errc::not_enough_memory) {
      spdlog::error("error: {} (a limit on threads or processes, or memory)", e.what());
      return static_cast<int>(ExitCode::kResource);
    }
    spdlog::error("internal error: {}", e.what());
    return static_cast<int>(ExitCode::kInternal);
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return static_cast<int>(ExitCode::kInternal);
  }
}

}  // namespace

int main(int argc, char** argv) {
  mwarp::io::InstallSignalHandlers();  // temporaries removed on a signal; SIGXFSZ ignored
  auto logger = spdlog::stderr_logger_mt("mwarp");  // thread-safe: edits may run in threads
  logger->set_pattern("%v");
  spdlog::set_default_logger(logger);

  CLI::App app{"mwarp: edit BVH motion with constraints (analytic IK + multilevel B-splines)",
               "mwarp"};
  app.footer(kExitCodes);
  app.set_version_flag("--version", "mwarp " + std::string(mwarp::kVersion));
  app.require_subcommand(1);
  app.fallthrough();  // -q / -v are accepted after the subcommand too
  bool quiet = false;
  bool verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print errors only");
  app.add_flag("-v,--verbose", verbose, "Print debugging detail");

  namespace cli = mwarp::cli;
  cli::Commands commands;
  cli::AddInfo(app, &commands);
  cli::AddPose(app, &commands);
  cli::AddDiff(app, &commands);
  cli::AddCheck(app, &commands);
  cli::AddSolve(app, &commands);
  cli::AddEdit(app, &commands);
  cli::AddPlot(app, &commands);
  cli::AddBatch(app, &commands);
  cli::AddContacts(app, &commands);
  cli::AddTerrain(app, &commands);
  cli::AddRetarget(app, &commands);

  // The first word that is not a flag names the command: an unknown one is named as such (CLI11
  // would only say that a subcommand is required).
  const CLI::App* command = nullptr;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.starts_with('-')) continue;
    std::string known;
    std::vector<std::string> names;
    for (const cli::Command& c : commands) {
      if (c.app->get_name() == word) command = c.app;
      names.push_back(c.app->get_name());
      known += (known.empty() ? "" : ", ") + c.app->get_name();
    }
    if (command == nullptr) {
      spdlog::error("error: unknown command '{}'{}; the commands are {} (mwarp --help)", word,
                    cli::DidYouMean(word, names), known);
      return static_cast<int>(ExitCode::kUsage);
    }
    break;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // An unknown option is named with the nearest known one (CLI11 only lists the extras).
    if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
      if (const std::string m = cli::UnknownOptionMessage(app, command, argc, argv); !m.empty()) {
        spdlog::error("error: {}", m);
        return static_cast<int>(ExitCode::kUsage);
      }
    }
    const int rc = app.exit(e);  // prints help, or the error with a hint
    std::cout.flush();
    if (std::fflush(stdout) != 0 || std::ferror(stdout) || !std::cout) {
      spdlog::error("error: cannot write to standard output: {}", std::strerror(errno));
      return static_cast<int>(ExitCode::kIo);
    }
    return rc == 0 ? 0 : static_cast<int>(ExitCode::kUsage);
  }
  spdlog::set_level(quiet     ? spdlog::level::err
                    : verbose ? spdlog::level::debug
                              : spdlog::level::info);

  for (const cli::Command& c : commands) {
    if (c.app->parsed()) return RunGuarded(c.run);
  }
  return static_cast<int>(ExitCode::kUsage);  // unreachable: require_subcommand(1)
}
