// `unstuck benchmark` through the real binary: every row is exactly the trials of the
// `unstuck reproduce` command it records, on the very file `unstuck arena` writes; the results
// do not depend on threads or lanes; SIGINT stops it with exit 130 and --resume finishes it
// with the same benchmark.json; bad input exits 2 (1 for an arena that fails its own check)
// with nothing written; benchmark.html loads in headless Chromium.
#include <gtest/gtest.h>
#include <pty.h>

#include <nlohmann/json.hpp>
#include <cstdio>
#include <map>
#include <sstream>

#include "chromium_check.hpp"
#include "cli_process.hpp"
#include "unstuck/stats.hpp"

namespace unstuck {
namespace {

using nlohmann::json;
using testing::Child;
using testing::read_text;
using testing::run_cli;
using testing::scratch_dir;

std::vector<std::string> words(const std::string& command) {
  std::istringstream in(command);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// benchmark.json without what differs between two runs of one benchmark.
json comparable(const std::filesystem::path& p) {
  json j = json::parse(read_text(p));
  j.erase("wall_seconds");
  j.erase("command");
  return j;
}

class CliBenchmark : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  // Runs a row's reproduce command (its words after "unstuck"; its arena paths point into the
  // benchmark's output directory `out`) on one thread, and returns its results.json.
  json run_row(std::vector<std::string> args, const std::filesystem::path& out) {
    for (std::string& w : args) {
      if (w.rfind("arenas/", 0) == 0) w = (out / w).string();
    }
    const auto rep_dir = dir_ / "reproduce";
    std::filesystem::remove_all(rep_dir);
    args.insert(args.end(), {"--out", rep_dir.string(), "--threads", "1"});
    const auto rep = run_cli(args, dir_);
    EXPECT_EQ(rep.status, 0) << rep.err;
    if (rep.status != 0) return json::object();
    json res = json::parse(read_text(rep_dir / "results.json"));
    std::filesystem::remove_all(rep_dir);
    return res;
  }
  std::filesystem::path dir_;
};

TEST_F(CliBenchmark, EveryRowIsTheTrialsOfItsReproduceCommand) {
  const auto out = dir_ / "bench";
  const auto r = run_cli({"benchmark", "--families", "paper,maze", "--arenas", "2", "--trials", "3",
                          "--max-steps", "30000", "--conditions", "random,stasis+cyclic", "--seed",
                          "5", "--threads", "2", "--out", out.string()},
                         dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const json b = json::parse(read_text(out / "benchmark.json"));
  EXPECT_FALSE(std::filesystem::exists(out / "journal")) << "a finished benchmark keeps no journal";
  ASSERT_EQ(b["arenas"].size(), 3u) << "one paper arena (its seed is ignored), two mazes";
  ASSERT_EQ(b["rows"].size(), 6u);
  EXPECT_EQ(b["arenas"][0]["family"], "paper");
  EXPECT_NE(b["arenas"][1]["arena_seed"], b["arenas"][2]["arena_seed"]);
  for (const json& a : b["arenas"]) {
    // The arena file is the one `unstuck arena` writes for that family and seed.
    const std::string family = a["family"];
    const auto written = dir_ / ("arena-" + family + ".toml");
    const auto made =
        run_cli({"arena", "--family", family, "--seed",
                 std::to_string(a["arena_seed"].get<std::uint64_t>()), "--write", written.string()},
                dir_);
    ASSERT_EQ(made.status, 0) << made.err;
    EXPECT_EQ(read_text(written), read_text(out / a["scenario"].get<std::string>())) << family;
  }
  // Paired by default: every row's trials start from the shared starts, and its command says so.
  EXPECT_EQ(b["starts"], "shared");
  std::map<std::string, std::vector<std::uint64_t>> start_seeds;  // per arena scenario
  for (const json& row : b["rows"]) {
    // The row's own command, run from the output directory where its scenario path points.
    std::vector<std::string> args = words(row["command"]);
    ASSERT_EQ(args.front(), "unstuck");
    ASSERT_GE(args.size(), 2u);
    EXPECT_EQ(args[args.size() - 2], "--starts");
    EXPECT_EQ(args.back(), "shared");
    args.erase(args.begin());
    std::string scenario;
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] == "--scenario") scenario = args[i + 1];
    }
    const json res = run_row(args, out);
    ASSERT_EQ(res["conditions"].size(), 1u);
    const json& c = res["conditions"][0];
    EXPECT_EQ(c["name"], row["condition"]);
    // Trial k of every condition in an arena starts from the same start seed.
    std::vector<std::uint64_t> seeds;
    for (const json& run : c["runs"]) seeds.push_back(run["start_seed"].get<std::uint64_t>());
    if (start_seeds.count(scenario) == 0)
      start_seeds[scenario] = seeds;
    else
      EXPECT_EQ(start_seeds[scenario], seeds) << scenario;
    std::vector<SurvivalObservation> times;
    double eaten = 0, found_steps = 0;
    int found = 0;
    for (const json& run : c["runs"]) {
      times.push_back({run["steps"].get<double>(), run["found_all"].get<bool>()});
      eaten += run["patches_eaten"].get<double>();
      if (run["found_all"]) {
        ++found;
        found_steps += run["steps"].get<double>();
      }
    }
    const std::string what = row.dump();
    EXPECT_EQ(row["trials"], c["runs"].size()) << what;
    EXPECT_EQ(row["found_all"], found) << what;
    EXPECT_EQ(row["found_all"], c["found_all"]) << what;
    if (found > 0)
      EXPECT_EQ(row["mean_steps"].get<double>(), found_steps / found) << what;
    else
      EXPECT_TRUE(row["mean_steps"].is_null()) << what;
    EXPECT_EQ(row["patches_eaten_mean"].get<double>(), eaten / 3.0) << what;
    const std::optional<double> median = kaplan_meier_median(times);
    if (median)
      EXPECT_EQ(row["median_steps"].get<double>(), *median) << what;
    else
      EXPECT_TRUE(row["median_steps"].is_null()) << what;
  }
  // The summary: one entry per condition, rates within their intervals; the tests are there.
  ASSERT_EQ(b["summary"].size(), 2u);
  for (const json& s : b["summary"]) {
    EXPECT_LE(s["interval"][0].get<double>(), s["found_all_rate"].get<double>());
    EXPECT_GE(s["interval"][1].get<double>(), s["found_all_rate"].get<double>());
  }
  EXPECT_EQ(b["family_summary"].size(), 2u);
  EXPECT_EQ(b["tests"]["friedman"]["blocks"], 3);
  EXPECT_EQ(b["tests"]["wilcoxon"].size(), 1u);

