// Hostile input through the real binary: what a careless or malicious user may type must not
// crash, hang, destroy a user's file or go wrong in silence; each is refused (exit 2, a message
// naming the flag or file) or done right. Every test here is bounded by a few seconds, so the
// suite runs under the sanitizers in CI (docs/robustness.md lists what each holds).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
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
  const std::vector<std::string> args = {
      "reproduce", "--trials", "1", "--max-steps", "5", "--conditions", "random", "--out", "D"};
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

// A journal that is not a regular file is refused at once: a FIFO blocked the open forever, a
// directory was reported as an empty journal.
TEST_F(CliHostile, AJournalThatIsNotAFileIsRefused) {
  std::filesystem::create_directory(path("D"));
  ASSERT_EQ(::mkfifo(path("D/journal.jsonl").c_str(), 0600), 0);
  const std::vector<std::string> resume = {"reproduce", "--resume", "D"};
  EXPECT_REFUSED(run(resume),
                 "D/journal.jsonl: expected a journal (a regular file a run writes), "
                 "got a FIFO");
  EXPECT_REFUSED(run({"reproduce", "--trials", "1", "--max-steps", "5", "--out", "D"}),
                 "got a FIFO");
  std::filesystem::remove(path("D/journal.jsonl"));
  std::filesystem::create_directory(path("D/journal.jsonl"));
  EXPECT_REFUSED(run(resume), "got a directory");
}

constexpr const char* kDiverging = "network.synapses[10].weight=1e308";

