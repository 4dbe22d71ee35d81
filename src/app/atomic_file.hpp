// Output files that appear whole or not at all, without destroying what is not theirs.
//
// A regular file (or a path that does not exist yet) is written to a temporary beside it, then
// renamed over it, so a killed run never leaves a truncated output. Anything else is written
// through, since renaming over it would replace it: a FIFO or a character device (/dev/null, a
// terminal) is opened and written; `-`, /dev/stdout, /dev/stderr, /dev/fd/N and
// /proc/self/fd/N are the process's own descriptors. A symbolic link is followed and its final
// target written as above (a regular target is replaced atomically at the target's path, so the
// link stays a link). A directory, a block device or a socket is refused.
#pragma once

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>

namespace unstuck {

namespace detail {
class FdWriteBuffer;
}

class AtomicFile {
 public:
  /// Opens the output (the temporary, or the destination itself when writing through). A path
  /// that cannot be written (missing directory, permission, read-only file system, a
  /// directory, a block device) throws InvalidInput naming the path and the system's reason;
  /// other failures throw std::runtime_error.
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();  ///< removes the temporary unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return *out_; }
  /// Flushes; for a temporary, syncs it and renames it over the target. Throws
  /// std::runtime_error naming the path and the system's reason if any write failed.
  void commit();

  /// Whether the output goes straight to its destination (a FIFO, a device, a descriptor), so
  /// that what was written stays written even if commit() is never reached.
  bool writes_through() const { return temp_.empty(); }
  /// Whether the output is this process's standard output (`-`, /dev/stdout, ...).
  bool to_standard_output() const { return descriptor_ == 1; }

 private:
  void open_through(const std::filesystem::path& path);
  void open_temporary(const std::filesystem::path& target, int mode);
  [[noreturn]] void write_failed(int error) const;

  std::filesystem::path path_;    // as named
  std::filesystem::path target_;  // what is replaced: the path, or its symbolic link's target
  std::filesystem::path temp_;    // empty when writing through
  int fd_ = -1;
  int descriptor_ = -1;  // the process's descriptor written through (a dup of it is fd_), or -1
  std::unique_ptr<detail::FdWriteBuffer> buffer_;
  std::unique_ptr<std::ostream> out_;
  bool committed_ = false;
};

/// Writes `text` to `path` as AtomicFile does.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace unstuck
