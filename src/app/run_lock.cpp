#include "run_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "unstuck/error.hpp"

namespace unstuck {

namespace {

// The process id a lock file holds, as written by its holder ("" if it has not written it yet).
std::string holder_of(int fd) {
  char text[32] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  std::string pid(text, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.find_first_not_of("0123456789") == std::string::npos ? pid : "";
}

}  // namespace

RunLock::RunLock(const std::filesystem::path& dir, const std::string& flag)
    : path_(dir / kRunLockName) {
  // A finishing holder removes the file while holding the lock: a process that opened the old
  // file then locks a file no longer in the directory, sees so, and tries again.
  //
  // The lock file is made with O_EXCL and opened with O_NOFOLLOW: a symbolic link there is
  // refused (it would send the process id into whatever it points at), and a file found there
  // is taken only if it is what a holder leaves: a regular file with one link holding a process
  // id or nothing. Anything else is the user's, and is left alone.
  for (int attempt = 0; attempt < 100; ++attempt) {
    int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0 && errno == EEXIST) fd = ::open(path_.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0 && errno == ENOENT) continue;  // removed by its holder between the two opens
    if (fd < 0 && errno == ELOOP)
      throw InvalidInput(flag + ": " + path_.string() +
                         " is a symbolic link: expected the lock file of a run, or nothing (it "
                         "was left as it is; remove it if it is not needed)");
    if (fd < 0)
      throw InvalidInput(flag + ": cannot create the lock " + path_.string() + ": " +
                         std::strerror(errno));
    struct stat found = {};
    if (::fstat(fd, &found) != 0 || !S_ISREG(found.st_mode) || found.st_nlink != 1 ||
        found.st_size > 24 || (found.st_size > 0 && holder_of(fd).empty())) {
      ::close(fd);
      throw InvalidInput(flag + ": " + path_.string() +
                         " is not a lock file of a run (expected a regular file holding a "
                         "process id, or nothing): it was left as it is; remove it if it is "
                         "not needed");
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      const std::string pid = error == EWOULDBLOCK ? holder_of(fd) : "";
      ::close(fd);
      if (error != EWOULDBLOCK)
        throw std::runtime_error(path_.string() + ": cannot lock: " + std::strerror(error));
      throw InvalidInput(flag + ": " + dir.string() + " is in use by " +
                         (pid.empty() ? std::string("another process") : "process " + pid) +
                         " (it holds " + path_.string() +
                         "); wait for it to finish, or stop it and resume with --resume " +
                         dir.string());
    }
    struct stat held = {};
    struct stat named = {};
    if (::fstat(fd, &held) == 0 && ::stat(path_.c_str(), &named) == 0 &&
        held.st_dev == named.st_dev && held.st_ino == named.st_ino) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
        // Without the id the lock still excludes; a refused process just cannot name us.
      }
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw std::runtime_error(path_.string() + ": cannot lock: the lock file keeps changing");
}

RunLock::~RunLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace unstuck
