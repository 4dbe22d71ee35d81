// Running the real `unstuck` binary from a test: spawn it with arguments, capture its output in
// files, signal it, and wait with a deadline. POSIX only.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "scratch_dir.hpp"

namespace unstuck::testing {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

/// A running `unstuck` process whose stdout and stderr go to files.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::filesystem::path& out,
        const std::filesystem::path& err, const std::filesystem::path& in_path = "/dev/null")
      : out_(out), err_(err) {
    std::vector<std::string> argv_text = {UNSTUCK_BIN};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const int in = ::open(in_path.c_str(), O_RDONLY);
      const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(in, 0);
      ::dup2(o, 1);
      ::dup2(e, 2);
      std::vector<char*> argv;
      for (std::string& a : argv_text) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  pid_t pid() const { return pid_; }
  void signal(int sig) const { ::kill(pid_, sig); }

  /// Waits up to `timeout` seconds; returns the exit status, or 128 + signal if it was killed
  /// by one, or -1 on timeout (the process is then killed).
  int wait(double timeout_seconds) {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration<double>(timeout_seconds);
    for (;;) {
      int status = 0;
      rusage usage{};
      const pid_t r = ::wait4(pid_, &status, WNOHANG, &usage);
      if (r == pid_) {
        reaped_ = true;
        max_rss_kib_ = usage.ru_maxrss;
        if (WIFEXITED(status)) return WEXITSTATUS(status);
        if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
        return -2;
      }
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
        reaped_ = true;
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  /// Whether the process has not exited yet (it is not reaped: wait() still works).
  bool running() const {
    if (reaped_) return false;
    siginfo_t info{};
    return ::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
           info.si_pid == 0;
  }

  std::string out() const { return read_text(out_); }
  std::string err() const { return read_text(err_); }
  /// Peak resident memory of the process [KiB], after wait().
  long max_rss_kib() const { return max_rss_kib_; }

 private:
  std::filesystem::path out_, err_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  long max_rss_kib_ = 0;
};

struct CliResult {
  int status = -1;  ///< exit status (128 + signal if killed, -1 on timeout)
  std::string out;
  std::string err;
  long max_rss_kib = 0;
};

/// Runs `unstuck args...` to completion (killed after timeout_seconds), its standard input
/// read from `in`.
inline CliResult run_cli(const std::vector<std::string>& args, const std::filesystem::path& dir,
                         double timeout_seconds = 300,
                         const std::filesystem::path& in = "/dev/null") {
  static int counter = 0;
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const auto out = dir / ("stdout_" + tag), err = dir / ("stderr_" + tag);
  Child child(args, out, err, in);
  CliResult r;
  r.status = child.wait(timeout_seconds);
  r.out = child.out();
  r.err = child.err();
  r.max_rss_kib = child.max_rss_kib();
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

/// Runs `unstuck args...` to completion with RLIMIT_FSIZE at `max_file_bytes`: a write that
/// would take any file past it fails with EFBIG ("File too large"), as on a full disk
/// (SIGXFSZ is ignored, so the write fails rather than the process dying). Standard output and
/// error go through pipes, which the limit does not touch.
inline CliResult run_cli_with_file_limit(const std::vector<std::string>& args,
                                         rlim_t max_file_bytes, double timeout_seconds = 300) {
  int out_pipe[2], err_pipe[2];
  if (::pipe(out_pipe) != 0 || ::pipe(err_pipe) != 0) throw std::runtime_error("pipe failed");
  std::vector<std::string> argv_text = {UNSTUCK_BIN};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    ::dup2(in, 0);
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{max_file_bytes, max_file_bytes};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    std::vector<char*> argv;
    for (std::string& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  CliResult r;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  // Both pipes are drained as they fill, so the child never blocks on a full one.
  const int fds[2] = {out_pipe[0], err_pipe[0]};
  std::string* texts[2] = {&r.out, &r.err};
  bool ended[2] = {false, false};
  for (int fd : fds) ::fcntl(fd, F_SETFL, O_NONBLOCK);
  while (!(ended[0] && ended[1])) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      break;
    }
    for (int k = 0; k < 2; ++k) {
      char buffer[4096];
      const ssize_t n = ended[k] ? 0 : ::read(fds[k], buffer, sizeof buffer);
      if (n > 0) texts[k]->append(buffer, static_cast<std::size_t>(n));
      if (n == 0) ended[k] = true;  // the end (n < 0: nothing yet)
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ::close(fds[0]);
  ::close(fds[1]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

}  // namespace unstuck::testing
