// Interrupting `unstuck reproduce` through the real binary: SIGINT/SIGTERM stop it within a
// second with exit status 130 and its journal kept; --resume finishes the run and writes the
// same results.json, run for run, as an uninterrupted run; another experiment's journal is
// refused; the progress line appears on a terminal only.
#include <gtest/gtest.h>
#include <pty.h>

#include <map>
#include <nlohmann/json.hpp>

#include "cli_process.hpp"
#include "condition_names.hpp"
#include "journal.hpp"
#include "results_json.hpp"
#include "robust_scenarios.hpp"
#include "run_lock.hpp"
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

// Every file under `dir` (but the journal and its lock) and its bytes.
std::map<std::string, std::string> files_of(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string name = std::filesystem::relative(e.path(), dir).string();
    if (e.is_regular_file() && name != kJournalName && name != kRunLockName)
      files[name] = read_text(e.path());
  }
  return files;
}

// A new run into a directory that holds a finished run leaves that run's results whole until
// it has its own: interrupted, the old results are as they were (beside the new journal);
// finished, only the new run's files are there.
TEST_F(CliInterrupt, ANewRunKeepsTheFinishedResultsUntilItHasItsOwn) {
  const auto out = dir_ / "out";
  const auto first =
      run_cli({"reproduce", "--scenario", scenario_.string(), "--trials", "2", "--max-steps", "500",
               "--conditions", "random,stasis", "--seed", "5", "--out", out.string()},
              dir_);
  ASSERT_EQ(first.status, 0) << first.err;
  const auto before = files_of(out);
  ASSERT_TRUE(before.count("results.json") && before.count("report.html") &&
              before.count("figures/path-stasis.svg"));

  // The second run: another seed, one condition; stopped after a trial.
  std::vector<std::string> second = reproduce(out);
  second[std::find(second.begin(), second.end(), "random,stasis+cyclic") - second.begin()] =
      "random";
  {
    Child child(second, dir_ / "out1", dir_ / "err1");
    ASSERT_TRUE(wait_for_lines(child, out / kJournalName, 1 + 1)) << child.err();
    child.signal(SIGINT);
    EXPECT_EQ(child.wait(30), 130) << child.err();
    EXPECT_NE(child.err().find("the results of the run before it in " + out.string() +
                               " are as they were"),
              std::string::npos)
        << child.err();
  }
  EXPECT_EQ(files_of(out), before) << "the finished run's files must stay whole";
  EXPECT_TRUE(std::filesystem::exists(out / kJournalName));
  // A fresh run is still refused: the new run is unfinished.
  const auto third = run_cli(second, dir_);
  EXPECT_EQ(third.status, 2);
  EXPECT_NE(third.err.find("holds the journal of an unfinished run"), std::string::npos);

  // Finished: the new run's files only (no path of stasis, which it did not run).
  const auto resumed = run_cli(
      {"reproduce", "--resume", out.string(), "--scenario", scenario_.string(), "--threads", "2"},
      dir_);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  const auto after = files_of(out);
  EXPECT_EQ(after.count("figures/path-stasis.svg"), 0u);
  EXPECT_EQ(after.count("figures/path-random.svg"), 1u);
  EXPECT_EQ(nlohmann::json::parse(after.at("results.json"))["seed"], 11);
  EXPECT_NE(after.at("report.html"), before.at("report.html"));
  EXPECT_FALSE(std::filesystem::exists(out / kJournalName));
  EXPECT_FALSE(std::filesystem::exists(out / kRunLockName));
  // Exactly the files of the same run made into an empty directory.
  second.back() = (dir_ / "clean").string();
  ASSERT_EQ(run_cli(second, dir_).status, 0);
  auto clean = files_of(dir_ / "clean");
  EXPECT_EQ(after.size(), clean.size());
  for (const auto& [name, bytes] : clean) EXPECT_EQ(after.count(name), 1u) << name;
}

