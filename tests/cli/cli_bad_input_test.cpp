// Bad input through the real binary: every kind of malformed scenario file, sensor log and flag
// gets exit status 2 and a message naming the file, line, column, key or flag and what was
// expected.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <regex>
#include <thread>

#include "cli_process.hpp"
#include "input_file.hpp"
#include "robust_scenarios.hpp"
#include "scenario_toml.hpp"

namespace unstuck {
namespace {

using testing::CliResult;
using testing::run_cli;
using testing::scratch_dir;
using testing::write_text;

class CliBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_dir(std::string("bad_input_") +
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  // Writes `text` to a file and checks it with `unstuck scenario --check`.
  CliResult check_scenario(const std::string& text, const std::string& name = "s.toml") {
    file_ = (dir_ / name).string();
    write_text(file_, text);
    return run_cli({"scenario", "--check", file_}, dir_);
  }
  CliResult check_scenario(const Scenario& s) { return check_scenario(scenario_to_toml(s)); }
  std::filesystem::path dir_;
  std::string file_;
};

// 1-based number of the first line of `text` that starts with `prefix`.
int line_of(const std::string& text, const std::string& prefix) {
  int line = 1;
  std::size_t at = 0;
  while (at < text.size()) {
    if (text.compare(at, prefix.size(), prefix) == 0) return line;
    at = text.find('\n', at);
    if (at == std::string::npos) break;
    ++at;
    ++line;
  }
  return -1;
}

#define EXPECT_REFUSED(result, needle)                                                  \
  do {                                                                                   \
    const CliResult& r_ = (result);                                                      \
    EXPECT_EQ(r_.status, 2) << r_.err;                                                   \
    EXPECT_NE(r_.err.find(needle), std::string::npos) << "expected '" << (needle)        \
                                                      << "' in: " << r_.err;             \
  } while (0)

TEST_F(CliBadInput, ValidScenarioIsAccepted) {
  const CliResult r = check_scenario(testing::robust_scenario(true));
  EXPECT_EQ(r.status, 0) << r.err;
}

// Food sealed away from the start is allowed (the walled test arena relies on it) but warned
// about, by every command that loads the scenario.
TEST_F(CliBadInput, UnreachablePatchesAreWarnedAbout) {
  const std::string warning =
      "unstuck: warning: " + (dir_ / "s.toml").string() +
      ": arena.patches[0] at (50.0, 80.0) cannot be reached from arena.start_region by a body of "
      "radius 2.0 (walls and barriers close it off; flood fill on a 0.2 u grid): no trial can "
      "find all food\n";
  CliResult r = check_scenario(testing::robust_scenario(true));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, warning);
  r = run_cli({"run", "--condition", "random", "--max-steps", "10", "--scenario", file_}, dir_);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, warning);
  // A doorway in the wall as wide as the body (4 u): no warning.
  Scenario s = testing::robust_scenario(true);
  s.arena.barriers = {{{0.0, 50.0}, {48.0, 50.0}}, {{52.0, 50.0}, {100.0, 50.0}}};
  r = check_scenario(s);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  // Narrower than the body by 0.6 u, more than the grid's slack (2 sqrt(2) cells of 0.2 u):
  // sealed.
  s.arena.barriers = {{{0.0, 50.0}, {48.3, 50.0}}, {{51.7, 50.0}, {100.0, 50.0}}};
  EXPECT_EQ(check_scenario(s).err, warning);
}

TEST_F(CliBadInput, ScenarioSyntaxErrorNamesFileLineAndColumn) {
  const std::string text = scenario_to_toml(testing::robust_scenario()) + "\n[body\nx = 1\n";
  const int line = line_of(text, "[body\n");
  EXPECT_REFUSED(check_scenario(text), file_ + ":" + std::to_string(line) + ":");
  EXPECT_REFUSED(check_scenario(text), "TOML syntax error");
}

TEST_F(CliBadInput, ScenarioUnknownKeyIsNotIgnored) {
  std::string text = scenario_to_toml(testing::robust_scenario());
  text.insert(text.find("[body]\n") + 7, "raduis = 3.0\n");
  const int line = line_of(text, "raduis");
  EXPECT_REFUSED(check_scenario(text),
                 file_ + ":" + std::to_string(line) + ":10: body.raduis: unknown key");
  EXPECT_REFUSED(check_scenario("[arena]\nwidht = 3\n"), "arena.widht: unknown key");
  EXPECT_REFUSED(check_scenario("[bodi]\n"), ":1:1: bodi: unknown key");
}

