// Test helper: a fresh, empty directory for one test.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace unstuck::testing {

/// A fresh, empty directory for one test, under the system temporary directory (removed and
/// recreated, so a previous run of the same test leaves nothing behind).
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("unstuck_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace unstuck::testing
