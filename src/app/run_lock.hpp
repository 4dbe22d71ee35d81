// The lock of a reproduce output directory: one process at a time runs, resumes or finishes the
// run journaled there. flock(2) on DIR/journal.lock, held from before the journal is read or
// created until after it is removed; the file holds the holder's process id, so that a refused
// process can say which one holds it. The kernel releases the lock when its holder dies, however
// it dies, so a lock file left by a killed run blocks nothing.
#pragma once

#include <filesystem>
#include <string>

namespace unstuck {

class RunLock {
 public:
  /// Takes the lock of `dir` (which must exist) without waiting. If another process holds it,
  /// throws InvalidInput "FLAG: DIR is in use by process PID (...)"; if the lock file cannot be
  /// created, InvalidInput with the system's reason.
  RunLock(const std::filesystem::path& dir, const std::string& flag);
  ~RunLock();  ///< removes the lock file and releases the lock
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

/// The lock file's name inside a reproduce output directory.
inline constexpr const char* kRunLockName = "journal.lock";

}  // namespace unstuck
