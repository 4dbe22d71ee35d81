#include "input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "unstuck/error.hpp"

namespace unstuck {

namespace {

bool is_standard_input(const std::string& path) {
  return path == "-" || path == "/dev/stdin";
}

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

void require_stream(const std::string& path, const std::string& what, mode_t mode) {
  if (S_ISREG(mode) || S_ISFIFO(mode)) return;
  throw InvalidInput(path + ": cannot read " + what +
                     ": expected a regular file, a FIFO or - for standard input, got " +
                     kind_of(mode));
}

// Opens a named input; `st` receives what it is. The type is checked before open(), since
// opening a device can act on it, and again after, in case the path changed in between.
int open_input(const std::string& path, const std::string& what, struct stat& st) {
  auto fail = [&](int error) {
    throw InvalidInput(path + ": cannot open " + what + ": " + std::strerror(error));
  };
  if (::stat(path.c_str(), &st) != 0) fail(errno);
  require_stream(path, what, st.st_mode);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(errno);
  if (::fstat(fd, &st) != 0) {
    const int error = errno;
    ::close(fd);
    fail(error);
  }
  try {
    require_stream(path, what, st.st_mode);
  } catch (...) {
    ::close(fd);
    throw;
  }
  return fd;
}

// read(2), retried on EINTR; a failure throws naming the input and the system's reason.
std::size_t read_some(int fd, char* data, std::size_t size, const std::string& name,
                      const std::string& what) {
  for (;;) {
    const ssize_t n = ::read(fd, data, size);
    if (n >= 0) return static_cast<std::size_t>(n);
    if (errno == EINTR) continue;
    throw InvalidInput(name + ": cannot read " + what + ": " + std::strerror(errno));
  }
}

// A read buffer over a descriptor whose read errors are exceptions, not an early end of file.
class FdReadBuffer : public std::streambuf {
 public:
  FdReadBuffer(int fd, std::string name, std::string what)
      : fd_(fd), name_(std::move(name)), what_(std::move(what)), buffer_(64 * 1024) {}

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    const std::size_t n = read_some(fd_, buffer_.data(), buffer_.size(), name_, what_);
    if (n == 0) return traits_type::eof();
    setg(buffer_.data(), buffer_.data(), buffer_.data() + n);
    return traits_type::to_int_type(*gptr());
  }

 private:
  int fd_;
  std::string name_, what_;
  std::vector<char> buffer_;
};

}  // namespace

InputFile::InputFile(const std::string& path, const std::string& what) {
  if (is_standard_input(path)) {
    name_ = "<stdin>";
    fd_ = 0;
  } else {
    name_ = path;
    struct stat st {};
    fd_ = open_input(path, what, st);
    owns_fd_ = true;
  }
  buffer_ = std::make_unique<FdReadBuffer>(fd_, name_, what);
  stream_ = std::make_unique<std::istream>(buffer_.get());
  // A read error propagates out of the reading call instead of looking like the end of input.
  stream_->exceptions(std::ios::badbit);
}

InputFile::~InputFile() {
  if (owns_fd_) ::close(fd_);
}

std::string read_input_file(const std::string& path, const std::string& what,
                            std::size_t max_bytes) {
  const bool standard = is_standard_input(path);
  const std::string name = standard ? "<stdin>" : path;
  auto too_big = [&](const std::string& got) {
    throw InvalidInput(name + ": " + what + " too large: expected at most " +
                       std::to_string(max_bytes) + " bytes (" + std::to_string(max_bytes >> 20) +
                       " MiB), got " + got);
  };
  struct stat st {};
  int fd = 0;
  if (!standard) {
    fd = open_input(path, what, st);
    if (S_ISREG(st.st_mode) && static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
      ::close(fd);
      too_big(std::to_string(st.st_size) + " bytes");
    }
  }
  std::string text;
  try {
    char chunk[64 * 1024];
    for (;;) {
      const std::size_t n = read_some(fd, chunk, sizeof chunk, name, what);
      if (n == 0) break;
      text.append(chunk, n);
      if (text.size() > max_bytes) too_big("more");
    }
  } catch (...) {
    if (!standard) ::close(fd);
    throw;
  }
  if (!standard) ::close(fd);
  return text;
}

}  // namespace unstuck