// A numerical fault is counted and shown by every command that summarises trials.
TEST_F(CliHostile, NumericalFaultsAreShownByBenchmarkAndEvaluate) {
  CliResult r = run({"benchmark", "--families", "paper", "--trials", "2", "--max-steps", "300",
                     "--conditions", "random,stasis", "--set", kDiverging, "--out", "B"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("warning: 2 of 2 trials of random on paper arena"), std::string::npos)
      << r.out;
  const std::string json = read_text(path("B/benchmark.json"));
  EXPECT_NE(json.find("\"numerical\": 2"), std::string::npos) << json.substr(0, 2000);
  EXPECT_NE(read_text(path("B/benchmark.html")).find("numerical faults"), std::string::npos);
  r = run({"evaluate", "--families", "paper", "--trials", "1", "--max-steps", "300", "--horizons",
           "10", "--bootstrap", "0", "--conditions", "random", "--set", kDiverging, "--out", "E"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("warning: 1 of 1 traces ended in a numerical fault"), std::string::npos)
      << r.out;
  EXPECT_NE(read_text(path("E/detectors.json")).find("\"numerical_traces\": 1"), std::string::npos);
}

// evaluate takes the lock a reproduce holds on its directory.
TEST_F(CliHostile, EvaluateTakesTheLock) {
  testing::Child reproduce(
      {"reproduce", "--trials", "1000000", "--conditions", "reactive", "--out", "D"}, path("out"),
      path("err"));
  for (int i = 0; i < 600 && !std::filesystem::exists(path("D/journal.jsonl")); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(std::filesystem::exists(path("D/journal.jsonl"))) << reproduce.err();
  EXPECT_REFUSED(
      run({"evaluate", "--families", "paper", "--trials", "1", "--max-steps", "200", "--horizons",
           "10", "--out", "D"}),
      "--out: D is in use by process");
  EXPECT_FALSE(std::filesystem::exists(path("D/detectors.json")));
  reproduce.signal(SIGINT);
  EXPECT_EQ(reproduce.wait(60), 130) << reproduce.err();
}

// Every output of a run is checked before its trials: found only after them, a figures file or
// a results.json directory used to cost the whole run (exit 1 after the work).
TEST_F(CliHostile, RunOutputsAreCheckedBeforeTheTrials) {
  const std::vector<std::string> args = {
      "reproduce", "--trials", "1", "--max-steps", "5", "--conditions", "random", "--out", "D"};
  std::filesystem::create_directories(path("D"));
  write_text(path("D/figures"), "a file");
  EXPECT_REFUSED(run(args), "--out: D/figures is not a directory");
  std::filesystem::remove(path("D/figures"));
  std::filesystem::create_directories(path("D/results.json/x"));
  EXPECT_REFUSED(run(args), "--out: D/results.json is a directory");
  EXPECT_FALSE(std::filesystem::exists(path("D/journal.jsonl")));
  std::filesystem::create_symlink("missing", path("L"));
  EXPECT_REFUSED(run({"reproduce", "--trials", "1", "--max-steps", "5", "--out", "L"}),
                 "--out: L is a symbolic link to missing, which does not exist");
  std::filesystem::create_directories(path("B"));
  write_text(path("B/arenas"), "a file");
  EXPECT_REFUSED(run({"benchmark", "--families", "paper", "--trials", "1", "--max-steps", "5",
                      "--conditions", "random", "--out", "B"}),
                 "--out: B/arenas is not a directory");
}

TEST_F(CliHostile, ACrOnlyLogIsNamed) {
  write_text(path("cr.csv"), "a,b,reward\r1,2,0\r3,4,0\r");
  EXPECT_REFUSED(run({"detect", "cr.csv"}), "cr.csv:1: lines end in a carriage return alone");
}

// A family's generator failing on a --set scenario is the settings' fault (exit 2), not a bug.
TEST_F(CliHostile, AFamilyThatCannotTakeTheSettingsIsBadInput) {
  EXPECT_REFUSED(
      run({"benchmark", "--families", "maze", "--arenas", "1", "--trials", "1", "--max-steps", "5",
           "--conditions", "random", "--set", "body.radius=10", "--out", "B"}),
      "--set 'body.radius=10': the maze family cannot draw arena");
}

TEST_F(CliHostile, ABenchmarkResumeMismatchNamesAnEmptySet) {
  testing::Child bench({"benchmark", "--families", "paper", "--trials", "100000", "--conditions",
                        "reactive", "--out", "B"},
                       path("out"), path("err"));
  for (int i = 0; i < 600 && !std::filesystem::exists(path("B/journal")); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  bench.signal(SIGINT);
  ASSERT_EQ(bench.wait(60), 130) << bench.err();
  EXPECT_REFUSED(run({"benchmark", "--resume", "B", "--set", "dt=0.05"}),
                 "was written with no --set, this run has --set dt=0.05");
}

// render checks the levels' ranges, and draws the trace run --trace wrote for a faulted trial.
TEST_F(CliHostile, RenderChecksTheLevelsAndDrawsAFaultedTrace) {
  const std::string head = "step,x,y,stasis,cyclic,gate,patches_left\n0,50,50,0,0,0,4\n";
  write_text(path("s.csv"), head + "1,50,50.1,5,0,0,4\n");
  EXPECT_REFUSED(run({"render", "s.csv", "--figure", "f.svg"}),
                 "s.csv:3: column 'stasis': expected a level in [0, 1], got '5'");
  write_text(path("c.csv"), head + "1,50,50.1,0,-3,0,4\n");
  EXPECT_REFUSED(run({"render", "c.csv", "--figure", "f.svg"}), "column 'cyclic'");
  write_text(path("g.csv"), head + "1,50,50.1,0,0,1e9,4\n");
  EXPECT_REFUSED(run({"render", "g.csv", "--figure", "f.svg"}), "column 'gate': expected a weight");
  write_text(path("n.csv"), head + "1,nan,50.1,0,0,0,4\n2,50,50.2,0,0,0,4\n");
  EXPECT_REFUSED(run({"render", "n.csv", "--figure", "f.svg"}), "before the last row");
  EXPECT_FALSE(std::filesystem::exists(path("f.svg")));

  ASSERT_EQ(run({"scenario", "--write", "d.toml", "--set", kDiverging}).status, 0);
  const CliResult traced = run({"run", "--condition", "random", "--max-steps", "300", "--scenario",
                                "d.toml", "--trace", "t.csv"});
  ASSERT_EQ(traced.status, 0) << traced.err;
  ASSERT_NE(traced.out.find("numerical"), std::string::npos) << traced.out;
  const CliResult r = run({"render", "t.csv", "--scenario", "d.toml", "--figure", "t.svg"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(path("t.svg")));
}

// A scenario cut short: mid-table, the synapse missing its `gated` would be silently ungated, so
// it is refused naming the key and its line; cut between tables, the file is valid (a file may
// state only what it changes) but the check names every key it left out.
TEST_F(CliHostile, AScenarioCutShortIsRefusedOrItsGapsNamed) {
  const std::string whole = scenario_to_toml(paper_scenario());
  const std::string cut_mid = "gated = true\n\n[[network.synapses]]\nfrom = \"RMI\"\nto = \"RM\"\n";
  const std::size_t mid = whole.find(cut_mid);
  ASSERT_NE(mid, std::string::npos);
  write_text(path("mid.toml"), whole.substr(0, mid + cut_mid.size() + std::string("weight = 1.0\n").size()));
  const CliResult r = run({"scenario", "--check", "mid.toml"});
  EXPECT_REFUSED(r, "gated: missing");
  EXPECT_NE(r.err.find("mid.toml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("network.synapses["), std::string::npos) << r.err;

  const std::size_t detectors = whole.find("[detectors.stasis]");
  ASSERT_NE(detectors, std::string::npos);
  write_text(path("short.toml"), whole.substr(0, detectors));
  const CliResult s = run({"scenario", "--check", "short.toml"});
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.err.find("leaves out"), std::string::npos) << s.err;
  for (const char* key : {"detectors", "conditions", "strategies", "classify"})
    EXPECT_NE(s.err.find(std::string(" ") + key), std::string::npos) << key << " in " << s.err;

  write_text(path("whole.toml"), whole);
  const CliResult w = run({"scenario", "--check", "whole.toml"});
  EXPECT_EQ(w.status, 0) << w.err;
  EXPECT_EQ(w.err.find("leaves out"), std::string::npos) << "the written scenario states every key: " << w.err;
}

// A side of 1e300 used to be blamed on the strategies' grid cell it overflowed.
TEST_F(CliHostile, AHugeArenaSideIsBlamedOnItself) {
  const CliResult r = run({"reproduce", "--set", "arena.width=1e300", "--trials", "1",
                           "--max-steps", "5", "--out", "D"});
  EXPECT_REFUSED(r, "--set arena.width=1e300: arena.width: expected a side in (0, 1000000] u");
  EXPECT_EQ(r.err.find("cell"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("D")));
}

// The recurrence detector's lag is bounded by the ring's memory, slots*stride*dt: a small dt
// refuses it only where the detector runs, and the message says which dt.
TEST_F(CliHostile, TheRecurrenceBoundIsCheckedOnlyWhereTheDetectorRuns) {
  EXPECT_EQ(run({"reproduce", "--set", "dt=0.001", "--trials", "1", "--max-steps", "5",
                 "--conditions", "stasis+cyclic", "--out", "A"})
                .status,
            0);
  const CliResult r = run({"reproduce", "--set", "dt=0.001", "--trials", "1", "--max-steps", "5",
                           "--conditions", "stasis+recurrence", "--out", "B"});
  EXPECT_REFUSED(r, "detectors.recurrence.lag: expected a value >= 0 and below the ring's memory");
  EXPECT_NE(r.err.find("at dt = 0.001 s"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("B/results.json")));

  write_text(path("log.csv"), "a,b,reward\n1,2,0\n3,4,0\n");
  const CliResult d = run({"detect", "log.csv", "--dt", "0.001"});
  EXPECT_EQ(d.status, 0) << d.err;
  EXPECT_REFUSED(run({"detect", "log.csv", "--dt", "1e-320", "--cycle-detector", "recurrence"}),
                 "--recurrence-lag: expected");
  EXPECT_REFUSED(run({"detect", "log.csv", "--dt", "0.001", "--recurrence-lag", "2"}),
                 "--recurrence-lag: expected");
}

// Ctrl-C during `detect` (here on a log fed through a FIFO): exit 130, and neither the output
// nor its temporary is left behind.
TEST_F(CliHostile, AnInterruptedDetectLeavesNoFile) {
  std::signal(SIGPIPE, SIG_IGN);  // detect may close its end before the last rows are fed
  ASSERT_EQ(::mkfifo(path("log.fifo").c_str(), 0600), 0);
  testing::Child detect({"detect", "log.fifo", "--output", "out.csv"}, path("o"), path("e"));
  const int fd = ::open(path("log.fifo").c_str(), O_WRONLY);
  ASSERT_GE(fd, 0);
  auto feed = [fd](int rows) {
    std::string text;
    for (int i = 0; i < rows; ++i) text += std::to_string(i % 7) + "," + std::to_string(i % 3) + ",0\n";
    return ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  };
  ASSERT_EQ(::write(fd, "a,b,reward\n", 11), 11);
  ASSERT_TRUE(feed(5000));
  bool temp = false;
  for (int i = 0; i < 600 && !temp; ++i) {
    for (const auto& e : std::filesystem::directory_iterator(dir_))
      temp = temp || e.path().filename().string().rfind("out.csv.tmp.", 0) == 0;
    if (!temp) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(temp) << detect.err();
  detect.signal(SIGINT);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  feed(5000);  // rows after the signal: detect stops at its next check
  ::close(fd);
  EXPECT_EQ(detect.wait(30), 130) << detect.err();
  EXPECT_NE(detect.err().find("interrupted by SIGINT"), std::string::npos) << detect.err();
  EXPECT_FALSE(std::filesystem::exists(path("out.csv")));
  for (const auto& e : std::filesystem::directory_iterator(dir_))
    EXPECT_NE(e.path().filename().string().rfind("out.csv.tmp.", 0), 0u) << e.path();
}

}  // namespace
}  // namespace unstuck