  // The same benchmark on one thread, one lane: the same bits.
  const auto again = dir_ / "again";
  const auto r2 =
      run_cli({"benchmark", "--families", "paper,maze", "--arenas", "2", "--trials", "3",
               "--max-steps", "30000", "--conditions", "random,stasis+cyclic", "--seed", "5",
               "--threads", "1", "--lanes", "1", "--out", again.string()},
              dir_);
  ASSERT_EQ(r2.status, 0) << r2.err;
  EXPECT_EQ(comparable(out / "benchmark.json"), comparable(again / "benchmark.json"));
}

TEST_F(CliBenchmark, FailuresGivesTheCauseOfEveryFailedTrialFromItsTrace) {
  auto failures_run = [&](const char* threads, const std::filesystem::path& out) {
    return run_cli({"benchmark", "--families", "maze", "--arenas", "1", "--trials", "4",
                    "--max-steps", "30000", "--conditions",
                    "reactive,progress+recovery,stasis+cyclic", "--seed", "2", "--threads",
                    threads, "--failures", "--out", out.string()},
                   dir_);
  };
  const auto out = dir_ / "bench";
  const auto r = failures_run("2", out);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("Why trials failed"), std::string::npos) << r.out;
  const json b = json::parse(read_text(out / "benchmark.json"));
  const json f = json::parse(read_text(out / "failures.json"));
  EXPECT_EQ(f["unstuck_benchmark_failures"], 1);
  EXPECT_EQ(f["window_steps"], 20000);
  ASSERT_EQ(f["conditions"].size(), 3u);
  for (std::size_t c = 0; c < 3; ++c) {
    const json& row = b["rows"][c];
    const json& cause = f["conditions"][c];
    EXPECT_EQ(cause["condition"], row["condition"]);
    const int failed = row["trials"].get<int>() - row["found_all"].get<int>() -
                       row["numerical"].get<int>();
    EXPECT_EQ(cause["failed"], failed) << cause.dump();
    EXPECT_EQ(cause["pinned"].get<int>() + cause["sliding"].get<int>() +
                  cause["orbiting"].get<int>() + cause["roaming"].get<int>(),
              failed)
        << cause.dump();
    EXPECT_LE(cause["ended_touching"].get<int>(), failed);
  }
  // The reactive agent in a maze fails, and with no strategy runs no rung.
  EXPECT_GT(f["conditions"][0]["failed"].get<int>(), 0);
  EXPECT_EQ(f["conditions"][0]["rungs_per_failed_trial"]["spin"], 0.0);
  // progress+recovery's rungs over its failed trials are at most those over all its trials.
  const json& pr = f["conditions"][1];
  const json& all = b["recoveries"][0];
  EXPECT_EQ(all["condition"], "progress+recovery");
  EXPECT_LE(pr["rungs_per_failed_trial"]["spin"].get<double>() * pr["failed"].get<double>(),
            all["spin"].get<double>());
  // The re-runs share the threads; one thread gives the same file.
  const auto one = dir_ / "bench-one-thread";
  const auto r1 = failures_run("1", one);
  ASSERT_EQ(r1.status, 0) << r1.err;
  EXPECT_EQ(read_text(one / "failures.json"), read_text(out / "failures.json"));
  // Without the flag there is no failures.json, and a run into the directory removes it.
  const auto plain = run_cli({"benchmark", "--families", "maze", "--arenas", "1", "--trials", "1",
                              "--max-steps", "3000", "--conditions", "reactive", "--out",
                              out.string()},
                             dir_);
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_FALSE(std::filesystem::exists(out / "failures.json"));
}

