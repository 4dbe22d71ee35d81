// Outputs that would overwrite an input, or each other: refused before any work.
#pragma once

#include <span>
#include <string>

namespace unstuck {

/// A path a command reads or writes, with the flag (or argument) that names it.
struct NamedPath {
  std::string flag;
  std::string path;  ///< "" when the flag was not given
};

/// Throws InvalidInput when an output names an input, or two outputs name one file. Existing
/// files are compared by device and inode (so a symbolic link, a hard link or another spelling
/// of the same file is caught); outputs that do not exist yet by their absolute, normalised
/// path. Standard streams, FIFOs and devices are written through, not replaced, and are not
/// compared: `--trace /dev/null --figure /dev/null` is fine.
void refuse_overlapping_paths(std::span<const NamedPath> inputs,
                              std::span<const NamedPath> outputs);

}  // namespace unstuck
