// Hostile input through the real binary: what a careless or malicious user may type must not
// crash, hang, destroy a user's file or go wrong in silence; each is refused (exit 2, a message
// naming the flag or file) or done right. Every test here is bounded by a few seconds, so the
// suite runs under the sanitizers in CI (docs/robustness.md lists what each holds).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <thread>

#include "cli_fixture.hpp"
#include "robust_scenarios.hpp"
#include "scenario_toml.hpp"
#include "unstuck/limits.hpp"

namespace unstuck {
namespace {

using testing::CliResult;
using testing::read_text;
using testing::write_text;

// Runs in its scratch directory (the children inherit it), so that paths and messages are short.
class CliHostile : public testing::CliDirTest {
 protected:
  CliHostile() : CliDirTest("hostile_", 60) {}
  void SetUp() override {
    CliDirTest::SetUp();
    previous_ = std::filesystem::current_path();
    std::filesystem::current_path(dir_);
  }
  void TearDown() override {
    std::filesystem::current_path(previous_);
    CliDirTest::TearDown();
  }

 private:
  std::filesystem::path previous_;
};

#define EXPECT_REFUSED(result, needle)                     \
  do {                                                     \
    const CliResult& r_ = (result);                        \
    EXPECT_EQ(r_.status, 2) << r_.err;                     \
    EXPECT_NE(r_.err.find(needle), std::string::npos)      \
        << "expected '" << (needle) << "' in: " << r_.err; \
  } while (0)

std::string repeated(const std::string& part, int n, const std::string& sep) {
  std::string out;
  for (int i = 0; i < n; ++i) out += (i ? sep : "") + part;
  return out;
}

// toml++ recurses once per level of a dotted key or header; tens of thousands overflowed the
// stack (exit 139). The guard counts the levels before toml++ sees the text.
TEST_F(CliHostile, DeepNestingIsRefusedBeforeParsing) {
  const std::string deep = "s.toml";
  write_text(path(deep), repeated("a", 50000, ".") + " = 1\n");
  EXPECT_REFUSED(run({"scenario", "--check", deep}), "s.toml:1:");
  EXPECT_REFUSED(run({"scenario", "--check", deep}), "nested deeper than 64 levels");
  // The same through standard input.
  const CliResult piped = testing::run_cli({"scenario", "--check", "-"}, dir_, 60, path(deep));
  EXPECT_REFUSED(piped, "<stdin>:1:");
  EXPECT_REFUSED(run({"run", "--condition", "random", "--max-steps", "5", "--scenario", deep}),
                 "nested deeper than 64 levels");
  write_text(path("h.toml"), "[" + repeated("a", 50000, ".") + "]\nx = 1\n");
  EXPECT_REFUSED(run({"scenario", "--check", "h.toml"}), "nested deeper than 64 levels");
  write_text(path("arr.toml"), "v = " + std::string(50000, '[') + std::string(50000, ']') + "\n");
  EXPECT_REFUSED(run({"scenario", "--check", "arr.toml"}), "nested deeper than 64 levels");
  write_text(path("inl.toml"),
             "v = " + repeated("{a", 50000, "=") + " = 1" + std::string(50000, '}') + "\n");
  EXPECT_REFUSED(run({"scenario", "--check", "inl.toml"}), "nested deeper than 64 levels");
  // A header's depth counts for the keys under it.
  write_text(path("mix.toml"),
             "[" + repeated("a", 40, ".") + "]\n" + repeated("b", 40, ".") + " = 1\n");
  EXPECT_REFUSED(run({"scenario", "--check", "mix.toml"}), "mix.toml:2:");
  // Within the limit it is an ordinary unknown key, found by the reader.
  write_text(path("ok.toml"), repeated("a", 60, ".") + " = 1\n");
  EXPECT_REFUSED(run({"scenario", "--check", "ok.toml"}), "unknown key");
}

TEST_F(CliHostile, DeepSetKeyIsRefused) {
  const CliResult r = run({"scenario", "--write", "-", "--set", repeated("a", 50000, ".") + "=1"});
  EXPECT_REFUSED(r, "expected a scenario key of at most 64 dotted parts");
  EXPECT_LT(r.err.size(), 1000u) << "the message quotes the whole key";
}

TEST_F(CliHostile, NumbersThatAreNotWholeAreNamedSo) {
  EXPECT_REFUSED(run({"run", "--condition", "random", "--max-steps", "2e3"}),
                 "--max-steps: expected a whole number in [1, 1000000000000], got '2e3'");
  EXPECT_REFUSED(run({"reproduce", "--trials", "abc"}),
                 "--trials: expected a whole number in [1, 1000000], got 'abc'");
  EXPECT_REFUSED(run({"reproduce", "--threads", "100000"}),
                 "--threads: expected a value in [0, 1024], got 100000");
}

TEST_F(CliHostile, AnUnknownLeadingOptionIsNamed) {
  const CliResult r = run({"--bogus"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown option '--bogus' (expected a command first: reproduce, run"),
            std::string::npos)
      << r.err;
}

// An empty string is a value: never taken as "not given".
TEST_F(CliHostile, EmptyStringsAreRefused) {
  write_text(path("log.csv"), "a,b,reward\n1,2,0\n3,4,0\n");
  EXPECT_REFUSED(run({"reproduce", "--scenario", "", "--trials", "1", "--max-steps", "5"}),
                 "--scenario: expected a value, got '' (an empty string)");
  EXPECT_REFUSED(run({"run", "--condition", "random", "--max-steps", "5", "--trace", ""}),
                 "--trace: expected a value, got ''");
  EXPECT_REFUSED(run({"detect", "log.csv", "--dt", ""}), "--dt: expected a value, got ''");
  EXPECT_REFUSED(run({"detect", "log.csv", "--sensors", ""}), "--sensors: expected a value");
  EXPECT_REFUSED(run({"arena", "--family", "maze", "--write", ""}), "--write: expected a value");
  EXPECT_REFUSED(run({"scenario", "--check", ""}), "--check: expected a value");
  EXPECT_FALSE(std::filesystem::exists(path("results")));
}

// `arena --write -` writes only the scenario to standard output; its note goes to stderr.
TEST_F(CliHostile, ArenaWrittenToStandardOutputIsOnlyTheScenario) {
  const CliResult r = run({"arena", "--family", "maze", "--seed", "3", "--write", "-"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find("wrote arena"), std::string::npos);
  EXPECT_NE(r.err.find("wrote arena family maze"), std::string::npos) << r.err;
  write_text(path("maze.toml"), r.out);
  const CliResult check = run({"scenario", "--check", "maze.toml"});
  EXPECT_EQ(check.status, 0) << check.err;
}

// An output that names an input, or another output, is refused before any work, by device and
// inode: the scenario, the trace and the figure stay what they were.
TEST_F(CliHostile, AnOutputOverAnInputIsRefused) {
  const std::string scenario = scenario_to_toml(paper_scenario());
  write_text(path("s.toml"), scenario);
  EXPECT_REFUSED(run({"run", "--condition", "random", "--max-steps", "5", "--scenario", "s.toml",
                      "--trace", "s.toml"}),
                 "--trace: s.toml is the same file as the input --scenario s.toml");
  EXPECT_EQ(read_text(path("s.toml")), scenario);
  // Another name for the same file: a symbolic link, a hard link.
  std::filesystem::create_symlink("s.toml", path("link.toml"));
  std::filesystem::create_hard_link(path("s.toml"), path("hard.toml"));
  EXPECT_REFUSED(run({"run", "--condition", "random", "--max-steps", "5", "--scenario", "s.toml",
                      "--trace", "link.toml"}),
                 "same file as the input --scenario");
  EXPECT_REFUSED(run({"run", "--condition", "random", "--max-steps", "5", "--scenario", "s.toml",
                      "--trace", "./hard.toml"}),
                 "same file as the input --scenario");
  EXPECT_EQ(read_text(path("s.toml")), scenario);

  ASSERT_EQ(run({"run", "--condition", "random", "--max-steps", "20", "--trace", "t.svg"}).status,
            0);
  const std::string trace = read_text(path("t.svg"));
  EXPECT_REFUSED(run({"render", "t.svg", "--figure", "t.svg"}),
                 "--figure: t.svg is the same file as the input trace t.svg");
  EXPECT_EQ(read_text(path("t.svg")), trace);
  // Two outputs on one file that does not exist yet.
  EXPECT_REFUSED(run({"run", "--condition", "random", "--max-steps", "5", "--trace", "x.svg",
                      "--figure", "x.svg"}),
                 "--figure: x.svg is the same file as the output --trace x.svg");
  EXPECT_FALSE(std::filesystem::exists(path("x.svg")));
  EXPECT_REFUSED(run({"render", "t.svg", "--figure", "f.svg", "--timeline", "./f.svg"}),
                 "--timeline: ./f.svg is the same file as the output --figure f.svg");
  write_text(path("log.csv"), "a,b,reward\n1,2,0\n");
  EXPECT_REFUSED(run({"detect", "log.csv", "--output", "log.csv"}),
                 "--output: log.csv is the same file as the input input log.csv");
  // Devices are written through, not replaced: the same one as two outputs is fine.
  const CliResult r = run({"detect", "log.csv", "--output", "/dev/null"});
  EXPECT_EQ(r.status, 0) << r.err;
}

// A FIFO whose reader goes away: the write fails and is reported (exit 1), not a silent SIGPIPE.
TEST_F(CliHostile, TraceToAFifoWhoseReaderLeaves) {
  const std::filesystem::path fifo = path("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  testing::Child child(
      {"run", "--condition", "reactive", "--max-steps", "200000", "--trace", fifo.string()},
      path("out"), path("err"));
  const int fd = ::open(fifo.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  char buffer[100];
  EXPECT_GT(::read(fd, buffer, sizeof buffer), 0);
  ::close(fd);
  const int status = child.wait(60);
  EXPECT_EQ(status, 1) << child.err();
  EXPECT_NE(child.err().find("Broken pipe"), std::string::npos) << child.err();
}

// The warning about food out of reach names the --set settings that made the scenario.
TEST_F(CliHostile, UnreachableWarningNamesTheSettings) {
  write_text(path("s.toml"), scenario_to_toml(testing::robust_scenario(true)));
  const CliResult r = run({"run", "--condition", "random", "--max-steps", "5", "--scenario",
                           "s.toml", "--set", "body.k_v=1.1"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: s.toml --set body.k_v=1.1: arena.patches[0]"), std::string::npos)
      << r.err;
}

// The lock follows no symbolic link and takes no file that is not a lock: a link named
// journal.lock used to have the file it points at replaced by a process id.
TEST_F(CliHostile, TheLockTouchesNoUserFile) {
  write_text(path("precious.txt"), "precious\n");
  std::filesystem::create_directory(path("D"));
  std::filesystem::create_symlink(path("precious.txt"), path("D/journal.lock"));
  const std::vector<std::string> args = {"reproduce", "--trials", "1", "--max-steps", "5",
                                         "--conditions", "random", "--out", "D"};
  EXPECT_REFUSED(run(args), "D/journal.lock is a symbolic link");
  EXPECT_EQ(read_text(path("precious.txt")), "precious\n");
  // A hard link to it, or a file of the user's under that name, is not taken either.
  std::filesystem::remove(path("D/journal.lock"));
  std::filesystem::create_hard_link(path("precious.txt"), path("D/journal.lock"));
  EXPECT_REFUSED(run(args), "D/journal.lock is not a lock file of a run");
  EXPECT_EQ(read_text(path("precious.txt")), "precious\n");
  std::filesystem::remove(path("D/journal.lock"));
  write_text(path("D/journal.lock"), "my notes\n");
  EXPECT_REFUSED(run(args), "D/journal.lock is not a lock file of a run");
  EXPECT_EQ(read_text(path("D/journal.lock")), "my notes\n");
  // A lock left by a killed run (a process id) blocks nothing.
  write_text(path("D/journal.lock"), "4242\n");
  const CliResult r = run(args);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("D/journal.lock")));
  // benchmark takes the same lock.
  std::filesystem::create_directory(path("B"));
  std::filesystem::create_symlink(path("precious.txt"), path("B/journal.lock"));
  EXPECT_REFUSED(run({"benchmark", "--families", "paper", "--trials", "1", "--max-steps", "5",
                      "--conditions", "random", "--out", "B"}),
                 "B/journal.lock is a symbolic link");
  EXPECT_EQ(read_text(path("precious.txt")), "precious\n");
}

// A run replaces only the figures it draws: a user's file in DIR/figures stays.
TEST_F(CliHostile, AFreshRunKeepsTheUsersFigures) {
  std::filesystem::create_directories(path("D/figures"));
  write_text(path("D/figures/my.png"), "mine");
  write_text(path("D/figures/notes.svg"), "mine too");
  const CliResult r = run({"reproduce", "--trials", "2", "--max-steps", "50", "--conditions",
                           "random,stasis", "--out", "D"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_text(path("D/figures/my.png")), "mine");
  EXPECT_EQ(read_text(path("D/figures/notes.svg")), "mine too");
  EXPECT_TRUE(std::filesystem::exists(path("D/figures/times.svg")));
  // A second run replaces the first one's figures, and still not the user's.
  write_text(path("D/figures/path-gone.svg"), "a figure of a condition this run does not draw");
  ASSERT_EQ(run({"reproduce", "--trials", "2", "--max-steps", "50", "--conditions", "random",
                 "--out", "D"})
                .status,
            0);
  EXPECT_FALSE(std::filesystem::exists(path("D/figures/path-gone.svg")));
  EXPECT_EQ(read_text(path("D/figures/my.png")), "mine");
}

}  // namespace
}  // namespace unstuck