TEST_F(CliBenchmark, SigintStopsItAndResumeFinishesTheSameBenchmark) {
  // stasis with a setting of its own (a settings file) runs as an experiment of its own in
  // each arena, beside random's, both journaled in the arena's journal.
  const std::filesystem::path settings = dir_ / "tuned.json";
  const std::string tuned =
      R"({"unstuck_settings": 1, "conditions": {"stasis": {"detectors.gate.w_max": 6}}})";
  testing::write_text(settings, tuned);
  auto args = [&settings](const std::filesystem::path& out) {
    return std::vector<std::string>{
        "benchmark",     "--families", "maze",        "--arenas",  "2",
        "--trials",      "8",          "--max-steps", "1000000",   "--conditions",
        "random,stasis", "--seed",     "3",           "--threads", "2",
        "--lanes",       "1",          "--settings",  settings.string(),
        "--out",         out.string()};
  };
  const auto full = dir_ / "full", cut = dir_ / "cut";
  const auto whole = run_cli(args(full), dir_);
  ASSERT_EQ(whole.status, 0) << whole.err;

  auto journaled = [&] {
    std::size_t lines = 0;
    for (const char* name : {"arena-0.jsonl", "arena-1.jsonl"}) {
      const std::string text = read_text(cut / "journal" / name);
      lines += static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
    }
    return lines >= 2 ? lines - 2 : 0;  // less the two headers
  };
  {
    Child child(args(cut), dir_ / "out1", dir_ / "err1");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (journaled() < 3 && child.running() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(child.running()) << "the benchmark ended before 3 trials were journaled";
    child.signal(SIGINT);
    EXPECT_EQ(child.wait(30), 130) << child.err();
    EXPECT_NE(child.err().find("interrupted by SIGINT"), std::string::npos) << child.err();
    EXPECT_NE(child.err().find("unstuck benchmark --resume " + cut.string()), std::string::npos)
        << child.err();
    EXPECT_FALSE(std::filesystem::exists(cut / "benchmark.json"));
    EXPECT_FALSE(std::filesystem::exists(cut / "benchmark.html"));
    EXPECT_TRUE(std::filesystem::exists(cut / "journal" / "benchmark.json"));
  }
  const std::size_t before = journaled();
  EXPECT_GE(before, 3u);
  EXPECT_LT(before, 32u);

  // A fresh run into the directory is refused; so is a resume of another benchmark.
  const auto fresh = run_cli(args(cut), dir_);
  EXPECT_EQ(fresh.status, 2);
  EXPECT_NE(fresh.err.find("--out: "), std::string::npos) << fresh.err;
  const auto other = run_cli({"benchmark", "--resume", cut.string(), "--seed", "4"}, dir_);
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.err.find("--seed: the journal"), std::string::npos) << other.err;

  // The settings file changed since: refused, naming it.
  testing::write_text(settings, R"({"unstuck_settings": 1, "conditions": {}})");
  const auto changed = run_cli({"benchmark", "--resume", cut.string()}, dir_);
  EXPECT_EQ(changed.status, 2);
  EXPECT_NE(changed.err.find("--settings: " + settings.string() +
                             " gives the conditions other settings than the journal"),
            std::string::npos)
      << changed.err;
  testing::write_text(settings, tuned);

  const auto resumed = run_cli({"benchmark", "--resume", cut.string(), "--threads", "2"}, dir_);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("resuming: " + std::to_string(before) + " trials"), std::string::npos)
      << resumed.out;
  EXPECT_FALSE(std::filesystem::exists(cut / "journal"));
  EXPECT_EQ(comparable(full / "benchmark.json"), comparable(cut / "benchmark.json"));
  EXPECT_EQ(json::parse(read_text(cut / "benchmark.json"))["condition_settings"]["stasis"],
            json::parse(R"(["detectors.gate.w_max=6"])"));
  const auto done = run_cli({"benchmark", "--resume", cut.string()}, dir_);
  EXPECT_EQ(done.status, 2);
  EXPECT_NE(done.err.find("is complete"), std::string::npos) << done.err;
}

