// Whole-program tests of the escape strategies' rows and constants (docs/strategies.md):
// [strategies.NAME] in a scenario file and through --set, bad constants exit 2 naming the key
// and writing nothing, and `reproduce` runs the paper's conditions unless others are named.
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
using testing::CliResult;
using testing::read_text;
using testing::write_text;

class CliStrategies : public testing::CliDirTest {
 protected:
  CliStrategies() : CliDirTest("cli_strategies_", 300) {}
};

TEST_F(CliStrategies, SetChangesAStrategyConstantAsTheFileDoes) {
  const CliResult r =
      run({"scenario", "--write", path("s.toml").string(), "--set", "strategies.levy.mu=2.5",
           "--set", "strategies.progress-recovery.radius=7"});
  ASSERT_EQ(r.status, 0) << r.err;
  Scenario expected = paper_scenario();
  expected.strategies.levy.mu = 2.5;
  expected.strategies.progress_recovery.radius = 7;
  EXPECT_TRUE(load_scenario(path("s.toml")) == expected);
  const std::string text = read_text(path("s.toml"));
  EXPECT_NE(text.find("[strategies.levy]"), std::string::npos);
  EXPECT_NE(text.find("mu = 2.5"), std::string::npos);
  // A file saying the same: `scenario --check` takes it.
  write_text(path("hand.toml"),
             "[strategies.levy]\nmu = 2.5\n[strategies.progress-recovery]\n"
             "radius = 7\n");
  const CliResult check = run({"scenario", "--check", path("hand.toml").string()});
  EXPECT_EQ(check.status, 0) << check.err;
}

TEST_F(CliStrategies, BadConstantsExitTwoNamingTheKeyAndWriteNothing) {
  struct Bad {
    std::string setting, key, what;
  };
  const std::vector<Bad> bad = {
      {"strategies.levy.mu=0.5", "strategies.levy.mu", "an exponent in (1, 3]"},
      {"strategies.levy.min_length=500", "strategies.levy.min_length", "below the arena"},
      {"strategies.levy.nu=2", "strategies.levy.nu", "unknown key"},
      {"strategies.spiral.turns=2", "strategies.spiral", "unknown key"},
      {"strategies.progress-recovery.time=0.01", "strategies.progress-recovery.time", ">= dt"},
      {"strategies.progress-recovery.radius=-1", "strategies.progress-recovery.radius", "> 0"},
      {"strategies.reward-timeout.weight=-2", "strategies.reward-timeout.weight", ">= 0"},
      {"strategies.reward-timeout.duration=fast", "strategies.reward-timeout.duration",
       "expected a number"},
      {"strategies.avoid-past.cell=0.5", "strategies.avoid-past.cell", "at most 4096"},
      {"strategies.avoid-past.cell=150", "strategies.avoid-past.cell", "2 to 4096 cells"},
  };
  for (const Bad& b : bad) {
    const std::string out = path("out").string(), written = path("written.toml").string();
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"reproduce", "--trials", "1", "--max-steps", "100", "--conditions", "levy", "--out",
              out, "--set", b.setting},
             {"run", "--condition", "avoid-past", "--max-steps", "100", "--set", b.setting},
             {"scenario", "--write", written, "--set", b.setting}}) {
      const CliResult r = run(args);
      EXPECT_EQ(r.status, 2) << args[0] << " --set " << b.setting << "\n" << r.err;
      EXPECT_EQ(r.err.rfind("unstuck: --set " + b.setting + ": " + b.key + ": ", 0), 0)
          << args[0] << ": " << r.err;
      EXPECT_NE(r.err.find(b.what), std::string::npos) << args[0] << ": " << r.err;
      for (const std::string& p : {out, written})
        EXPECT_FALSE(fs::exists(p)) << args[0] << " --set " << b.setting << " wrote " << p;
    }
  }
  // In a file: its line and the key.
  write_text(path("bad.toml"), "dt = 0.1\n\n[strategies.avoid-past]\ngain = -1\n");
  const CliResult r = run({"scenario", "--check", path("bad.toml").string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.toml:4"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("strategies.avoid-past.gain"), std::string::npos) << r.err;
}

std::vector<std::string> condition_names(const fs::path& results) {
  const json doc = json::parse(read_text(results));
  std::vector<std::string> names;
  for (const json& c : doc["conditions"]) names.push_back(c["name"].get<std::string>());
  return names;
}

TEST_F(CliStrategies, ReproduceRunsThePapersConditionsUnlessOthersAreNamed) {
  const CliResult plain = run({"reproduce", "--trials", "1", "--max-steps", "300", "--out",
                               path("plain").string(), "--lanes", "1", "--threads", "1"});
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_EQ(
      condition_names(path("plain") / "results.json"),
      (std::vector<std::string>{"reactive", "random", "stasis", "stasis+noise", "stasis+cyclic"}));
  const CliResult named =
      run({"reproduce", "--trials", "2", "--max-steps", "300", "--out", path("named").string(),
           "--conditions", "progress+recovery,levy,avoid-past,reward-timeout"});
  ASSERT_EQ(named.status, 0) << named.err;
  EXPECT_EQ(
      condition_names(path("named") / "results.json"),
      (std::vector<std::string>{"progress+recovery", "levy", "avoid-past", "reward-timeout"}));
  EXPECT_NE(read_text(path("named") / "report.html").find("avoid-past (given position)"),
            std::string::npos);
}

}  // namespace
}  // namespace unstuck