TEST_F(CliBadInput, ScenarioWrongTypeNamesKey) {
  EXPECT_REFUSED(check_scenario("dt = \"fast\"\n"), ":1:6: dt: expected a number");
  EXPECT_REFUSED(check_scenario("[classify]\nwindow_steps = 2.5\n"),
                 ":2:16: classify.window_steps: expected an integer");
}

TEST_F(CliBadInput, ScenarioNonPositiveRadiiAndTimeConstants) {
  Scenario s = testing::robust_scenario();
  s.body.radius = 0.0;
  const std::string text = scenario_to_toml(s);
  EXPECT_REFUSED(check_scenario(text), file_ + ":" + std::to_string(line_of(text, "radius = 0")));
  EXPECT_REFUSED(check_scenario(text), "body.radius: expected a finite value > 0");

  s = testing::robust_scenario();
  s.body.radius = -1.5;
  EXPECT_REFUSED(check_scenario(s), "body.radius: expected a finite value > 0");
  s = testing::robust_scenario();
  s.food.radius_per_sqrt_size = -3;
  EXPECT_REFUSED(check_scenario(s), "food.radius_per_sqrt_size: expected a finite value > 0");
  s = testing::robust_scenario();
  s.network.neurons[2].time_constant = 0.0;
  EXPECT_REFUSED(check_scenario(s), "network.neurons[2] (TS).time_constant: expected a finite "
                                    "time constant > 0 s");
  s.network.neurons[2].time_constant = -0.5;
  EXPECT_REFUSED(check_scenario(s), "network.neurons[2] (TS).time_constant");
}

TEST_F(CliBadInput, ScenarioStepTooLargeForTheFastestNeuron) {
  Scenario s = testing::robust_scenario();
  s.network.neurons[3].time_constant = 0.25;  // LM, the fastest
  s.dt = 0.3;
  const std::string text = scenario_to_toml(s);
  EXPECT_REFUSED(check_scenario(text),
                 file_ + ":" + std::to_string(line_of(text, "dt = ")) + ":6: dt: expected a step "
                                                                        "<= the fastest neuron "
                                                                        "time constant (LM: 0.25 s), for a stable Euler integration, got 0.3");
  s.dt = 0.25;
  EXPECT_EQ(check_scenario(s).status, 0);
}

TEST_F(CliBadInput, ScenarioPatchOverlappingABarrier) {
  Scenario s = testing::robust_scenario(true);  // barrier along y = 50
  s.arena.patches[0].center = {50.0, 52.0};     // radius 3: reaches over the barrier
  EXPECT_REFUSED(check_scenario(s), "arena.patches[0]: expected a patch that does not overlap "
                                    "arena.barriers[0]");
}

TEST_F(CliBadInput, ScenarioStartRegionWithoutFreeSpace) {
  Scenario s = testing::robust_scenario();
  s.arena.start_region = {49.0, 79.0, 51.0, 81.0};  // inside the patch
  EXPECT_REFUSED(check_scenario(s), "arena.start_region: no free start point");
  s.arena.start_region = {0.5, 0.5, 1.5, 1.5};  // closer to the walls than the body radius
  EXPECT_REFUSED(check_scenario(s), "arena.start_region: no free start point");
  s.arena.start_region = {150.0, 10.0, 190.0, 40.0};  // outside the walls
  EXPECT_REFUSED(check_scenario(s), "arena.start_region: expected x0 and x1 within the arena");
  // Inverted: the message quotes the two coordinates as written.
  s.arena.start_region = {10.0, 40.0, 90.0, 10.0};
  EXPECT_REFUSED(check_scenario(s),
                 "arena.start_region: expected x0 <= x1 and y0 <= y1, got y0 = 40, y1 = 10");
  s.arena.start_region = {60.0, 10.0, 20.5, 40.0};
  EXPECT_REFUSED(check_scenario(s),
                 "arena.start_region: expected x0 <= x1 and y0 <= y1, got x0 = 60, x1 = 20.5");
}

