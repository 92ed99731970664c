// File input and output for the commands: bounded whole-file reads and atomic, consistent writes.
// Safe to use from several threads at once and from several processes on the same folders and
// destinations (Linux; the names below are part of the contract, README "Hardening").
//
// Reading. ReadWholeFile reads a regular file of known size whole (a failed allocation is a
// ResourceError), straight into the string it returns (one read(2) per GiB; transparent huge pages
// asked for with madvise, so a 100 MB clip costs tens of page faults, not 25,000). Streams are read
// only from "-" and the descriptor paths (/dev/stdin, /dev/fd/N, /proc/self/fd/N,
// /proc/thread-self/fd/N: a shell's pipe or `<(...)`): a path naming a FIFO, a character or block
// device or a socket is refused (IoError) without waiting for a writer, so `mwarp terrain` on a
// FIFO named as a height map, or `mwarp info /dev/zero`, ends at once. A source without a size
// (those streams, a /proc file) is read up to kMaxUnsizedInput bytes; more is a ResourceError
// (`mwarp info - </dev/zero` ends instead of filling memory).
//
// Which file, and where (PathResolver): a path's place is where the kernel would take it, with
// the symbolic links of the part that exists resolved (folders, and a final name that is a link,
// dangling or not) and the names not created yet appended; its identity is the device and inode
// of the file when it exists, else of its deepest existing folder plus the names below it. So
// every spelling of one file (a symbolic link, a symlinked folder, "./", a hard link) has one
// identity: this is what "an output names an input" and "two jobs write one file" compare.
//
// Checked before anything is created (CheckOutputPath, MakeOutputFolders): an output whose
// folders do not exist yet gets the refusals below for the place it would have, and the missing
// folders are created one at a time, each in its parent opened without following a symbolic
// link (mkdirat, openat O_NOFOLLOW), only after that check; the path is checked again once they
// exist.
//
// Where an output goes (the path is resolved first, the final component by hand so that symbolic
// links are seen, the folders by the kernel):
//  - "-", /dev/stdout, /dev/stderr, /dev/stdin, /dev/fd/N, /proc/self/fd/N, /proc/thread-self/fd/N
//    and /proc/<own pid>/fd/N: written to that file descriptor as it is (its offset, its append
//    mode; a pipe stays a pipe), never opened or renamed over.
//  - an existing character device or FIFO (also reached through symbolic links): opened for
//    writing and written in place (no O_CREAT, no O_TRUNC). Refused: block devices, and the memory
//    and kernel-log devices (major 1 other than null, zero, full, random, urandom: /dev/mem,
//    /dev/kmem, /dev/port, /dev/kmsg). A socket cannot be opened and is an IoError.
//  - anything else inside /dev, /proc or /sys (by its spelling or where it resolves): refused, so
//    no regular file is ever created in, or renamed into, a kernel file system.
//  - a path that reaches one of the system folders /etc, /boot, /usr, /bin, /sbin, /lib, /lib32,
//    /lib64, /libx32, /run (not /run/user/) only through a symbolic link (its spelling does not
//    start with that folder, where it resolves does): refused. Spelt out directly it is allowed.
//  - a symbolic link found in a sticky world-writable folder (/tmp) and owned by neither this user
//    nor the folder's owner: refused (what the kernel's fs.protected_symlinks does for open()).
//  - otherwise (a regular file, a new name, or a symbolic link to either): replaced atomically.
//    A symbolic link is kept: its final target is replaced, in the target's folder. A directory
//    is an IoError. Hard links of the old file keep the old bytes (rename replaces one name).
//
// Atomic replacement, for each output: the bytes go to a new temporary file in the target's folder
//   .<name>.mwarp-<D>-<T>-<pid>-<start>-<seq>
// created with O_EXCL (D: the first 8 hex digits of SHA-256 of the target's name; T: the first 8
// of SHA-256 of "<boot id>/pidns:<inode>", the contents of /proc/sys/kernel/random/boot_id without
// its newline and the inode number of /proc/self/ns/pid in decimal; pid in decimal; start: the
// process start time, /proc/<pid>/stat field 22, in decimal; seq: a per-process counter in
// decimal, so threads and processes never pick the same name). <name> is cut short (at a UTF-8
// boundary) when the whole would exceed the folder's NAME_MAX, so targets of up to NAME_MAX bytes
// work. The temporary file is written and fsync()ed; if the target exists, its permission bits are
// copied (and owner and group, where the process may); a new file gets 0666 minus the umask (the
// umask is never read or changed). Then, holding the target's lock, the temporary file is renamed
// over the target and the folder is fsync()ed (by a FolderSyncs, when the caller gives one: once
// for a group of commits). The temporary files of one commit are written first, then synced
// together (their write-back started at once, then each fsync()ed), so that one journal commit
// of the file system covers them all.
//
// Several outputs of one AtomicOutputs are committed together: all temporary files complete, then
// the in-place outputs, then the renames. While it renames, a commit holds an advisory lock
// (flock) on every target's lock file `.<name>.mwarp-<D>.lock` beside the target, taken in one
// global order (folder path, then name) so commits cannot deadlock; commits to the same targets
// (threads or processes) are thereby serialised, and the last one to commit owns them all. The
// lock file is removed by its holder before it unlocks (a waiter that then finds its lock file
// unlinked or replaced opens the new one and waits again), so lock files exist only during a
// commit or after a process was killed in one; the next commit on that target removes it.
// With two or more renames, a commit record `.<name>.mwarp-<T>-<pid>-<start>-<seq>.commit`
// (listing the folders, temporary files, targets and each target's identity: device, inode,
// change time) is written in every folder involved before the first rename (the one beside the
// first target last: its presence, complete, is the commit point) and removed after the last. A
// process killed between the renames (SIGKILL, a crash) thus leaves a record; the next commit
// that locks one of its targets finds it, locks all of its targets, and rolls the commit forward
// (renames the temporary files that still exist, onto targets that nothing replaced since), so
// the targets do not stay a mix of two commits. Records without the commit point are discarded.
// The record is not fsync()ed (two more journal commits per run, measured +16 ms on a 20 ms edit):
// after a power loss every output is still complete (temporaries are fsync()ed before the
// renames), but a pair may mix two commits; the report's output.sha256 shows it.
//
// Stale temporaries: every commit, holding a target's lock, removes that target's temporary
// files (and dead records) whose owner is gone: same T and no process <pid> with that start time
// (so a reused pid is not mistaken for the owner); for another T (another boot, another pid
// namespace or machine), a file last modified before this system booted. A folder that cannot be
// listed (write and search permission only) is not cleaned.
//
// Signals: InstallSignalHandlers() (called by main, and by the first Commit()) installs a handler
// for SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE and SIGABRT (each only if its disposition is still
// the default; an ignored SIGHUP under nohup stays ignored) and ignores SIGXFSZ, so that exceeding
// the file size limit is a write error (EFBIG, a ResourceError) rather than death. The handler, on
// whichever thread the signal lands, walks a list of every thread's files that exist at that
// moment, using only async-signal-safe calls (an atomic spin lock, renameat, unlinkat): it
// finishes commits past their commit point (renames), removes every other temporary file, the
// commit records and the lock files held, restores errno, then re-raises the signal with the
// default action. The list has no fixed size: each file is a node allocated by its AtomicOutputs
// outside the handler (the bound is memory; a failed allocation is a ResourceError before the
// file is created, never an unprotected file). Threads add and remove nodes with these signals
// blocked, so the handler never waits on its own thread.
//
// A file that a long run appends to and replaces at its end (Journal: mwarp batch's results
// file): the run holds an exclusive lock `.<name>.mwarp-<D>.run` beside the target for its whole
// length, taken without waiting (a second run on the same target is an IoError naming the pid
// that holds it; the lock file holds that pid and is removed when released, also by the signal
// handler). Lines go to the journal `.<name>.mwarp-<D>.journal` beside the target, one write(2)
// each (not fsync()ed); the target itself is committed like any output (temporary, fsync, the
// target's commit lock, rename) only when the run ends, and then the journal is removed. So the
// previous complete file stays until the new one is whole, and a killed run leaves its journal
// for the next one to read (Journal::previous()).
//
// Errors: IoError "path: error: reason" (exit 5); ResourceError for EFBIG and exhausted memory
// (exit 7); UsageError when two outputs name the same place (exit 2). After any error no
// temporary file of this commit is left; targets not yet renamed are as they were.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace mwarp::io {

