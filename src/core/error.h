// mwarp errors.
//
// InputError is bad input from a user's file or command line: it carries the file, line and column
// (1-based; 0 where unknown) and a message that says what was expected and what was found. `main`
// prints what() once and exits with ExitCode::kBadInput. Programmer bugs use MWARP_ASSERT, which
// aborts with file:line; they are never used for anything a user's file can cause.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace mwarp {

// Process exit codes of `mwarp`, every command's: one table in README.md ("Exit codes") and in
// `mwarp --help`. Each value means one thing.
enum class ExitCode : int {
  kOk = 0,  // everything asked for was done (all constraints met; `mwarp diff`: the same)
  // `mwarp diff`: the clips differ beyond a tolerance, or in structure (as diff(1)). No other
  // command returns it.
  kDifferent = 1,
  kUsage = 2,            // bad command line
  kBadInput = 3,         // a clip, constraint, roles or limits file is malformed or inconsistent
  kUnreachable = 4,      // output written, but some constraints could not be met
  kIo = 5,               // a file could not be read or written (nothing was written)
  kRolesIncomplete = 6,  // `mwarp info`: some of the 18 roles could not be mapped
  // Resource exhausted: out of memory (std::bad_alloc), the file size limit (EFBIG; SIGXFSZ is
  // ignored), or an input without a size (pipe, device) longer than io::kMaxUnsizedInput.
  // Nothing was written.
  kResource = 7,
  // `mwarp batch`: some jobs failed (bad input, I/O, resources): their outputs were not written,
  // every other job's were (batch.h).
  kJobsFailed = 8,
  // A bug in mwarp: an unexpected exception (a failed MWARP_ASSERT aborts instead, SIGABRT). Its
  // own code, so that a script never takes a bug for an answer (`diff`'s 1, `info`'s 6).
  kInternal = 9,
};

class InputError : public std::runtime_error {
 public:
  // `file` is the path as the user gave it ("-" for standard input). line/column 1-based, 0 = none.
  InputError(std::string file, int line, int column, std::string message)
      : std::runtime_error(Format(file, line, column, message)),
        file_(std::move(file)),
        line_(line),
        column_(column),
        message_(std::move(message)) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  // The message without the "file:line:column: error: " prefix.
  const std::string& message() const { return message_; }

 private:
  static std::string Format(const std::string& file, int line, int column, const std::string& msg) {
    std::string s = file;
    if (line > 0) {
      s += ':' + std::to_string(line);
      if (column > 0) s += ':' + std::to_string(column);
    }
    s += ": error: ";
    s += msg;
    return s;
  }
  std::string file_;
  int line_;
  int column_;
  std::string message_;
};

// A command line that parsed but makes no sense (two outputs on standard output, a missing
// target). `main` prints "error: <message>" and exits with ExitCode::kUsage.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An output or input file could not be opened, read, written or renamed.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A resource ran out: memory, the file size limit, the bound on unsized inputs. what() is
// "path: error: reason" like IoError; `main` exits with ExitCode::kResource (also for a
// std::bad_alloc from anywhere).
class ResourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mwarp

#define MWARP_ASSERT(cond, msg)                                                                  \
  do {                                                                                           \
    if (!(cond)) {                                                                               \
      std::fprintf(stderr, "%s:%d: assertion failed: %s: %s\n", __FILE__, __LINE__, #cond, msg); \
      std::abort();                                                                              \
    }                                                                                            \
  } while (false)
