#include "output_paths.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <optional>
#include <vector>

#include "unstuck/error.hpp"

namespace unstuck {

namespace {

// What identifies the file a path names: its device and inode if it is a regular file, its
// normalised absolute path if nothing is there yet; nullopt for a stream, FIFO or device.
struct Identity {
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string path;
  bool operator==(const Identity& o) const {
    return exists == o.exists && (exists ? dev == o.dev && ino == o.ino : path == o.path);
  }
};

std::optional<Identity> identity(const std::string& path) {
  if (path.empty() || path == "-") return std::nullopt;
  struct stat st = {};
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) return std::nullopt;
    return Identity{true, st.st_dev, st.st_ino, {}};
  }
  std::error_code ec;
  const std::filesystem::path full = std::filesystem::weakly_canonical(std::filesystem::absolute(path), ec);
  if (ec) return std::nullopt;
  return Identity{false, 0, 0, full.lexically_normal().string()};
}

}  // namespace

void refuse_overlapping_paths(std::span<const NamedPath> inputs,
                              std::span<const NamedPath> outputs) {
  std::vector<std::pair<const NamedPath*, Identity>> seen;
  for (const NamedPath& in : inputs) {
    if (auto id = identity(in.path); id && id->exists) seen.emplace_back(&in, *id);
  }
  const std::size_t n_inputs = seen.size();
  for (const NamedPath& out : outputs) {
    const std::optional<Identity> id = identity(out.path);
    if (!id) continue;
    for (std::size_t i = 0; i < seen.size(); ++i) {
      if (!(seen[i].second == *id)) continue;
      const NamedPath& other = *seen[i].first;
      const bool input = i < n_inputs;
      throw InvalidInput(out.flag + ": " + out.path + " is the same file as " +
                         (input ? "the input " : "the output ") + other.flag + " " + other.path +
                         ": expected " +
                         (input ? "an output that is not an input (it would be replaced)"
                                : "a different file for each output (one would replace the "
                                  "other)"));
    }
    seen.emplace_back(&out, *id);
  }
}

}  // namespace unstuck