// One process at a time per directory: while a run goes on, a --resume of it (or a fresh run
// into it) is refused, naming the process that holds it; no trial is journaled twice.
TEST_F(CliInterrupt, ARunStillGoingCannotBeResumedTwice) {
  const auto out = dir_ / "out";
  // Long enough (200 trials a condition) to outlast the refusals in any build; it is stopped.
  std::vector<std::string> args = reproduce(out);
  args[std::find(args.begin(), args.end(), kTrials) - args.begin()] = "200";
  Child running(args, dir_ / "out1", dir_ / "err1");
  ASSERT_TRUE(wait_for_lines(running, out / kJournalName, 1 + 1)) << running.err();
  const std::string holder = "is in use by process " + std::to_string(running.pid());
  const auto resume =
      run_cli({"reproduce", "--resume", out.string(), "--scenario", scenario_.string()}, dir_);
  EXPECT_EQ(resume.status, 2) << resume.err;
  EXPECT_NE(resume.err.find("--resume: " + out.string() + " " + holder), std::string::npos)
      << resume.err;
  const auto fresh = run_cli(args, dir_);
  EXPECT_EQ(fresh.status, 2) << fresh.err;
  EXPECT_NE(fresh.err.find("--out: " + out.string() + " " + holder), std::string::npos)
      << fresh.err;
  ASSERT_TRUE(running.running()) << "the run ended before the refusals were tested";
  running.signal(SIGINT);
  EXPECT_EQ(running.wait(30), 130) << running.err();
  // Every trial is journaled once; the lock went with its holder, and the run resumes.
  EXPECT_FALSE(std::filesystem::exists(out / kRunLockName));
  const JournalContents j = read_journal(out / kJournalName);
  EXPECT_EQ(j.finished + 1, line_count(out / kJournalName)) << read_text(out / kJournalName);
  Child resumed({"reproduce", "--resume", out.string(), "--scenario", scenario_.string(),
                 "--threads", "2", "--lanes", "1"},
                dir_ / "out2", dir_ / "err2");
  ASSERT_TRUE(wait_for_lines(resumed, out / kJournalName, 1 + j.finished + 1)) << resumed.err();
  resumed.signal(SIGINT);
  EXPECT_EQ(resumed.wait(30), 130) << resumed.err();
  EXPECT_NE(resumed.out().find("resuming: " + std::to_string(j.finished) + " trials"),
            std::string::npos)
      << resumed.out();
}

// The kernel drops a dead holder's lock: a run killed outright leaves a lock file that blocks
// nothing.
TEST_F(CliInterrupt, AKilledRunsLockBlocksNothing) {
  const auto out = dir_ / "out";
  {
    Child child(reproduce(out), dir_ / "out1", dir_ / "err1");
    ASSERT_TRUE(wait_for_lines(child, out / kJournalName, 1 + 1)) << child.err();
    child.signal(SIGKILL);
    EXPECT_EQ(child.wait(30), 128 + SIGKILL);
  }
  EXPECT_TRUE(std::filesystem::exists(out / kRunLockName));
  const auto r = run_cli(
      {"reproduce", "--resume", out.string(), "--scenario", scenario_.string(), "--threads", "2"},
      dir_);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out / kRunLockName));
}

// A journal whose header never reached the disk records no run: it does not block the
// directory. A run that could not write its header (the file size limit stands in for a full
// disk) leaves none behind and says why.
TEST_F(CliInterrupt, AnEmptyJournalIsNoRun) {
  const auto out = dir_ / "out";
  std::vector<std::string> args = {
      "reproduce", "--scenario",   scenario_.string(), "--trials", "2",         "--max-steps",
      "300",       "--conditions", "random",           "--out",    out.string()};
  const auto full = testing::run_cli_with_file_limit(args, 40);
  EXPECT_EQ(full.status, 1) << full.err;
  EXPECT_NE(full.err.find("journal write failed: File too large"), std::string::npos) << full.err;
  EXPECT_FALSE(std::filesystem::exists(out / kJournalName)) << "no empty journal left behind";
  // An empty journal and one cut in its header (as such a failure could leave them).
  for (const std::string& text : {std::string(), std::string("{\"unstuck_journal\":2,\"se")}) {
    write_text(out / kJournalName, text);
    const auto resume = run_cli({"reproduce", "--resume", out.string()}, dir_);
    EXPECT_EQ(resume.status, 2);
    EXPECT_NE(resume.err.find("--resume: the journal " + (out / kJournalName).string() +
                              " records no run"),
              std::string::npos)
        << resume.err;
    const auto fresh = run_cli(args, dir_);
    EXPECT_EQ(fresh.status, 0) << fresh.err;
    EXPECT_TRUE(std::filesystem::exists(out / "results.json"));
  }
}

// A failure during a run (the journal cannot grow: a full disk) says why, that the journal was
// kept, and how to finish the run, which then finishes.
TEST_F(CliInterrupt, AFailureDuringARunKeepsTheJournalAndSaysHowToResume) {
  const auto out = dir_ / "out";
  std::vector<std::string> args = reproduce(out);
  // The header (about 200 bytes) and two or three trial lines (about 150 bytes each) fit.
  const auto failed = testing::run_cli_with_file_limit(args, 600);
  EXPECT_EQ(failed.status, 1) << failed.err;
  EXPECT_NE(failed.err.find("journal write failed: File too large"), std::string::npos)
      << failed.err;
  EXPECT_NE(failed.err.find("the journal " + (out / kJournalName).string() + " was kept ("),
            std::string::npos)
      << failed.err;
  EXPECT_NE(failed.err.find("finish the run with: unstuck reproduce --resume " + out.string() +
                            " --scenario " + scenario_.string()),
            std::string::npos)
      << failed.err;
  const JournalContents j = read_journal(out / kJournalName);
  EXPECT_GE(j.finished, 1u);
  const auto finished = run_cli(
      {"reproduce", "--resume", out.string(), "--scenario", scenario_.string(), "--threads", "2"},
      dir_);
  EXPECT_EQ(finished.status, 0) << finished.err;
  EXPECT_NE(finished.out.find("resuming: " + std::to_string(j.finished) + " trials"),
            std::string::npos)
      << finished.out;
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
