// File input and output for the commands: whole-file reads and atomic writes.
//
// Atomic write: the bytes go to a new temporary file in the target's own folder
// (".<name>.mwarp-XXXXXX"), are flushed to disk, and the temporary file is renamed over the target
// only when every byte was written. On any failure the temporary file is removed and the target is
// left as it was. Several outputs of one run are committed together (AtomicOutputs): all are
// written first, then renamed one after the other, so a failed write of one leaves all untouched.
// The path "-" means standard input / standard output. A target that exists and is not a regular
// file (/dev/null, /dev/full, a FIFO) is written in place, after all temporary files are complete.
// Signals: the first Commit() installs a handler for SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE
// and SIGABRT (each only if its disposition is still the default) that removes the temporary files
// that exist at that moment, using only async-signal-safe calls, then re-raises the signal with
// the default action, so a run stopped inside Commit() leaves the targets as they were and nothing
// beside them.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace mwarp::io {

// The whole file ("-" = standard input). Throws IoError naming the path and the reason.
std::string ReadWholeFile(const std::string& path);

// True when both paths name the same existing file (through symlinks, "./" or "..", hard links).
bool SameFile(const std::string& a, const std::string& b);

// Collects outputs, then writes them all or none. Not copyable; a destructor without Commit()
// removes whatever temporary files exist.
class AtomicOutputs {
 public:
  AtomicOutputs() = default;
  AtomicOutputs(const AtomicOutputs&) = delete;
  AtomicOutputs& operator=(const AtomicOutputs&) = delete;
  ~AtomicOutputs();

  // Queues `bytes` for `path` ("-" = standard output, written at Commit()).
  void Add(const std::string& path, std::string bytes);
  // Writes every queued output to its temporary file, then renames them over their targets.
  // Throws IoError (naming the path and the system's reason) and leaves no temporary file behind.
  void Commit();

 private:
  struct Pending {
    std::string path;
    std::string bytes;
    std::string temp;     // temporary file name once created
    bool direct = false;  // not a regular file: written in place (see Commit)
    int slot = -1;        // the temporary file's entry in the signal handler's table, or -1
  };
  void RemoveTemporaries();
  std::vector<Pending> pending_;
};

}  // namespace mwarp::io
