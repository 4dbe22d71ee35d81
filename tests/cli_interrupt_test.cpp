// Interrupting `unstuck reproduce` through the real binary: SIGINT/SIGTERM stop it within a
// second with exit status 130 and its journal kept; --resume finishes the run and writes the
// same results.json, run for run, as an uninterrupted run; another experiment's journal is
// refused; the progress line appears on a terminal only.
#include <gtest/gtest.h>
#include <pty.h>

#include <nlohmann/json.hpp>

#include "cli_process.hpp"
#include "condition_names.hpp"
#include "journal.hpp"
#include "results_json.hpp"
#include "robust_scenarios.hpp"
#include "scenario_toml.hpp"

namespace unstuck {
namespace {

using testing::Child;
using testing::read_text;
using testing::run_cli;
using testing::scratch_dir;
using testing::write_text;

// Every trial of the walled scenario runs to the step limit, so a run's length is known:
// 2 conditions x kTrials x kMaxSteps steps, a few seconds in an optimised build.
#if defined(__SANITIZE_ADDRESS__) || !defined(NDEBUG)
constexpr const char* kMaxSteps = "20000";
#else
constexpr const char* kMaxSteps = "200000";
#endif
constexpr const char* kTrials = "12";

std::size_t line_count(const std::filesystem::path& p) {
  const std::string text = read_text(p);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// Waits until the journal holds `lines` complete lines; false if the child ended first.
bool wait_for_lines(const Child& child, const std::filesystem::path& journal, std::size_t lines) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    if (std::filesystem::exists(journal) && line_count(journal) >= lines) return child.running();
    if (!child.running()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// results.json without what legitimately differs between runs (timing, the command line).
nlohmann::json comparable(const std::filesystem::path& p) {
  nlohmann::json j = nlohmann::json::parse(read_text(p));
  for (const char* key : {"wall_seconds", "steps_per_second", "command"}) j.erase(key);
  return j;
}

class CliInterrupt : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    scenario_ = dir_ / "walled.toml";
    write_text(scenario_, scenario_to_toml(testing::robust_scenario(true)));
  }
  // One trial at a time per thread (--lanes 1), so that trials end one after another and each
  // signal lands while trials are still running: in SIMD lanes, the 16 trials in flight on two
  // threads end close together, and a signal after the last could find the run already over.
  std::vector<std::string> reproduce(const std::filesystem::path& out) const {
    return {"reproduce", "--scenario", scenario_.string(), "--trials", kTrials, "--max-steps",
            kMaxSteps,  "--conditions", "random,stasis+cyclic", "--seed", "11", "--threads", "2",
            "--lanes",  "1", "--out", out.string()};
  }
  std::filesystem::path dir_, scenario_;
};

TEST_F(CliInterrupt, SignalsStopKeepTheJournalAndResumeMatchesAnUninterruptedRun) {
  const auto full = dir_ / "full", cut = dir_ / "cut";
  const auto started = std::chrono::steady_clock::now();
  const auto uninterrupted = run_cli(reproduce(full), dir_);
  const double full_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ASSERT_EQ(uninterrupted.status, 0) << uninterrupted.err;
  ASSERT_TRUE(std::filesystem::exists(full / "results.json"));
  EXPECT_FALSE(std::filesystem::exists(full / kJournalName)) << "a complete run keeps no journal";
  // Standard error is a file here, not a terminal: no progress line, however long the run.
  EXPECT_GT(full_seconds, 1.0) << "the run is too short to show that no progress line appears";
  EXPECT_EQ(uninterrupted.err.find('\r'), std::string::npos) << uninterrupted.err;
  EXPECT_EQ(uninterrupted.err.find("steps/s"), std::string::npos) << uninterrupted.err;

  // 1. SIGINT after a few trials.
  const auto journal = cut / kJournalName;
  std::size_t journaled = 0;
  {
    Child child(reproduce(cut), dir_ / "out1", dir_ / "err1");
    ASSERT_TRUE(wait_for_lines(child, journal, 1 + 3)) << "the run ended before 3 trials";
    const auto signalled = std::chrono::steady_clock::now();
    child.signal(SIGINT);
    const int status = child.wait(30);
    const double stop_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
    EXPECT_EQ(status, 130) << child.err();
    EXPECT_LT(stop_seconds, 1.0);
    EXPECT_NE(child.err().find("interrupted by SIGINT"), std::string::npos) << child.err();
    EXPECT_NE(child.err().find("--resume " + cut.string()), std::string::npos) << child.err();
    EXPECT_FALSE(std::filesystem::exists(cut / "results.json"));
    journaled = line_count(journal) - 1;
    EXPECT_GE(journaled, 3u);
    EXPECT_LT(journaled, 24u);
    EXPECT_NE(child.err().find(std::to_string(journaled) + " of 24 trials done"),
              std::string::npos)
        << child.err();
  }
  // A kill in the middle of a journal write leaves a torn last line: resume must shrug it off.
  write_text(journal, read_text(journal) + "{\"condition\":\"random\",\"trial\":");

  // 2. Resume (settings from the journal), stopped again by SIGTERM.
  const std::vector<std::string> resume = {"reproduce", "--resume", cut.string(), "--scenario",
                                           scenario_.string(), "--threads", "2", "--lanes", "1"};
  {
    Child child(resume, dir_ / "out2", dir_ / "err2");
    ASSERT_TRUE(wait_for_lines(child, journal, 1 + journaled + 2)) << child.err();
    child.signal(SIGTERM);
    EXPECT_EQ(child.wait(30), 130) << child.err();
    EXPECT_NE(child.err().find("interrupted by SIGTERM"), std::string::npos) << child.err();
    EXPECT_NE(child.out().find("resuming: " + std::to_string(journaled) + " trials"),
              std::string::npos)
        << child.out();
    EXPECT_FALSE(std::filesystem::exists(cut / "results.json"));
    EXPECT_GE(line_count(journal) - 1, journaled + 2);
  }

  // 3. Resume to the end.
  const auto finished = run_cli(resume, dir_);
  ASSERT_EQ(finished.status, 0) << finished.err;
  EXPECT_FALSE(std::filesystem::exists(journal));
  const nlohmann::json a = comparable(full / "results.json");
  const nlohmann::json b = comparable(cut / "results.json");
  ASSERT_EQ(a["conditions"].size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    ASSERT_EQ(a["conditions"][c]["runs"].size(), 12u);
    for (std::size_t t = 0; t < 12; ++t)
      EXPECT_EQ(a["conditions"][c]["runs"][t], b["conditions"][c]["runs"][t]) << c << " " << t;
  }
  EXPECT_EQ(a, b);
}

TEST_F(CliInterrupt, ResumeUsesTheJournalAndRefusesAnotherExperiment) {
  // A hand-written journal of the experiment (seed 11, 2 trials of random, 300 steps,
  // independent starts) with trial 0 recorded: the resumed run must take it from the journal,
  // not run it again, and must take its starts too.
  const auto run_dir = dir_ / "run";
  std::filesystem::create_directories(run_dir);
  const auto journal = run_dir / kJournalName;
  const Scenario s = load_scenario(scenario_);
  JournalHeader h{11, 2, 300, {testing::condition("random")}, scenario_hash(scenario_to_toml(s)),
                  Starts::independent};
  TrialResult recorded;
  recorded.seed = trial_seed(11, testing::condition("random"), 0);
  recorded.steps = 123;  // not what the simulation gives (300): proves the journal is used
  recorded.failure = Failure::other;
  {
    JournalWriter w = JournalWriter::create(journal, h);
    w.append(0, 0, recorded);
  }
  const std::string text = read_text(journal);
  auto status_and_err = [&](std::vector<std::string> args) {
    const auto r = run_cli(args, dir_);
    return std::make_pair(r.status, r.err);
  };
  const std::string d = run_dir.string(), f = scenario_.string();

  auto [s1, e1] = status_and_err({"reproduce", "--resume", d, "--scenario", f, "--seed", "12"});
  EXPECT_EQ(s1, 2);
  EXPECT_NE(e1.find("--seed: the journal " + journal.string() + " was written with seed 11"),
            std::string::npos)
      << e1;
  auto [s2, e2] = status_and_err({"reproduce", "--resume", d});  // built-in scenario
  EXPECT_EQ(s2, 2);
  EXPECT_NE(e2.find("--scenario/--set:"), std::string::npos) << e2;
  auto [s10, e10] = status_and_err({"reproduce", "--resume", d, "--scenario", f, "--set",
                                    "body.k_v=1"});  // the file's scenario, changed
  EXPECT_EQ(s10, 2);
  EXPECT_NE(e10.find("--scenario/--set: the journal"), std::string::npos) << e10;
  auto [s3, e3] = status_and_err({"reproduce", "--resume", d, "--scenario", f, "--trials", "3"});
  EXPECT_EQ(s3, 2);
  EXPECT_NE(e3.find("--trials:"), std::string::npos) << e3;
  auto [s4, e4] = status_and_err({"reproduce", "--resume", d, "--scenario", f, "--conditions",
                                  "random,stasis"});
  EXPECT_EQ(s4, 2);
  EXPECT_NE(e4.find("--conditions:"), std::string::npos) << e4;
  auto [s9, e9] =
      status_and_err({"reproduce", "--resume", d, "--scenario", f, "--starts", "shared"});
  EXPECT_EQ(s9, 2);
  EXPECT_NE(e9.find("--starts: the journal " + journal.string() +
                    " was written with starts independent, this run has shared"),
            std::string::npos)
      << e9;
  auto [s5, e5] = status_and_err({"reproduce", "--resume", d, "--out", (dir_ / "x").string()});
  EXPECT_EQ(s5, 2);
  EXPECT_NE(e5.find("--out: conflicts with --resume"), std::string::npos) << e5;
  auto [s6, e6] = status_and_err({"reproduce", "--resume", (dir_ / "nothing").string()});
  EXPECT_EQ(s6, 2);
  EXPECT_NE(e6.find("--resume: no journal"), std::string::npos) << e6;
  // A fresh run must not overwrite an unfinished run's journal.
  auto [s7, e7] = status_and_err({"reproduce", "--out", d, "--scenario", f, "--trials", "2",
                                  "--max-steps", "300", "--conditions", "random"});
  EXPECT_EQ(s7, 2);
  EXPECT_NE(e7.find("holds the journal of an unfinished run"), std::string::npos) << e7;
  // A malformed line in the middle.
  write_text(journal, text + "garbage\n" + text.substr(text.find('\n') + 1));
  auto [s8, e8] = status_and_err({"reproduce", "--resume", d, "--scenario", f});
  EXPECT_EQ(s8, 2);
  EXPECT_NE(e8.find(journal.string() + ":3: malformed journal line"), std::string::npos) << e8;
  write_text(journal, text);
  EXPECT_EQ(read_text(journal), text) << "refusals leave the journal as it was";

  // The same experiment resumes: trial 0 from the journal, trial 1 simulated.
  const auto ok = run_cli({"reproduce", "--resume", d, "--scenario", f}, dir_);
  ASSERT_EQ(ok.status, 0) << ok.err;
  const auto j = nlohmann::json::parse(read_text(run_dir / "results.json"));
  EXPECT_EQ(j["seed"], 11);
  EXPECT_EQ(j["trials"], 2);
  EXPECT_EQ(j["max_steps"], 300);
  EXPECT_EQ(j["starts"], "independent");
  const auto& runs = j["conditions"][0]["runs"];
  EXPECT_EQ(runs[0]["steps"], 123);
  EXPECT_EQ(runs[0]["failure"], "other");
  EXPECT_EQ(runs[1]["steps"], 300);
  EXPECT_EQ(runs[1]["seed"], trial_seed(11, testing::condition("random"), 1));
  EXPECT_EQ(j["total_steps"], 423);
}

TEST_F(CliInterrupt, ProgressLineAppearsOnATerminal) {
  int master = -1;
  std::vector<std::string> args = reproduce(dir_ / "tty");
  args.insert(args.begin(), UNSTUCK_BIN);
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // The run may be shorter than the line's usual one-second delay on a fast machine.
    ::setenv("UNSTUCK_PROGRESS_AFTER", "0", 1);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  std::string seen;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(master, buffer, sizeof buffer);
    if (n <= 0) break;  // EIO once the child has closed the terminal
    seen.append(buffer, static_cast<std::size_t>(n));
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(master);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << seen;
  EXPECT_NE(seen.find("/24 trials, "), std::string::npos) << seen;
  EXPECT_NE(seen.find(" steps/s, "), std::string::npos) << seen;
  EXPECT_NE(seen.find(" left"), std::string::npos) << seen;
  EXPECT_NE(seen.find('\r'), std::string::npos) << seen;
}

}  // namespace
}  // namespace unstuck
