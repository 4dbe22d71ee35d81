// Atomic writes: output appears whole or not at all. A run killed (SIGKILL, no chance to clean
// up) in the middle of writing a trace or before its results leaves the target path as it was.
// Only regular files are replaced: a FIFO, a terminal, standard output and a symbolic link's
// target are written; a socket and a block device are refused.
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>

#include <cstring>

#include "atomic_file.hpp"
#include "cli_process.hpp"
#include "journal.hpp"
#include "robust_scenarios.hpp"
#include "scenario_toml.hpp"
#include "unstuck/forager.hpp"

namespace unstuck {
namespace {

using testing::Child;
using testing::CliResult;
using testing::read_text;
using testing::run_cli;
using testing::scratch_dir;
using testing::write_text;

// The temporaries AtomicFile writes beside `target`, and their total size.
std::uintmax_t temp_bytes(const std::filesystem::path& target, int* count) {
  std::uintmax_t bytes = 0;
  *count = 0;
  for (const auto& e : std::filesystem::directory_iterator(target.parent_path())) {
    const std::string name = e.path().filename().string();
    if (name.rfind(target.filename().string() + ".tmp.", 0) == 0) {
      ++*count;
      bytes += e.file_size();
    }
  }
  return bytes;
}

// Arguments of a traced run with no step limit to speak of.
std::vector<std::string> long_trace_args(const std::filesystem::path& scenario,
                                         const std::filesystem::path& target) {
  return {"run", "--condition", "random", "--scenario", scenario.string(), "--max-steps",
          "1000000000", "--trace", target.string()};
}

// Waits (at most a minute) until a few hundred kB of trace have gone to the temporary.
void wait_for_trace(const std::filesystem::path& target, int* temps) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (temp_bytes(target, temps) < 300'000 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

TEST(CliAtomicWrite, KilledTraceLeavesTheTargetUntouched) {
  const auto dir = scratch_dir("atomic_trace");
  const auto scenario = dir / "walled.toml";
  write_text(scenario, scenario_to_toml(testing::robust_scenario(true)));
  for (bool existed : {true, false}) {
    const auto target = dir / (existed ? "old.csv" : "new.csv");
    if (existed) write_text(target, "step,x\n0,1\n");
    // Kill it once the trace is well under way (a few hundred kB written).
    int temps = 0;
    Child child(long_trace_args(scenario, target), dir / "out", dir / "err");
    wait_for_trace(target, &temps);
    ASSERT_TRUE(child.running()) << child.err();
    ASSERT_EQ(temps, 1);
    child.signal(SIGKILL);
    EXPECT_EQ(child.wait(30), 128 + SIGKILL);
    if (existed) {
      EXPECT_EQ(read_text(target), "step,x\n0,1\n") << "the previous trace must survive whole";
    } else {
      EXPECT_FALSE(std::filesystem::exists(target)) << "no partial trace at the target path";
    }
    EXPECT_GT(temp_bytes(target, &temps), 300'000u) << "the partial data went to the temporary";
  }
}

TEST(CliAtomicWrite, InterruptedTraceLeavesNeitherTargetNorTemporary) {
  const auto dir = scratch_dir("atomic_trace_int");
  const auto scenario = dir / "walled.toml";
  write_text(scenario, scenario_to_toml(testing::robust_scenario(true)));
  const auto target = dir / "trace.csv";
  int temps = 0;
  Child child(long_trace_args(scenario, target), dir / "out", dir / "err");
  wait_for_trace(target, &temps);
  ASSERT_TRUE(child.running()) << child.err();
  const auto signalled = std::chrono::steady_clock::now();
  child.signal(SIGINT);
  EXPECT_EQ(child.wait(30), 130) << child.err();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count(),
            1.0);
  EXPECT_NE(child.err().find("interrupted by SIGINT at step"), std::string::npos) << child.err();
  EXPECT_FALSE(std::filesystem::exists(target));
  temp_bytes(target, &temps);
  EXPECT_EQ(temps, 0) << "the temporary is removed on a clean stop";
}

TEST(CliAtomicWrite, KilledReproduceWritesNoResults) {
  const auto dir = scratch_dir("atomic_reproduce");
  const auto scenario = dir / "walled.toml";
  write_text(scenario, scenario_to_toml(testing::robust_scenario(true)));
  const auto out = dir / "out";
  Child child({"reproduce", "--scenario", scenario.string(), "--trials", "50", "--max-steps",
               "200000", "--conditions", "random", "--threads", "1", "--out", out.string()},
              dir / "o", dir / "e");
  const auto journal = out / kJournalName;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline &&
         !(std::filesystem::exists(journal) && [&] {
           const std::string text = read_text(journal);
           return std::count(text.begin(), text.end(), '\n') >= 2;
         }()))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(child.running());
  child.signal(SIGKILL);
  EXPECT_EQ(child.wait(30), 128 + SIGKILL);
  EXPECT_FALSE(std::filesystem::exists(out / "results.json"));
  // What was journaled before the kill is readable and resumable.
  const JournalContents j = read_journal(journal);
  EXPECT_GE(j.finished, 1u);
  EXPECT_EQ(j.header.trials, 50);
}

TEST(AtomicFile, UncommittedFileLeavesNoTrace) {
  const auto dir = scratch_dir("atomic_unit");
  const auto target = dir / "x.json";
  write_text(target, "old");
  {
    AtomicFile f(target);
    f.stream() << "partial";
    int temps = 0;
    temp_bytes(target, &temps);
    EXPECT_EQ(temps, 1);
    EXPECT_EQ(read_text(target), "old");
  }  // destroyed without commit, e.g. by an exception
  int temps = 0;
  temp_bytes(target, &temps);
  EXPECT_EQ(temps, 0);
  EXPECT_EQ(read_text(target), "old");
  write_file_atomically(target, "new");
  EXPECT_EQ(read_text(target), "new");
  EXPECT_THROW(AtomicFile(dir / "no" / "such" / "dir.json"), std::runtime_error);
}

TEST(AtomicFile, AReplacedFileKeepsItsPermissions) {
  const auto dir = scratch_dir("atomic_mode");
  const auto target = dir / "private.json";
  write_text(target, "old");
  std::filesystem::permissions(
      target, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  write_file_atomically(target, "new");
  EXPECT_EQ(read_text(target), "new");
  EXPECT_EQ(std::filesystem::status(target).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
}

// What `detect LOG --output ...` writes for the log below.
const char* kLog = "a,reward\n1,0\n2,0\n";
const char* kDetected = "step,stasis,cyclic,gate\n0,0.0,0.0,0.0\n1,0.0,0.0,0.0\n";

bool names_a_fifo(const std::filesystem::path& p) {
  return std::filesystem::symlink_status(p).type() == std::filesystem::file_type::fifo;
}

// A FIFO held open for reading and writing by the test, so that no open() of it blocks: what a
// child writes waits in the pipe's buffer (64 KiB) until drained. (Had the child replaced the
// FIFO instead, nothing would be there, and a blocking reader would wait forever.)
class FifoTap {
 public:
  explicit FifoTap(const std::filesystem::path& p) : fd_(::open(p.c_str(), O_RDWR | O_NONBLOCK)) {
    EXPECT_GE(fd_, 0) << p;
  }
  ~FifoTap() {
    if (fd_ >= 0) ::close(fd_);
  }
  std::string drained() const {
    std::string text;
    char buffer[4096];
    for (ssize_t n; (n = ::read(fd_, buffer, sizeof buffer)) > 0;)
      text.append(buffer, static_cast<std::size_t>(n));
    return text;
  }

 private:
  int fd_;
};

// A FIFO named as output is opened and written, not replaced by a regular file.
TEST(CliAtomicWrite, AFifoIsWrittenThroughNotReplaced) {
  const auto dir = scratch_dir("atomic_fifo");
  const auto fifo = dir / "out.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  write_text(dir / "log.csv", kLog);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"scenario", "--write", fifo.string()},
        std::vector<std::string>{"detect", (dir / "log.csv").string(), "--output",
                                 fifo.string()}}) {
    const FifoTap tap(fifo);
    const CliResult r = run_cli(args, dir, 60);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(names_a_fifo(fifo)) << args[0] << " replaced the FIFO";
    EXPECT_EQ(tap.drained(),
              args[0] == "detect" ? std::string(kDetected) : scenario_to_toml(paper_scenario()));
  }
}

// A character device (here a pseudo-terminal) is written through too.
TEST(CliAtomicWrite, ATerminalIsWrittenThrough) {
  const auto dir = scratch_dir("atomic_pty");
  write_text(dir / "log.csv", kLog);
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  const CliResult r = run_cli({"detect", (dir / "log.csv").string(), "--output", name}, dir, 60);
  EXPECT_EQ(r.status, 0) << r.err;
  ::close(slave);
  std::string seen;
  char buffer[4096];
  for (ssize_t n; (n = ::read(master, buffer, sizeof buffer)) > 0;)
    seen.append(buffer, static_cast<std::size_t>(n));  // ends with EIO once no slave is open
  ::close(master);
  std::erase(seen, '\r');  // the terminal writes each newline as CR LF
  EXPECT_EQ(seen, kDetected);
}

// `-` and the names of the process's own descriptors are standard output: the output goes
// where the descriptor points (here a file the test redirected to), and nothing is created.
// (/dev/stdout is resolved to /proc/self/fd/1 the same way; it is left out here so that a
// regression cannot replace the system's /dev/stdout.)
TEST(CliAtomicWrite, StandardOutputByNameIsTheDescriptor) {
  const auto dir = scratch_dir("atomic_stdout");
  write_text(dir / "log.csv", kLog);
  for (const std::string name : {"-", "/dev/fd/1", "/proc/self/fd/1"}) {
    const CliResult r = run_cli({"detect", (dir / "log.csv").string(), "--output", name}, dir, 60);
    EXPECT_EQ(r.status, 0) << name << ": " << r.err;
    EXPECT_EQ(r.out, kDetected) << name;
  }
  EXPECT_FALSE(std::filesystem::exists("-"));
  // The command's own messages step aside to standard error.
  const CliResult w = run_cli({"scenario", "--write", "-"}, dir, 60);
  EXPECT_EQ(w.status, 0) << w.err;
  EXPECT_EQ(w.out, scenario_to_toml(paper_scenario()));
  EXPECT_NE(w.err.find("wrote the built-in paper scenario to -"), std::string::npos) << w.err;
  const CliResult t =
      run_cli({"run", "--condition", "random", "--max-steps", "50", "--trace", "-"}, dir, 60);
  EXPECT_EQ(t.status, 0) << t.err;
  EXPECT_EQ(t.out.rfind("step,x,y,heading,", 0), 0u) << t.out.substr(0, 200);
  EXPECT_EQ(std::count(t.out.begin(), t.out.end(), '\n'), 52) << "header and steps 0 to 50 only";
  EXPECT_NE(t.err.find("condition      random"), std::string::npos) << t.err;
}

// A symbolic link stays a link: its final target is written (atomically at the target's own
// path when it is a regular file, or created if it does not exist), or written through.
TEST(CliAtomicWrite, ASymbolicLinkWritesItsTarget) {
  const auto dir = scratch_dir("atomic_symlink");
  write_text(dir / "log.csv", kLog);
  std::filesystem::create_directories(dir / "real");
  write_text(dir / "real" / "target.csv", "old\n");
  std::filesystem::create_symlink("real/target.csv", dir / "link.csv");
  std::filesystem::create_symlink(dir / "link.csv", dir / "link2.csv");  // a chain
  for (const char* link : {"link.csv", "link2.csv"}) {
    write_text(dir / "real" / "target.csv", "old\n");
    const CliResult r =
        run_cli({"detect", (dir / "log.csv").string(), "--output", (dir / link).string()}, dir, 60);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(std::filesystem::is_symlink(dir / link)) << link;
    EXPECT_EQ(read_text(dir / "real" / "target.csv"), kDetected) << link;
  }
  EXPECT_EQ(std::filesystem::read_symlink(dir / "link.csv"), "real/target.csv");
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "real")) files += e.exists();
  EXPECT_EQ(files, 1u) << "no temporary left beside the target";
  // A dangling link: its target is created.
  std::filesystem::create_symlink("real/new.csv", dir / "dangling.csv");
  EXPECT_EQ(run_cli({"scenario", "--write", (dir / "dangling.csv").string()}, dir, 60).status, 0);
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "dangling.csv"));
  EXPECT_EQ(read_text(dir / "real" / "new.csv"), scenario_to_toml(paper_scenario()));
  // A link to a FIFO: written through.
  ASSERT_EQ(::mkfifo((dir / "real" / "pipe").c_str(), 0600), 0);
  std::filesystem::create_symlink("real/pipe", dir / "to_pipe");
  const FifoTap tap(dir / "real" / "pipe");
  const CliResult p = run_cli(
      {"detect", (dir / "log.csv").string(), "--output", (dir / "to_pipe").string()}, dir, 60);
  EXPECT_EQ(p.status, 0) << p.err;
  EXPECT_EQ(tap.drained(), kDetected);
  EXPECT_TRUE(names_a_fifo(dir / "real" / "pipe"));
}

