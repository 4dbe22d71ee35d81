#include "atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <streambuf>
#include <vector>

#include "unstuck/error.hpp"

namespace unstuck {

namespace detail {

// A write buffer over a descriptor that keeps the errno of the first failed write, so that the
// failure can be reported with its reason ("No space left on device").
class FdWriteBuffer : public std::streambuf {
 public:
  explicit FdWriteBuffer(int fd) : fd_(fd), buffer_(64 * 1024) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    if (error_ != 0) return false;
    const char* p = pbase();
    while (p < pptr()) {
      const ssize_t n = ::write(fd_, p, static_cast<std::size_t>(pptr() - p));
      if (n < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        return false;
      }
      p += n;
    }
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return true;
  }

  int fd_;
  std::vector<char> buffer_;
  int error_ = 0;
};

}  // namespace detail

namespace {

std::atomic<unsigned> counter{0};

// The process's own descriptors by name: "-" and /dev/stdout are 1, /dev/stderr 2, /dev/fd/N and
// /proc/self/fd/N are N. Resolving their links would lead to "pipe:[123]" or to the file the
// shell redirected to, which must be written where its descriptor points, not replaced.
std::optional<int> descriptor_named(const std::string& p) {
  if (p == "-" || p == "/dev/stdout") return 1;
  if (p == "/dev/stderr") return 2;
  for (const std::string prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    if (p.size() <= prefix.size() || p.size() > prefix.size() + 9 || p.rfind(prefix, 0) != 0)
      continue;
    int fd = -1;
    const char* end = p.data() + p.size();
    const auto [ptr, ec] = std::from_chars(p.data() + prefix.size(), end, fd);
    if (ec == std::errc() && ptr == end) return fd;
  }
  return std::nullopt;
}

// Errors that say the named path cannot be written (the user's to fix: exit 2), as opposed to
// the system failing (a full disk, an I/O error).
bool is_path_error(int error) {
  switch (error) {
    case ENOENT:
    case ENOTDIR:
    case EACCES:
    case EPERM:
    case EISDIR:
    case EROFS:
    case ELOOP:
    case ENAMETOOLONG:
    case ENXIO:
    case ETXTBSY:
      return true;
    default:
      return false;
  }
}

[[noreturn]] void open_failed(const std::filesystem::path& path, int error) {
  const std::string message = path.string() + ": cannot open for writing: " + std::strerror(error);
  if (is_path_error(error)) throw InvalidInput(message);
  throw std::runtime_error(message);
}

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  std::filesystem::path p = path_;
  for (int links = 0;; ++links) {
    if (const std::optional<int> fd = descriptor_named(p.string())) {
      descriptor_ = *fd;
      if (*fd == 1) {
        // What the command printed before goes out before this output.
        std::cout.flush();
        std::fflush(stdout);
      }
      fd_ = ::fcntl(*fd, F_DUPFD_CLOEXEC, 3);
      if (fd_ < 0) open_failed(path_, errno);
      break;
    }
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) {
      if (errno != ENOENT) open_failed(path_, errno);
      open_temporary(p, -1);  // a new file (its directory may be missing: reported then)
      break;
    }
    if (S_ISLNK(st.st_mode)) {
      if (links >= 40) open_failed(path_, ELOOP);
      std::error_code ec;
      const std::filesystem::path to = std::filesystem::read_symlink(p, ec);
      if (ec) open_failed(path_, ec.value());
      p = to.is_absolute() ? to : p.parent_path() / to;
      continue;
    }
    if (S_ISREG(st.st_mode)) {
      open_temporary(p, static_cast<int>(st.st_mode & 07777));
      break;
    }
    if (S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode)) {
      open_through(p);
      break;
    }
    throw InvalidInput(path_.string() +
                       ": cannot write: expected a regular file, a FIFO, a "
                       "character device or - for standard output, got " +
                       kind_of(st.st_mode));
  }
  buffer_ = std::make_unique<detail::FdWriteBuffer>(fd_);
  out_ = std::make_unique<std::ostream>(buffer_.get());
}

void AtomicFile::open_through(const std::filesystem::path& path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
  if (fd_ < 0) open_failed(path_, errno);
}

void AtomicFile::open_temporary(const std::filesystem::path& target, int mode) {
  target_ = target;
  temp_ = target;
  temp_ += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
  fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int error = errno;
    temp_.clear();
    open_failed(path_, error);
  }
  // A replaced file keeps its permissions.
  if (mode >= 0) (void)::fchmod(fd_, static_cast<mode_t>(mode));
}

AtomicFile::~AtomicFile() {
  out_.reset();
  buffer_.reset();
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicFile::write_failed(int error) const {
  throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(error));
}

void AtomicFile::commit() {
  out_->flush();
  if (buffer_->error() != 0) write_failed(buffer_->error());
  if (!*out_) write_failed(EIO);
  if (temp_.empty()) {
    committed_ = true;
    return;
  }
  // fsync so that the rename never exposes a file whose data is not on disk; a file system's
  // write errors may only show here or at close.
  if (::fsync(fd_) != 0 && errno != EINVAL) write_failed(errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0 && errno != EINTR) write_failed(errno);
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) {
    throw std::runtime_error(path_.string() + ": cannot rename into place: " + ec.message());
  }
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  AtomicFile file(path);
  file.stream() << text;
  file.commit();
}

}  // namespace unstuck