TEST_F(CliBenchmark, ProgressLineOnATerminalOnly) {
  std::vector<std::string> args = {UNSTUCK_BIN,    "benchmark",
                                   "--families",   "maze",
                                   "--arenas",     "2",
                                   "--trials",     "3",
                                   "--max-steps",  "30000",
                                   "--conditions", "random,stasis+cyclic",
                                   "--out",        (dir_ / "tty").string()};
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::setenv("UNSTUCK_PROGRESS_AFTER", "0", 1);  // the run may take less than a second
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
  EXPECT_NE(seen.find("/12 trials, "), std::string::npos) << seen;
  EXPECT_NE(seen.find('\r'), std::string::npos) << seen;
  // Standard error a file: no progress line.
  std::vector<std::string> file_args(args.begin() + 1, args.end());
  file_args.back() = (dir_ / "file").string();
  const auto r = run_cli(file_args, dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
}

TEST_F(CliBenchmark, AFailureWritingTheOutputsKeepsTheJournalForResume) {
  const auto out = dir_ / "bench";
  std::filesystem::create_directories(out);
  // A directory where a figure goes: found only when it is written (the paths named by --out
  // itself are checked before the trials: tests/cli/cli_hostile_test.cpp).
  std::filesystem::create_directories(out / "figures" / "found-all.svg" / "x");
  const std::vector<std::string> args = {"benchmark",
                                         "--families",
                                         "maze",
                                         "--arenas",
                                         "2",
                                         "--trials",
                                         "3",
                                         "--max-steps",
                                         "30000",
                                         "--conditions",
                                         "random,stasis+cyclic",
                                         "--out",
                                         out.string()};
  const auto failed = run_cli(args, dir_);
  EXPECT_EQ(failed.status, 1) << failed.err;
  EXPECT_NE(failed.err.find("12 of 12 trials done"), std::string::npos) << failed.err;
  EXPECT_NE(failed.err.find("unstuck benchmark --resume " + out.string()), std::string::npos)
      << failed.err;
  EXPECT_FALSE(std::filesystem::exists(out / "benchmark.json"));
  std::filesystem::remove_all(out / "figures" / "found-all.svg");
  const auto resumed = run_cli({"benchmark", "--resume", out.string()}, dir_);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("resuming: 12 trials"), std::string::npos) << resumed.out;
  EXPECT_TRUE(std::filesystem::exists(out / "benchmark.json"));
  EXPECT_FALSE(std::filesystem::exists(out / "journal"));
}

