// Whole-program tests of `--set KEY=VALUE` on reproduce, run and scenario --write: a setting
// changes the results exactly as the same value in a scenario file does, on top of the built-in
// scenario or of --scenario FILE, and DIR/scenario.toml records it; a bad setting exits with
// status 2 naming the setting and its key, and writes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "cli_process.hpp"
#include "scenario_toml.hpp"
#include "unstuck/forager.hpp"

namespace unstuck {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Args = std::vector<std::string>;
using testing::CliResult;
using testing::read_text;
using testing::write_text;

class CliSet : public testing::CliDirTest {
 protected:
  CliSet() : CliDirTest("cli_set_", 120) {}
  CliResult ok(const std::vector<std::string>& args) const {
    CliResult r = run(args);
    EXPECT_EQ(r.status, 0) << r.err;
    return r;
  }

  // Writes `s` as a scenario file (without going through --set) and returns its path.
  std::string scenario_file(const std::string& name, const Scenario& s) const {
    write_text(path(name), scenario_to_toml(s));
    return path(name).string();
  }
};

// The settings the tests make, and the scenario they describe.
const std::vector<std::string> kSettings = {"--set", "body.k_v=1.3", "--set",
                                            "detectors.gate.tau_sigma=0.45"};
Scenario set_by_hand(Scenario s) {
  s.body.k_v = 1.3;
  s.detectors.gate.tau_sigma = 0.45;
  return s;
}

std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST_F(CliSet, ScenarioWriteRecordsTheSettings) {
  ok(Args{"scenario", "--write", path("set.toml").string()} + kSettings);
  EXPECT_TRUE(load_scenario(path("set.toml")) == set_by_hand(paper_scenario()));
  EXPECT_EQ(read_text(path("set.toml")), scenario_to_toml(set_by_hand(paper_scenario())));
}

TEST_F(CliSet, RunWithSettingsIsRunWithTheEquivalentFile) {
  const std::string file = scenario_file("hand.toml", set_by_hand(paper_scenario()));
  const std::vector<std::string> trial = {"run",     "--condition", "stasis+cyclic", "--seed", "3",
                                          "--trial", "2",           "--max-steps",   "20000"};
  const CliResult by_set = ok(trial + kSettings + Args{"--trace", path("set.csv").string()});
  const CliResult by_file =
      ok(trial + Args{"--scenario", file, "--trace", path("file.csv").string()});
  const CliResult plain = ok(trial);
  EXPECT_EQ(by_set.out.substr(0, by_set.out.find("trace ")),
            by_file.out.substr(0, by_file.out.find("trace ")));
  EXPECT_EQ(read_text(path("set.csv")), read_text(path("file.csv")));
  EXPECT_GT(read_text(path("set.csv")).size(), 1000u);
  EXPECT_NE(by_set.out, plain.out) << "the settings changed nothing";
}

TEST_F(CliSet, ReproduceWithSettingsIsReproduceWithTheEquivalentFile) {
  const std::vector<std::string> experiment = {
      "reproduce",           "--trials", "3",         "--seed", "5",
      "--max-steps",         "20000",    "--threads", "2",      "--conditions",
      "stasis,stasis+cyclic"};
  const auto results = [&](const std::string& out) {
    return json::parse(read_text(path(out) / "results.json"));
  };
  const std::string file = scenario_file("hand.toml", set_by_hand(paper_scenario()));
  ok(experiment + kSettings + Args{"--out", path("by_set").string()});
  ok(experiment + Args{"--scenario", file, "--out", path("by_file").string()});
  ok(experiment + Args{"--out", path("plain").string()});
  EXPECT_EQ(results("by_set")["conditions"], results("by_file")["conditions"]);
  EXPECT_EQ(results("by_set")["scenario_hash"], results("by_file")["scenario_hash"]);
  EXPECT_NE(results("by_set")["conditions"], results("plain")["conditions"])
      << "the settings changed nothing";
  // DIR/scenario.toml records the values used.
  EXPECT_EQ(read_text(path("by_set") / "scenario.toml"), read_text(file));
  EXPECT_TRUE(load_scenario(path("by_set") / "scenario.toml") == set_by_hand(paper_scenario()));
}

TEST_F(CliSet, SettingsApplyOnTopOfAScenarioFile) {
  Scenario base = paper_scenario();
  base.body.k_theta = 1.1;
  base.conditions.noise_amplitude = 0.08;
  const std::string base_file = scenario_file("base.toml", base);
  const std::string both_file = scenario_file("both.toml", set_by_hand(base));
  const std::vector<std::string> experiment = {
      "reproduce", "--trials", "2", "--max-steps", "10000", "--conditions", "stasis+noise"};
  ok(experiment + Args{"--scenario", base_file, "--out", path("on_top").string()} + kSettings);
  ok(experiment + Args{"--scenario", both_file, "--out", path("both").string()});
  EXPECT_EQ(read_text(path("on_top") / "scenario.toml"), read_text(both_file));
  EXPECT_EQ(json::parse(read_text(path("on_top") / "results.json"))["conditions"],
            json::parse(read_text(path("both") / "results.json"))["conditions"]);
}

TEST_F(CliSet, BadSettingsExitTwoNamingTheKeyAndWriteNothing) {
  struct Bad {
    std::string setting, key, what;
  };
  const std::vector<Bad> bad = {
      {"body.wingspan=2", "body.wingspan", "unknown key"},
      {"nothing.here=1", "nothing", "unknown key"},
      {"body.k_v=fast", "body.k_v", "expected a number"},
      {"classify.window_steps=2.5", "classify.window_steps", "expected an integer"},
      {"detectors.gate.tau_sigma=1.5", "detectors.gate.tau_sigma", "expected"},
      {"dt=5", "dt", "fastest neuron time constant"},
      {"arena.patches[7].size=1", "arena.patches[7]", "no such item"},
      {"body.k_v", "", "expected KEY=VALUE"},
  };
  for (const Bad& b : bad) {
    const std::string out = path("out").string(), trace = path("trace.csv").string(),
                      figure = path("path.svg").string(), written = path("written.toml").string();
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"reproduce", "--trials", "1", "--max-steps", "100", "--out", out, "--set", b.setting},
             {"run", "--condition", "stasis", "--max-steps", "100", "--trace", trace, "--figure",
              figure, "--set", b.setting},
             {"run", "--condition", "stasis", "--scenario",
              scenario_file("p.toml", paper_scenario()), "--max-steps", "100", "--set", b.setting},
             {"scenario", "--write", written, "--set", b.setting}}) {
      const CliResult r = run(args);
      EXPECT_EQ(r.status, 2) << args[0] << " --set " << b.setting << "\n" << r.err;
      const std::string named =
          "unstuck: --set " + b.setting + ": " + (b.key.empty() ? "" : b.key + ": ");
      EXPECT_EQ(r.err.rfind(named, 0), 0) << args[0] << ": " << r.err;
      EXPECT_NE(r.err.find(b.what), std::string::npos) << args[0] << ": " << r.err;
      for (const std::string& p : {out, trace, figure, written})
        EXPECT_FALSE(fs::exists(p)) << args[0] << " --set " << b.setting << " wrote " << p;
    }
  }
}

TEST_F(CliSet, EachSetTakesOneSettingAndScenarioCheckTakesNone) {
  const CliResult two = run(
      {"scenario", "--write", path("a.toml").string(), "--set", "body.k_v=1", "body.k_theta=2"});
  EXPECT_EQ(two.status, 2);
  EXPECT_NE(two.err.find("body.k_theta=2"), std::string::npos) << two.err;
  EXPECT_FALSE(fs::exists(path("a.toml")));
  const std::string file = scenario_file("p.toml", paper_scenario());
  const CliResult check = run({"scenario", "--check", file, "--set", "body.k_v=1"});
  EXPECT_EQ(check.status, 2);
  EXPECT_NE(check.err.find("--set requires --write"), std::string::npos) << check.err;
}

}  // namespace
}  // namespace unstuck
