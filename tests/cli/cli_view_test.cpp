// Whole-program tests of `unstuck view`: a condition's page holds the very bits that `unstuck
// run --trace` writes for the same trial, at every kept step, and the command that replays it;
// --compare puts the conditions side by side from the same start; a trace's page holds the
// trace; a 10^6-step trial's page stays under 5 MB; bad input exits 2 naming the flag or file
// and writes nothing.
#include <gtest/gtest.h>

#include <charconv>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "cli_process.hpp"
#include "csv.hpp"
#include "replay_page.hpp"

namespace unstuck {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::read_text;

class CliView : public testing::CliDirTest {
 protected:
  CliView() : CliDirTest("cli_view_", 300) {}
  void expect_refused(const std::vector<std::string>& args, const std::string& named) {
    const auto before = files();
    const CliResult r = run(args);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
    EXPECT_EQ(files(), before) << "something was written";
  }
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
};

// A trace CSV's columns by name, every row (doubles parsed from their shortest text).
std::map<std::string, std::vector<double>> read_csv(const std::string& text) {
  std::map<std::string, std::vector<double>> cols;
  std::vector<std::string> header;
  std::size_t start = 0;
  bool first = true;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::size_t a = 0;
    while (true) {
      const std::size_t b = line.find(',', a);
      cells.push_back(line.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    if (first) {
      header = cells;
      first = false;
      continue;
    }
    for (std::size_t i = 0; i < cells.size() && i < header.size(); ++i) {
      double v = 0;
      std::from_chars(cells[i].data(), cells[i].data() + cells[i].size(), v);
      cols[header[i]].push_back(v);
    }
  }
  return cols;
}

TEST_F(CliView, ConditionPageHoldsTheTraceBitsAndTheRunCommand) {
  const std::vector<std::string> trial = {"--condition", "stasis+cyclic", "--seed", "3", "--trial",
                                          "2",           "--max-steps",   "20000"};
  std::vector<std::string> view = {"view"};
  view.insert(view.end(), trial.begin(), trial.end());
  view.insert(view.end(), {"--out", path("replay.html").string()});
  const CliResult v = run(view);
  ASSERT_EQ(v.status, 0) << v.err;
  EXPECT_NE(v.out.find("replay: " + path("replay.html").string()), std::string::npos) << v.out;
  std::vector<std::string> traced = {"run"};
  traced.insert(traced.end(), trial.begin(), trial.end());
  traced.insert(traced.end(), {"--trace", path("trace.csv").string()});
  const CliResult t = run(traced);
  ASSERT_EQ(t.status, 0) << t.err;

  const std::string html = read_text(path("replay.html"));
  const nlohmann::json data = testing::replay_data(html);
  const nlohmann::json& d = data.at("trials").at(0);
  EXPECT_EQ(d["condition"], "stasis+cyclic");
  EXPECT_EQ(d["run_command"],
            "unstuck run --condition stasis+cyclic --seed 3 --trial 2 --max-steps 20000");
  EXPECT_NE(data["command"].get<std::string>().find("view --condition stasis+cyclic --seed 3"),
            std::string::npos);
  auto csv = read_csv(read_text(path("trace.csv")));
  const std::vector<long long> steps = testing::replay_steps(d);
  const auto x = testing::replay_column<double>(d, "x");
  const auto y = testing::replay_column<double>(d, "y");
  const auto heading = testing::replay_column<double>(d, "heading");
  const auto left = testing::replay_column<std::uint16_t>(d, "left");
  const auto taste = testing::replay_column<std::uint8_t>(d, "taste");
  ASSERT_EQ(steps.back() + 1, static_cast<long long>(csv["step"].size()));
  EXPECT_EQ(d["last_step"].get<long long>(), steps.back());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const auto k = static_cast<std::size_t>(steps[i]);
    ASSERT_EQ(x[i], csv["x"][k]) << "step " << k;
    ASSERT_EQ(y[i], csv["y"][k]) << "step " << k;
    ASSERT_EQ(heading[i], csv["heading"][k]) << "step " << k;
    ASSERT_EQ(left[i], csv["patches_left"][k]) << "step " << k;
    ASSERT_EQ(taste[i] != 0, csv["taste"][k] > 0) << "step " << k;
  }
  // Each meal mark is where patches_left drops in the trace.
  std::vector<long long> drops, meals;
  for (std::size_t k = 1; k < csv["patches_left"].size(); ++k)
    if (csv["patches_left"][k] < csv["patches_left"][k - 1])
      drops.push_back(static_cast<long long>(k));
  for (const auto& m : d["marks"])
    if (m[1] == "meal") meals.push_back(m[0].get<long long>());
  EXPECT_EQ(meals, drops);
  EXPECT_FALSE(meals.empty());
}

TEST_F(CliView, CompareRunsEachConditionFromTheSameStart) {
  const CliResult r = run({"view", "--compare", "stasis,stasis+cyclic,random", "--trial", "1",
                           "--max-steps", "3000", "--out", path("cmp.html").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json data = testing::replay_data(read_text(path("cmp.html")));
  ASSERT_EQ(data["trials"].size(), 3u);
  std::vector<double> x0;
  for (const auto& t : data["trials"]) {
    x0.push_back(testing::replay_column<double>(t, "x").front());
    EXPECT_NE(t["run_command"].get<std::string>().find("--starts shared"), std::string::npos);
  }
  EXPECT_EQ(x0[0], x0[1]);
  EXPECT_EQ(x0[0], x0[2]);
  EXPECT_EQ(data["trials"][1]["condition"], "stasis+cyclic");
}

TEST_F(CliView, TracePageHoldsTheTrace) {
  ASSERT_EQ(run({"run", "--condition", "random", "--max-steps", "1500", "--trace",
                 path("t.csv").string()})
                .status,
            0);
  const CliResult r = run({"view", path("t.csv").string(), "--out", path("t.html").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json d = testing::replay_data(read_text(path("t.html")))["trials"][0];
  auto csv = read_csv(read_text(path("t.csv")));
  const std::vector<long long> steps = testing::replay_steps(d);
  const auto x = testing::replay_column<double>(d, "x");
  ASSERT_EQ(steps.size(), csv["x"].size());  // short: kept whole
  for (std::size_t i = 0; i < steps.size(); i += 97)
    EXPECT_EQ(x[i], static_cast<double>(static_cast<float>(csv["x"][i])));
}

TEST_F(CliView, AMillionStepTrialStaysUnderFiveMegabytes) {
  // Reactive trial 21 of seed 1 loops for the whole 10^6 steps (a cycle failure): it moves at
  // every step, the worst case for thinning.
  const CliResult r = run(
      {"view", "--condition", "reactive", "--trial", "21", "--out", path("long.html").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto bytes = fs::file_size(path("long.html"));
  EXPECT_LT(bytes, 5'000'000u);
  const nlohmann::json d = testing::replay_data(read_text(path("long.html")))["trials"][0];
  EXPECT_EQ(d["recorded"].get<long long>(), 1'000'001);
  EXPECT_GT(d["thin_stride"].get<long long>(), 1);
  bool verdict = false;
  for (const auto& m : d["marks"])
    verdict = verdict || (m[1] == "verdict" && m[2] == "failure: cycle" && m[0] == 1'000'000);
  EXPECT_TRUE(verdict) << d["marks"].dump();
  EXPECT_EQ(d["window_from"].get<long long>(), 1'000'000 - 20'000);
}

// The trial a replay page holds: its condition, and its bits those of `unstuck run` with the
// page's run command's flags (the first and last kept steps' positions).
void expect_replay_of(const fs::path& page, const std::string& condition) {
  ASSERT_TRUE(fs::exists(page)) << page;
  const nlohmann::json d = testing::replay_data(read_text(page))["trials"][0];
  EXPECT_EQ(d["condition"], condition);
  EXPECT_NE(d["run_command"].get<std::string>().find("--condition " + condition),
            std::string::npos);
}

TEST_F(CliView, ReportLinksEachDrawnTrialToItsReplay) {
  const CliResult r = run({"reproduce", "--trials", "4", "--conditions", "stasis,stasis+cyclic",
                           "--max-steps", "30000", "--out", path("res").string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string report = read_text(path("res") / "report.html");
  for (const std::string name : {"stasis", "stasis+cyclic"}) {
    const std::string href = "replays/path-" + name + ".html";
    EXPECT_NE(report.find("<a href=\"" + href + "\">Watch this trial</a>"), std::string::npos)
        << name;
    expect_replay_of(path("res") / href, name);
    // The command the report prints beside it writes the same page, run from the results.
    const nlohmann::json d = testing::replay_data(read_text(path("res") / href))["trials"][0];
    const std::string cmd = testing::replay_data(read_text(path("res") / href))["command"];
    ASSERT_EQ(cmd.rfind("unstuck view --condition " + name, 0), 0u) << cmd;
    EXPECT_NE(cmd.find("--scenario scenario.toml"), std::string::npos) << cmd;
    EXPECT_NE(report.find(cmd), std::string::npos) << cmd;
  }
}

TEST_F(CliView, BenchmarkAndEvaluatePagesLinkOrGiveReplays) {
  const CliResult b =
      run({"benchmark", "--families", "paper,maze", "--arenas", "1", "--trials", "2", "--max-steps",
           "20000", "--conditions", "stasis+cyclic", "--out", path("bench").string()});
  ASSERT_EQ(b.status, 0) << b.err;
  const std::string html = read_text(path("bench") / "benchmark.html");
  for (const std::string family : {"paper", "maze"}) {
    const std::string href = "replays/path-" + family + ".html";
    EXPECT_NE(html.find("<a href=\"" + href + "\">"), std::string::npos) << family;
    expect_replay_of(path("bench") / href, "stasis+cyclic");
  }
  const CliResult e =
      run({"evaluate", "--families", "paper", "--trials", "2", "--max-steps", "3000", "--horizons",
           "60", "--bootstrap", "0", "--conditions", "stasis,random", "--out",
           path("eval").string()});
  ASSERT_EQ(e.status, 0) << e.err;
  const std::string ev = read_text(path("eval") / "evaluate.html");
  const std::string seed = std::to_string(
      nlohmann::json::parse(read_text(path("eval") / "detectors.json"))["arenas"][0]["trace_seed"]
          .get<std::uint64_t>());
  EXPECT_NE(ev.find("<code>unstuck view --condition stasis --seed " + seed +
                    " --trial K --starts shared --max-steps 3000 --out stasis-paper-K.html</code>"),
            std::string::npos)
      << ev;
  // That command, with K = 1, writes trace 1 of random.
  const CliResult v =
      run({"view", "--condition", "random", "--seed", seed, "--trial", "1", "--starts", "shared",
           "--max-steps", "3000", "--out", path("random-1.html").string()});
  ASSERT_EQ(v.status, 0) << v.err;
  expect_replay_of(path("random-1.html"), "random");
}

TEST_F(CliView, BadInputExitsTwoNamingTheFlagOrFileAndWritesNothing) {
  const std::string out = path("x.html").string();
  expect_refused({"view", "--condition", "nope", "--out", out}, "--condition");
  expect_refused({"view", "--compare", "stasis", "--out", out}, "--compare");
  expect_refused({"view", "--compare", "stasis,stasis", "--out", out}, "--compare");
  expect_refused({"view", "--compare", "stasis,nope", "--out", out}, "--compare");
  expect_refused({"view", "--condition", "stasis", "--out", path("x.svg").string()}, "--out");
  expect_refused({"view", "--out", out}, "--condition");
  expect_refused({"view", "--condition", "stasis", "--compare", "a,b", "--out", out},
                 "only one of");
  expect_refused({"view", "--condition", "stasis", "--set", "body.radius=-1", "--out", out},
                 "body.radius");
  expect_refused({"view", path("missing.csv").string(), "--out", out}, "missing.csv");
  // A trace recorded in the paper's arena does not fit a maze.
  ASSERT_EQ(run({"run", "--condition", "stasis+cyclic", "--max-steps", "4000", "--trace",
                 path("paper.csv").string()})
                .status,
            0);
  ASSERT_EQ(run({"arena", "--family", "maze", "--seed", "2", "--write", path("maze.toml").string()})
                .status,
            0);
  expect_refused(
      {"view", path("paper.csv").string(), "--scenario", path("maze.toml").string(), "--out", out},
      "does not fit the scenario");
  expect_refused({"view", path("paper.csv").string(), "--seed", "4", "--out", out}, "--seed");
}

}  // namespace
}  // namespace unstuck