TEST_F(CliBadInput, ScenarioNonFiniteNumbers) {
  EXPECT_REFUSED(check_scenario("dt = nan\n"), ":1:6: dt: expected a finite number, got nan");
  EXPECT_REFUSED(check_scenario("[body]\nk_v = inf\n"),
                 ":2:7: body.k_v: expected a finite number, got inf");
  EXPECT_REFUSED(check_scenario("[detectors.gate]\nw_max = -inf\n"),
                 "detectors.gate.w_max: expected a finite number, got -inf");
  Scenario s = testing::robust_scenario(true);
  s.arena.barriers[0].a.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_REFUSED(check_scenario(s),
                 "arena.barriers[0].from: expected a point [x, y] of finite numbers, got nan");
  s = testing::robust_scenario();
  s.network.synapses[0].weight = std::numeric_limits<double>::infinity();
  EXPECT_REFUSED(check_scenario(s), "network.synapses[0].weight: expected a finite number");
}

TEST_F(CliBadInput, ScenarioErrorsAreTheSameForEveryCommand) {
  const std::string bad = (dir_ / "bad.toml").string();
  write_text(bad, "[body]\nradius = -1\n");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"run", "--condition", "random", "--scenario", bad},
        std::vector<std::string>{"reproduce", "--scenario", bad, "--out", (dir_ / "o").string()}}) {
    const CliResult r = run_cli(args, dir_);
    EXPECT_REFUSED(r, bad + ":2:10: body.radius: expected a finite value > 0");
  }
  EXPECT_REFUSED(run_cli({"scenario", "--check", (dir_ / "missing.toml").string()}, dir_),
                 "missing.toml: cannot open scenario file: No such file or directory");
}

// Only what reads as a stream of bytes is a scenario; a directory or a read error is not an
// empty (that is, the built-in) scenario.
TEST_F(CliBadInput, ScenarioMustBeAFileAFifoOrStandardInput) {
  const std::string dir = (dir_ / "a_directory").string();
  std::filesystem::create_directories(dir);
  EXPECT_REFUSED(run_cli({"scenario", "--check", dir}, dir_),
                 dir +
                     ": cannot read scenario file: expected a regular file, a FIFO or - for "
                     "standard input, got a directory");
  const CliResult r = run_cli(
      {"reproduce", "--scenario", dir, "--trials", "1", "--out", (dir_ / "o").string()}, dir_);
  EXPECT_REFUSED(r, "got a directory");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "o" / "results.json"));
  // Reading /proc/self/mem fails (EIO at address 0): an error with the system's reason.
  EXPECT_REFUSED(run_cli({"scenario", "--check", "/proc/self/mem"}, dir_),
                 "/proc/self/mem: cannot read scenario file: Input/output error");
  // A symbolic link loop says so.
  std::filesystem::create_symlink("loop_b.toml", dir_ / "loop_a.toml");
  std::filesystem::create_symlink("loop_a.toml", dir_ / "loop_b.toml");
  EXPECT_REFUSED(run_cli({"scenario", "--check", (dir_ / "loop_a.toml").string()}, dir_),
                 "cannot open scenario file: Too many levels of symbolic links");

  // Standard input and a FIFO are read.
  Scenario s = testing::robust_scenario();
  s.arena.patches.push_back({{20.0, 80.0}, 1.0});  // not the built-in scenario
  write_text(dir_ / "s.toml", scenario_to_toml(s));
  const CliResult in = run_cli({"scenario", "--check", "-"}, dir_, 60, dir_ / "s.toml");
  EXPECT_EQ(in.status, 0) << in.err;
  EXPECT_NE(in.out.find("valid scenario (2 patches, 0 barriers, 9 neurons)"), std::string::npos)
      << in.out;
  const auto fifo = dir_ / "s.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] { write_text(fifo, scenario_to_toml(s)); });
  const CliResult f = run_cli({"scenario", "--check", fifo.string()}, dir_, 60);
  writer.join();
  EXPECT_EQ(f.status, 0) << f.err;
  EXPECT_NE(f.out.find("(2 patches, 0 barriers, 9 neurons)"), std::string::npos) << f.out;
}

// A scenario file is read only up to kMaxScenarioBytes (named in the message), before parsing.
TEST_F(CliBadInput, ScenarioSizeIsCappedBeforeParsing) {
  // At the cap exactly: a comment of that length is a valid scenario (every key the default).
  std::string text = "#" + std::string(kMaxScenarioBytes - 2, 'x') + "\n";
  ASSERT_EQ(text.size(), kMaxScenarioBytes);
  EXPECT_EQ(check_scenario(text).status, 0);
  text += "\n";
  EXPECT_REFUSED(check_scenario(text), file_ +
                                           ": scenario file too large: expected at most "
                                           "4194304 bytes (4 MiB), got 4194305 bytes");
  // Through standard input the size is not known beforehand: reading stops past the cap.
  EXPECT_REFUSED(run_cli({"scenario", "--check", "-"}, dir_, 60, file_),
                 "<stdin>: scenario file too large: expected at most 4194304 bytes (4 MiB), got "
                 "more");
}