// Largest input read from a source without a size (pipe, terminal, character device, /proc file):
// 1 GiB, three times the largest clip we know of in use (300 MB). Regular files have no limit
// beyond memory.
inline constexpr std::size_t kMaxUnsizedInput = std::size_t{1} << 30;

// The whole file ("-" = standard input). Throws IoError naming the path and the reason, or
// ResourceError (out of memory, or an unsized source longer than kMaxUnsizedInput).
std::string ReadWholeFile(const std::string& path);

// True when both paths name the same existing file (through symlinks, "./" or "..", hard links).
bool SameFile(const std::string& a, const std::string& b);

// Places and identities of paths (see above), with the folders' answers kept: one resolver for
// many paths of one moment (a manifest's) costs about one lstat() per path. Not thread-safe.
class PathResolver {
 public:
  // The absolute, normalised place of `path`: symbolic links of the existing part resolved (at
  // most 40 hops, then the rest lexically), names that do not exist yet appended as spelt. "-"
  // stays "-". Never throws: a folder that cannot be searched ends the resolution there.
  std::string Where(const std::string& path);
  // "<device>:<inode>" of the file at Where(path) when it exists, else "<device>:<inode>/<names>"
  // of its deepest existing folder and the names below it; "" for "-" and descriptor paths
  // (/dev/stdout, /dev/fd/N ...), which name no file.
  std::string Identity(const std::string& path);