TEST(CliAtomicWrite, ASocketIsRefused) {
  const auto dir = scratch_dir("atomic_socket");
  write_text(dir / "log.csv", kLog);
  const auto path = dir / "sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  ASSERT_LT(path.string().size(), sizeof address.sun_path);
  std::strcpy(address.sun_path, path.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  const CliResult r =
      run_cli({"detect", (dir / "log.csv").string(), "--output", path.string()}, dir, 60);
  ::close(fd);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(path.string() + ": cannot write: expected a regular file, a FIFO, a "
                                       "character device or - for standard output, got a socket"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::filesystem::symlink_status(path).type(), std::filesystem::file_type::socket);
}

// A block device is refused, not written (it could be a disk) nor replaced. The node made here
// has a major number reserved for local use (240), so no device answers it.
TEST(CliAtomicWrite, ABlockDeviceIsRefused) {
  const auto dir = scratch_dir("atomic_block");
  const auto node = dir / "disk";
  if (::mknod(node.c_str(), S_IFBLK | 0600, makedev(240, 123)) != 0)
    GTEST_SKIP() << "cannot make a device node here (not root?)";
  const CliResult r = run_cli({"scenario", "--write", node.string()}, dir, 60);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(node.string() + ": cannot write: expected a regular file, a FIFO, a "
                                       "character device or - for standard output, got a block "
                                       "device"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::filesystem::symlink_status(node).type(), std::filesystem::file_type::block);
}

// A write that fails (here: past the file size limit, as on a full disk) says why, exits 1 and
// leaves the previous file whole.
TEST(CliAtomicWrite, AFailedWriteSaysWhyAndLeavesTheTargetWhole) {
  const auto dir = scratch_dir("atomic_full");
  write_text(dir / "log.csv", kLog);
  write_text(dir / "out.csv", "previous\n");
  const CliResult r = testing::run_cli_with_file_limit(
      {"detect", (dir / "log.csv").string(), "--output", (dir / "out.csv").string()}, 20, 60);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find((dir / "out.csv").string() + ": write failed: File too large"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(read_text(dir / "out.csv"), "previous\n");
  int temps = 0;
  temp_bytes(dir / "out.csv", &temps);
  EXPECT_EQ(temps, 0);
}

}  // namespace
}  // namespace unstuck