TEST_F(CliBadInput, ConditionListsHoldEachConditionOnce) {
  const std::string out = (dir_ / "o").string();
  EXPECT_REFUSED(run_cli({"reproduce", "--out", out, "--conditions", "stasis,stasis"}, dir_),
                 "--conditions: expected each condition once, got 'stasis' twice");
  EXPECT_REFUSED(run_cli({"reproduce", "--out", out, "--conditions", "random,stasis,random"}, dir_),
                 "got 'random' twice");
  EXPECT_REFUSED(run_cli({"reproduce", "--out", out, "--conditions", ""}, dir_),
                 "--conditions: expected a comma-separated list of condition names, got '' (an "
                 "empty list)");
  EXPECT_REFUSED(run_cli({"reproduce", "--out", out, "--conditions", "random,,stasis"}, dir_),
                 "(an empty name)");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "o"));
}

// Exit status 2 also when the environment refuses what a flag names: an --out that is a file,
// an output in a missing directory or that is a directory. Nothing is replaced.
TEST_F(CliBadInput, PathsThatCannotBeWrittenAreExit2) {
  write_text(dir_ / "a_file", "mine\n");
  EXPECT_REFUSED(run_cli({"reproduce", "--out", (dir_ / "a_file").string(), "--trials", "1"}, dir_),
                 "--out: " + (dir_ / "a_file").string() + " exists and is not a directory");
  EXPECT_EQ(testing::read_text(dir_ / "a_file"), "mine\n");
  write_text(dir_ / "log.csv", "a,reward\n1,0\n");
  EXPECT_REFUSED(run_cli({"detect", (dir_ / "log.csv").string(), "--output",
                          (dir_ / "no" / "such" / "out.csv").string()},
                         dir_),
                 "out.csv: cannot open for writing: No such file or directory");
  std::filesystem::create_directories(dir_ / "d");
  EXPECT_REFUSED(run_cli({"scenario", "--write", (dir_ / "d").string()}, dir_),
                 "cannot write: expected a regular file, a FIFO, a character device or - for "
                 "standard output, got a directory");
  EXPECT_TRUE(std::filesystem::is_directory(dir_ / "d"));
}

class CliBadLog : public CliBadInput {
 protected:
  CliResult detect(const std::string& csv, std::vector<std::string> flags = {}) {
    file_ = (dir_ / "log.csv").string();
    write_text(file_, csv);
    flags.insert(flags.begin(), {"detect", file_});
    return run_cli(flags, dir_);
  }
};

TEST_F(CliBadLog, ValidLogIsAccepted) {
  const CliResult r = detect("step,a,b,reward\n0,1,2,0\n1,1,2,0\n");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3);
}

TEST_F(CliBadLog, RaggedRowNamesTheRow) {
  EXPECT_REFUSED(detect("a,b,reward\n1,2,0\n3,4\n"),
                 file_ + ":3: expected 3 columns as in the header, got 2");
  EXPECT_REFUSED(detect("a,b,reward\n1,2,0,5\n"), ":2: expected 3 columns as in the header, got 4");
}

TEST_F(CliBadLog, NonNumericAndNonFiniteCellsNameRowAndColumn) {
  EXPECT_REFUSED(detect("a,b,reward\n1,2,0\n1,x,0\n"),
                 file_ + ":3: column 2 ('b'): expected a finite number, got 'x'");
  for (const char* cell : {"nan", "inf", "-inf", "1e999", "", "0x10", "1,5"}) {
    const std::string csv = std::string("a,b,reward\n1,2,0\n\"") + cell + "\",2,0\n";
    EXPECT_REFUSED(detect(csv), ":3: column 1 ('a'): expected a finite number, got '" +
                                    std::string(cell) + "'");
  }
  EXPECT_REFUSED(detect("a,b,reward\n1,2,nan\n"), ":2: column 3 ('reward'): expected a finite");
  EXPECT_REFUSED(detect("a,b\n\"1,2\n"), ":2: unterminated quoted field");
}