 private:
  std::string WhereFolder(const std::string& folder, int hops);
  std::string WhereIn(const std::string& folder_where, const std::string& name, int hops);
  std::unordered_map<std::string, std::string> folders_;  // absolute spelt folder -> its Where
  std::unordered_map<std::string, std::string> ids_;      // Where of a folder -> its identity
};

// `place` (a PathResolver::Where) is `folder` (another) or lies inside it.
bool IsInside(std::string_view place, std::string_view folder);

// The refusals of an output at `path` (see above), also when its folders do not exist yet: for
// the place the file would have. Creates nothing. Throws IoError.
void CheckOutputPath(const std::string& path);
// CheckOutputPath, then the missing folders of `path` (0777 minus the umask), each created in
// its opened parent (no symbolic link followed), then the check again. Nothing for "-" and
// descriptor paths. Throws IoError.
void MakeOutputFolders(const std::string& path);

// A results file written over a long run (see above). One object per run; not thread-safe.
class Journal {
 public:
  // Checks `path` as an output, creates its missing folders, takes its run lock (IoError when
  // another run holds it) and opens its journal: with `keep`, the lines an earlier, interrupted
  // run left there are kept (previous()); without, the journal starts empty. The target must be
  // (or become) a regular file: a device, FIFO or descriptor is an IoError.
  Journal(const std::string& path, bool keep);
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  ~Journal();  // the journal file stays unless Commit() succeeded; the run lock is released

  // The complete lines ('\n'-terminated) an earlier run left in the journal (empty without keep).
  const std::string& previous() const { return previous_; }
  // Appends `text` (whole lines) to the journal with one write(2). Throws IoError.
  void Append(std::string_view text);
  // Replaces the target by `bytes` atomically (AtomicOutputs), then removes the journal.
  void Commit(std::string bytes);
  // The complete lines of the journal an interrupted run left beside `path`, read without the
  // lock and creating nothing (a dry run); "" when there is none.
  static std::string Peek(const std::string& path);

  struct State;  // io.cc

 private:
  std::string path_;
  std::string previous_;
  std::unique_ptr<State> state_;
};

// Installs the clean-up signal handler and ignores SIGXFSZ (see above). Once per process; any
// thread; later calls do nothing.
void InstallSignalHandlers();

// What every Commit() does first for its targets, on its own: holding their locks, finishes the
// commits to them that a kill interrupted (and so any commit sharing a target with them) and
// removes their stale temporary files. Paths not replaced by renames (descriptors, devices,
// FIFOs) are ignored. For readers of an output pair that must see it whole, and batch resumption.
// Throws IoError / UsageError like Commit().
void Recover(const std::vector<std::string>& paths);

// The folder fsync()s of many commits left to one point (mwarp batch: a group of jobs), so that
// a commit that renames into a folder already waiting for its sync costs no sync of its own. The
// renames a commit made are durable once Sync() (or the destructor) returned; until then a power
// loss may undo them (each output is still whole: its temporary file was fsync()ed before the
// rename), never a crash or kill of the process. At most kMaxFolders distinct folders wait; a
// commit into another is synced at once. Thread-safe.
class FolderSyncs {
 public:
  static constexpr std::size_t kMaxFolders = 64;
  FolderSyncs();
  FolderSyncs(const FolderSyncs&) = delete;
  FolderSyncs& operator=(const FolderSyncs&) = delete;
  ~FolderSyncs();  // Sync()
  // fsync()s every folder a commit renamed into since the last Sync(), once each.
  void Sync();
  // Takes the folder open as `dirfd` (kept open: a duplicate) into the next Sync(); false when it
  // cannot (kMaxFolders reached, no descriptor left): then the caller syncs it itself.
  bool Defer(int dirfd);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Collects outputs, then writes them all or none. Not copyable. Distinct objects may be used from
// distinct threads at the same time (also on the same targets); one object is for one thread.
// A destructor without Commit() removes whatever temporary files exist.
class AtomicOutputs {
 public:
  AtomicOutputs();
  AtomicOutputs(const AtomicOutputs&) = delete;
  AtomicOutputs& operator=(const AtomicOutputs&) = delete;
  ~AtomicOutputs();

  // Queues `bytes` for `path` ("-" = standard output); nothing is touched until Commit().
  void Add(const std::string& path, std::string bytes);
  // Queues the concatenation of `pieces` (not copied: the memory they view must stay valid and
  // unchanged until Commit() returns or this object is destroyed).
  void Add(const std::string& path, std::vector<std::string_view> pieces);
  // Writes every queued output as described above. Throws IoError / ResourceError / UsageError
  // and leaves no temporary file behind. Outputs written to a file descriptor are written whole
  // under a process-wide mutex, so concurrent commits to standard output do not interleave. With
  // `folder_syncs`, the folders' fsync() after the renames is left to it (see FolderSyncs).
  void Commit(FolderSyncs* folder_syncs = nullptr);

  struct Pending;  // one queued output (io.cc)

 private:
  void Abandon();  // removes this commit's temporary files and records, releases its locks
  std::vector<std::unique_ptr<Pending>> pending_;
};

}  // namespace mwarp::io
