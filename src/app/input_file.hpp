// Input files named on the command line: a scenario, a sensor log, a trace. Only what can be
// read as a stream of bytes is accepted (a regular file, a FIFO, or `-` for standard input);
// a directory, a device or a socket is refused, and so is a read error, with the system's
// reason, rather than being read as an empty file.
#pragma once

#include <cstddef>
#include <istream>
#include <memory>
#include <streambuf>
#include <string>

namespace unstuck {

/// An input opened for streaming. `-` and /dev/stdin are standard input (named "<stdin>" in
/// messages); any other path must be a regular file or a FIFO (symbolic links are followed).
/// Opening throws InvalidInput "PATH: cannot open WHAT: <reason>" or "PATH: cannot read WHAT:
/// expected a regular file, a FIFO or - for standard input, got a directory". A read error while
/// the stream is read throws InvalidInput "PATH: cannot read WHAT: <reason>" out of the reading
/// call (the stream's exceptions include badbit).
class InputFile {
 public:
  InputFile(const std::string& path, const std::string& what);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  std::istream& stream() { return *stream_; }
  /// The name messages use: the path, or "<stdin>".
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  int fd_ = -1;
  bool owns_fd_ = false;
  std::unique_ptr<std::streambuf> buffer_;
  std::unique_ptr<std::istream> stream_;
};

/// Reads a whole input (as InputFile accepts it) of at most `max_bytes` bytes; a longer one is
/// refused before it is parsed, with InvalidInput "PATH: WHAT too large: expected at most N
/// bytes (...), got M bytes". Read errors throw as InputFile's do.
std::string read_input_file(const std::string& path, const std::string& what,
                            std::size_t max_bytes);

/// The largest scenario file read: 4 MiB, a thousand times the paper scenario, room for tens of
/// thousands of barriers; a bigger file is refused before toml++ spends seconds and hundreds of
/// megabytes parsing it.
inline constexpr std::size_t kMaxScenarioBytes = 4u << 20;

}  // namespace unstuck