// alpha_tau * dt <= 1 ties two flags: the one given is blamed, with the value given.
TEST_F(CliBadLog, TheFlagGivenIsBlamedForAnOutOfRangeProduct) {
  const std::string csv = "a,reward\n1,0\n2,0\n";
  CliResult r = detect(csv, {"--dt", "1e308"});
  EXPECT_REFUSED(r, "unstuck: --dt: expected a step with alpha_tau*dt <= 1 (alpha_tau is ");
  EXPECT_REFUSED(r, "--alpha-tau sets it), got 1e+308\n");
  EXPECT_REFUSED(detect(csv, {"--dt", "100", "--alpha-tau", "0.5"}),
                 "unstuck: --alpha-tau, --dt: expected alpha_tau*dt <= 1, got --alpha-tau 0.5 "
                 "and --dt 100.0\n");
  EXPECT_REFUSED(detect(csv, {"--alpha-tau", "20"}),
                 "unstuck: --alpha-tau: expected a value with 0 <= alpha_tau*dt <= 1, got 20\n");
}

// A NUL byte (or any control character) in a cell is written as \xNN, so the message is whole.
TEST_F(CliBadLog, ControlCharactersInACellDoNotCutTheMessage) {
  const std::string nul(1, '\0');
  const CliResult r = detect("a,b,reward\n1,2,0\n1,x" + nul + "y\x01,0\n");
  EXPECT_REFUSED(r, file_ + ":3: column 2 ('b'): expected a finite number, got 'x\\x00y\\x01'\n");
  EXPECT_REFUSED(detect("a,b" + nul + "c,reward\n1,2,0\n1,z,0\n"),
                 ":3: column 2 ('b\\x00c'): expected a finite number, got 'z'");
}

