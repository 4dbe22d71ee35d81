// Files that appear whole or not at all: written to a temporary beside the target, then
// renamed over it, so a killed run never leaves a truncated output.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace unstuck {

class AtomicFile {
 public:
  /// Opens a temporary file next to `path`; throws std::runtime_error naming the path.
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();  ///< removes the temporary unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  /// Flushes, syncs and renames the temporary over the target.
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes `text` to `path` atomically.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace unstuck