TEST_F(CliBenchmark, BadInputExitsTwoNamingTheFlagAndWritesNothing) {
  const auto out = dir_ / "never";
  struct Case {
    std::vector<std::string> args;
    std::string flag;
  };
  const std::vector<Case> cases = {
      {{"--families", "maze,swamp"}, "--families: unknown arena family 'swamp'"},
      {{"--families", "maze,maze"}, "--families: expected each family once"},
      {{"--families", "maze,"}, "--families: expected a comma-separated list"},
      {{"--families", "maze", "--arenas", "0"}, "--arenas"},
      {{"--families", "maze", "--trials", "0"}, "--trials"},
      {{"--families", "maze", "--conditions", "random,dither"},
       "--conditions: unknown condition 'dither'"},
      {{"--families", "maze", "--set", "body.no_such_key=1"}, "--set body.no_such_key=1"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"benchmark", "--out", out.string()};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = run_cli(args, dir_);
    EXPECT_EQ(r.status, 2) << c.flag << ": " << r.err;
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.flag;
  }
  const auto resume = run_cli({"benchmark", "--resume", out.string()}, dir_);
  EXPECT_EQ(resume.status, 2) << resume.err;
  EXPECT_NE(resume.err.find("--resume: no benchmark journal"), std::string::npos) << resume.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // A body three times the paper's does not pass the rooms' doorways: the generated arena fails
  // its own check, which --set caused: bad input (exit 2) naming the settings, family and seed;
  // nothing written.
  const auto r = run_cli({"benchmark", "--families", "rooms", "--arenas", "3", "--trials", "1",
                          "--set", "body.radius=6", "--out", out.string()},
                         dir_);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--set 'body.radius=6': the rooms family cannot draw arena "),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// A tuned-settings file (--settings) and --set CONDITION:KEY=VALUE: each condition's rows run
// with its own settings on top of the arena's file, their commands say so (and are exactly those
// trials), benchmark.json records them per row and per condition, and a condition without
// settings gives the rows it gives without the file.
TEST_F(CliBenchmark, ConditionsOwnSettingsRunInTheirRowsAndCommands) {
  testing::write_text(dir_ / "tuned.json", R"({
  "unstuck_settings": 1,
  "conditions": {
    "stasis+cyclic": {"detectors.gate.w_max": 4.5, "detectors.gate.tau_sigma": 0.3},
    "reward-timeout": {"strategies.reward-timeout.time": 12}
  },
  "provenance": {"budget": 3, "anything": ["is", "kept", "out"]}
})");
  const std::vector<std::string> common = {
      "benchmark", "--families", "paper,clutter", "--arenas", "1", "--trials", "3",
      "--max-steps", "30000", "--conditions", "random,stasis+cyclic,reward-timeout", "--seed", "3",
      "--threads", "2"};
  auto with = [&](std::vector<std::string> extra, const std::filesystem::path& out) {
    std::vector<std::string> args = common;
    args.insert(args.end(), extra.begin(), extra.end());
    args.insert(args.end(), {"--out", out.string()});
    return run_cli(args, dir_);
  };
  const auto out = dir_ / "tuned";
  // The file's reward-timeout setting is overridden by a later --set of the same key.
  const auto r = with({"--settings", (dir_ / "tuned.json").string(), "--set",
                       "reward-timeout:strategies.reward-timeout.time=14"},
                      out);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto plain_out = dir_ / "plain";
  ASSERT_EQ(with({}, plain_out).status, 0);
  const json b = json::parse(read_text(out / "benchmark.json"));
  const json plain = json::parse(read_text(plain_out / "benchmark.json"));
  EXPECT_EQ(b["condition_settings"],
            json::parse(R"({"stasis+cyclic": ["detectors.gate.w_max=4.5",
                                              "detectors.gate.tau_sigma=0.3"],
                           "reward-timeout": ["strategies.reward-timeout.time=12",
                                              "strategies.reward-timeout.time=14"]})"));
  EXPECT_EQ(plain["condition_settings"], json::object());
  ASSERT_EQ(b["rows"].size(), 6u);
  bool differs = false;
  for (std::size_t i = 0; i < b["rows"].size(); ++i) {
    const json& row = b["rows"][i];
    const std::string condition = row["condition"];
    const std::string command = row["command"];
    if (condition == "random") {
      EXPECT_EQ(row["settings"], json::array());
      EXPECT_EQ(command.find("--set"), std::string::npos) << command;
      // Untouched by the others' settings.
      EXPECT_EQ(row, plain["rows"][i]);
      continue;
    }
    EXPECT_EQ(row["settings"], b["condition_settings"][condition]);
    for (const json& setting : row["settings"])
      EXPECT_NE(command.find(" --set " + setting.get<std::string>()), std::string::npos)
          << command;
    differs = differs || row["found_all"] != plain["rows"][i]["found_all"] ||
              row["mean_steps"] != plain["rows"][i]["mean_steps"];
    // The row's command gives exactly its trials.
    std::vector<std::string> args = words(command);
    args.erase(args.begin());
    const json res = run_row(args, out);
    ASSERT_EQ(res["conditions"].size(), 1u) << command;
    const json& c = res["conditions"][0];
    int found = 0;
    for (const json& run : c["runs"]) found += run["found_all"].get<bool>() ? 1 : 0;
    EXPECT_EQ(row["found_all"], found) << command;
  }
  EXPECT_TRUE(differs) << "the settings change some tuned row (else this test is void)";
  // The page lists them.
  const std::string html = read_text(out / "benchmark.html");
  EXPECT_NE(html.find("Conditions' own settings"), std::string::npos);
  EXPECT_NE(html.find("detectors.gate.tau_sigma=0.3"), std::string::npos);
}