// The header is read in time linear in its width: a log of 100,000 columns (measured: under
// 0.2 s, where a quadratic search took 8 s) is read whole, and a repeated name found.
TEST_F(CliBadLog, AHeaderOfAHundredThousandColumns) {
  const int n = 100'000;
  std::string header, row;
  for (int i = 0; i < n; ++i) {
    header += (i ? ",s" : "s") + std::to_string(i);
    row += (i ? ",0." : "0.") + std::to_string(i % 7);
  }
  CliResult r = detect(header + ",reward\n" + row + ",0\n" + row + ",1\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "step,stasis,cyclic,gate\n0,0.0,0.0,0.0\n1,0.0,0.0,0.0\n");
  // The last sensor can be named, and a duplicate at the very end is found.
  r = detect(header + ",reward\n" + row + ",0\n", {"--sensors", "s99999,s0"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_REFUSED(detect(header + ",s77777\n" + row + ",0\n"),
                 ":1: column name 's77777' appears twice");
}

TEST_F(CliBadLog, MissingColumnsAndEmptyFiles) {
  EXPECT_REFUSED(detect("a,b,reward\n1,2,0\n", {"--sensors", "a,zz"}),
                 "--sensors: no column named 'zz' in " + file_);
  EXPECT_REFUSED(detect("a,b,reward\n1,2,0\n", {"--reward", "r"}),
                 "--reward: no column named 'r' in " + file_);
  EXPECT_REFUSED(detect(""), file_ + ": empty file (expected a header row)");
  EXPECT_REFUSED(detect("\n\n  \n"), file_ + ": empty file");
  EXPECT_REFUSED(detect("a,b,reward\n"), file_ + ": no data rows after the header");
  EXPECT_REFUSED(detect("step,reward\n1,0\n"), "no sensor columns");
  EXPECT_REFUSED(detect("a,,reward\n1,2,0\n"), ":1: column 2 has an empty name");
  EXPECT_REFUSED(detect("a,a,reward\n1,2,0\n"), ":1: column name 'a' appears twice");
  EXPECT_REFUSED(run_cli({"detect", (dir_ / "none.csv").string()}, dir_),
                 "none.csv: cannot open input file");
}

// Writes a log of `rows` rows of three sensors and a reward.
void write_log(const std::filesystem::path& p, long rows) {
  std::ofstream out(p);
  out << "step,a,b,c,reward\n";
  for (long i = 0; i < rows; ++i)
    out << i << ',' << 0.001 * static_cast<double>(i % 977) << ",0.123456789012345678,"
        << (i % 50 < 25 ? 1 : 0) << ",0\n";
}

TEST_F(CliBadLog, HugeLogIsStreamedInConstantMemory) {
  // Under AddressSanitizer freed blocks wait in a quarantine that grows with the allocations
  // made; switch it off so that resident memory measures what the program holds.
  std::string asan = std::getenv("ASAN_OPTIONS") ? std::getenv("ASAN_OPTIONS") : "";
  ::setenv("ASAN_OPTIONS", (asan + (asan.empty() ? "" : ":") + "quarantine_size_mb=0").c_str(), 1);
#if defined(__SANITIZE_ADDRESS__) || !defined(NDEBUG)
  const long big = 300'000;
#else
  const long big = 2'000'000;
#endif
  const long small = big / 100;
  write_log(dir_ / "small.csv", small);
  write_log(dir_ / "big.csv", big);
  const CliResult a = run_cli({"detect", (dir_ / "small.csv").string()}, dir_);
  const CliResult b = run_cli({"detect", (dir_ / "big.csv").string()}, dir_);
  ::setenv("ASAN_OPTIONS", asan.c_str(), 1);
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(std::count(b.out.begin(), b.out.end(), '\n'), big + 1);
  // 100 times the rows (tens of MB of input and output) in about the same memory.
  EXPECT_LT(b.max_rss_kib - a.max_rss_kib, 4 * 1024)
      << "small " << a.max_rss_kib << " KiB, big " << b.max_rss_kib << " KiB";
}

TEST_F(CliBadInput, EveryNumericFlagIsRangeChecked) {
  const std::string out = (dir_ / "o").string();
  struct Case {
    std::vector<std::string> args;
    std::string flag;
  };
  write_text(dir_ / "log.csv", "a,reward\n1,0\n2,0\n");
  const std::string log = (dir_ / "log.csv").string();
  const std::vector<Case> cases = {
      {{"reproduce", "--out", out, "--seed", "-1"}, "--seed"},
      {{"reproduce", "--out", out, "--seed", "18446744073709551616"}, "--seed"},
      {{"reproduce", "--out", out, "--seed", "1e3"}, "--seed"},
      {{"reproduce", "--out", out, "--trials", "0"}, "--trials"},
      {{"reproduce", "--out", out, "--trials", "2.5"}, "--trials"},
      {{"reproduce", "--out", out, "--threads", "-1"}, "--threads"},
      {{"reproduce", "--out", out, "--max-steps", "0"}, "--max-steps"},
      {{"reproduce", "--out", out, "--max-steps", "-5"}, "--max-steps"},
      {{"reproduce", "--out", out, "--conditions", "random,bogus"}, "--conditions"},
      {{"reproduce", "--out", out, "--starts", "paired"}, "--starts"},
      {{"run", "--condition", "random", "--starts", "same"}, "--starts"},
      {{"run", "--condition", "bogus"}, "--condition"},
      {{"run", "--condition", "random", "--seed", "x"}, "--seed"},
      {{"run", "--condition", "random", "--trial", "-1"}, "--trial"},
      {{"run", "--condition", "random", "--max-steps", "0"}, "--max-steps"},
      {{"detect", log, "--dt", "0"}, "--dt: expected a finite value > 0"},
      {{"detect", log, "--dt", "nan"}, "--dt: expected a finite value > 0"},
      {{"detect", log, "--dt", "-0.1"}, "--dt"},
      {{"detect", log, "--k1", "-1"}, "--k1: expected a finite value >= 0"},
      {{"detect", log, "--k2", "inf"}, "--k2: expected a finite value >= 0"},
      {{"detect", log, "--tau-s", "-0.5"}, "--tau-s: expected a finite value >= 0"},
      {{"detect", log, "--alpha-tau", "20"}, "--alpha-tau: expected a value with 0 <= alpha_tau*dt <= 1"},
      {{"detect", log, "--alpha-tau", "-1"}, "--alpha-tau"},
      {{"detect", log, "--k3", "-1"}, "--k3: expected a finite value >= 0"},
      {{"detect", log, "--k4", "1e999"}, "--k4: expected a finite value >= 0"},
      {{"detect", log, "--window", "0"}, "--window: expected a finite value > 0"},
      {{"detect", log, "--w-max", "-1"}, "--w-max: expected a finite value >= 0"},
      {{"detect", log, "--tau-sigma", "1"}, "--tau-sigma: expected a value in [0, 1)"},
      {{"detect", log, "--tau-sigma", "-0.1"}, "--tau-sigma"},
      {{"detect", log, "--lambda", "0"}, "--lambda: expected a finite value > 0"},
      {{"detect", log, "--k1", "abc"}, "--k1"},
  };
  for (const Case& c : cases) {
    const CliResult r = run_cli(c.args, dir_, 60);
    std::string cmd;
    for (const std::string& a : c.args) cmd += a + " ";
    EXPECT_EQ(r.status, 2) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << cmd << "\n" << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "o" / "results.json"));
}

}  // namespace
}  // namespace unstuck