// A bad settings file or CONDITION:KEY=VALUE exits 2 naming the file and the key (or the flag),
// before anything is written.
TEST_F(CliBenchmark, BadSettingsFilesExitTwoNamingTheFileAndKey) {
  const auto out = dir_ / "never";
  struct Case {
    std::string text;  // the file's text
    std::vector<std::string> flags;
    std::string says;
  };
  const std::string head = R"({"unstuck_settings": 1, "conditions": )";
  const std::vector<Case> cases = {
      {"{\"unstuck_settings\": 1,\n \"conditions\": {\n ,}}", {},
       "SETTINGS: malformed JSON"},
      {"[1, 2]", {}, "SETTINGS: expected a JSON object"},
      {R"({"conditions": {}})", {}, "SETTINGS: unstuck_settings: expected 1"},
      {R"({"unstuck_settings": 2, "conditions": {}})", {}, "unstuck_settings: expected 1"},
      {R"({"unstuck_settings": 1})", {}, "SETTINGS: conditions: expected an object"},
      {R"({"unstuck_settings": 1, "conditions": {}, "budget": 3})", {},
       "SETTINGS: unknown key 'budget'"},
      {head + R"({"dither": {"body.k_v": 1}}})", {},
       "SETTINGS: conditions.dither: unknown condition 'dither'"},
      {head + R"({"random": [1]}})", {}, "SETTINGS: conditions.random: expected an object"},
      {head + R"({"random": {"conditions.random_weight": [1, 2]}}})", {},
       "SETTINGS: conditions.random.conditions.random_weight: expected a number"},
      {head + R"({"random": {"conditions.random_weight": 3}, "stasis": 1}})", {},
       "SETTINGS: conditions.stasis: expected an object"},
      {head + R"({"random": {"conditions.no_such_key": 1}}})", {},
       "SETTINGS: conditions.random: conditions.no_such_key=1"},
      {head + R"({"random": {"conditions.random_weight": -1}}})", {},
       "SETTINGS: conditions.random: conditions.random_weight=-1"},
      {head + "{}}", {"--set", "dither:body.k_v=1"},
       "--set dither:body.k_v=1: unknown condition 'dither'"},
      {head + "{}}", {"--set", "levy:strategies.levy.mu=2"},
       "--set levy:strategies.levy.mu=2: the condition 'levy' is not run"},
      {head + "{}}", {"--set", "random:conditions.random_weight=x y"},
       "--set random:"},
  };
  for (const Case& c : cases) {
    testing::write_text(dir_ / "s.json", c.text);
    std::vector<std::string> args = {"benchmark", "--families", "clutter", "--arenas", "1",
                                     "--trials", "1", "--conditions", "random,stasis",
                                     "--settings", (dir_ / "s.json").string(), "--out",
                                     out.string()};
    args.insert(args.end(), c.flags.begin(), c.flags.end());
    const auto r = run_cli(args, dir_);
    std::string says = c.says;
    if (says.rfind("SETTINGS", 0) == 0)
      says.replace(0, 8, "--settings " + (dir_ / "s.json").string());
    EXPECT_EQ(r.status, 2) << says << ": " << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.says;
  }
  const auto missing = run_cli({"benchmark", "--families", "clutter", "--arenas", "1", "--settings",
                                "no-such.json", "--out", out.string()},
                               dir_);
  EXPECT_EQ(missing.status, 2) << missing.err;
  EXPECT_NE(missing.err.find("no-such.json"), std::string::npos) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(CliBenchmark, TheHtmlLoadsInChromiumWithEveryFigure) {
  const auto out = dir_ / "bench";
  const auto r = run_cli({"benchmark", "--families", "box-canyon,clutter", "--arenas", "2",
                          "--trials", "2", "--max-steps", "20000", "--conditions",
                          "random,stasis+cyclic,progress+recovery", "--threads", "2", "--out",
                          out.string()},
                         dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = read_text(out / "benchmark.html");
  // The speed table: a row per pair with benchmark.json's ratio, interval and log-rank test.
  const json b = json::parse(read_text(out / "benchmark.json"));
  ASSERT_EQ(b["tests"]["speed"].size(), 3u);
  const std::size_t speed_at = html.find("<h3 id=\"speed\">");
  ASSERT_NE(speed_at, std::string::npos);
  for (const json& p : b["tests"]["speed"]) {
    char cells[256];
    std::snprintf(cells, sizeof cells, "<td>%d</td>", p["arenas"].get<int>());
    std::string row = std::string("<td class=\"name\">") + p["a"].get<std::string>() +
                      "</td><td class=\"name\">" +
                      p["b"].get<std::string>() +
                      "</td>" + cells;
    if (!p["median_ratio"].is_null()) {
      std::snprintf(cells, sizeof cells, "<td>%.3f</td><td>%.3f &ndash; %.3f</td>",
                    p["median_ratio"].get<double>(), p["interval"][0].get<double>(),
                    p["interval"][1].get<double>());
      row += cells;
    } else {
      row += "<td>&ndash;</td><td>&ndash;</td>";
    }
    std::snprintf(cells, sizeof cells, "<td>%.2f</td><td>%.3g</td><td>%.3g</td>",
                  p["log_rank"]["z"].get<double>(), p["log_rank"]["p"].get<double>(),
                  p["log_rank"]["p_holm"].get<double>());
    row += cells;
    EXPECT_NE(html.find(row, speed_at), std::string::npos) << row;
  }
  // The rungs table: progress+recovery's counts over every arena, as benchmark.json's.
  ASSERT_EQ(b["recoveries"].size(), 1u);
  const json& rec = b["recoveries"][0];
  const std::size_t rungs_at = html.find("<h3 id=\"rungs\">");
  ASSERT_NE(rungs_at, std::string::npos);
  std::string rung_row = "<td class=\"name\">progress+recovery</td><td>" +
                         std::to_string(rec["trials"].get<int>()) + "</td>";
  for (const char* k : {"clear", "spin", "wait", "back_up", "failed", "gave_up"}) {
    char cell[96];
    std::snprintf(cell, sizeof cell, "<td>%lld (%.2f)</td>", rec[k].get<long long>(),
                  rec["per_trial"][k].get<double>());
    rung_row += cell;
  }
  EXPECT_NE(html.find(rung_row, rungs_at), std::string::npos) << rung_row;
  EXPECT_GT(rec["spin"].get<long long>(), 0) << "rungs fired (else the row is all zeros)";
  for (const char* id : {"found-all", "survival-box-canyon", "survival-clutter", "path-box-canyon",
                         "path-clutter"}) {
    EXPECT_NE(html.find(std::string("<figure id=\"") + id + "\""), std::string::npos) << id;
    EXPECT_TRUE(std::filesystem::exists(out / "figures" / (std::string(id) + ".svg"))) << id;
  }
  EXPECT_NE(html.find("Friedman test over 4 arenas"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  const std::string binary = testing::chromium_binary();
  if (binary.empty()) {
    if (std::getenv("UNSTUCK_REQUIRE_CHROMIUM"))
      FAIL() << "UNSTUCK_REQUIRE_CHROMIUM is set but no chromium is installed";
    GTEST_SKIP() << "chromium is not installed (scripts/test.sh installs it)";
  }
  std::string checked = html;
  checked.insert(checked.find("<head>") + 6, testing::kChecker);
  testing::write_text(dir_ / "checked.html", checked);
  const testing::Check ok =
      testing::check_page(testing::Chromium{binary}, dir_ / "checked.html", dir_ / "profile");
  EXPECT_EQ(ok.images, 5);
  EXPECT_EQ(ok.broken, 0);
  EXPECT_EQ(ok.errors, 0);
}

}  // namespace
}  // namespace unstuck
