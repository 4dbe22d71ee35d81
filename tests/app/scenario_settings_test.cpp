// apply_settings (scenario_toml.cpp): "KEY=VALUE" settings, the CLI's --set, applied to a
// scenario. A setting has the effect of the same key in a scenario file, on top of any base
// scenario, and meets the same checks, with messages naming the setting instead of a file line.
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "invalid_message.hpp"
#include "scenario_toml.hpp"
#include "test_scenarios.hpp"
#include "unstuck/error.hpp"
#include "unstuck/forager.hpp"

namespace unstuck {
namespace {

using testing::invalid_message;

Scenario with(const Scenario& base, const std::vector<std::string>& settings) {
  return apply_settings(base, settings);
}

std::string error_of(const Scenario& base, const std::vector<std::string>& settings) {
  return invalid_message([&] { (void)apply_settings(base, settings); });
}

std::size_t neuron_index(const Scenario& s, const std::string& name) {
  for (std::size_t i = 0; i < s.network.neurons.size(); ++i) {
    if (s.network.neurons[i].name == name) return i;
  }
  ADD_FAILURE() << "no neuron " << name;
  return 0;
}

// The message after its location ("file:line:column: " or "--set KEY=VALUE: ").
std::string after_location(const std::string& message, const std::string& location) {
  EXPECT_EQ(message.compare(0, location.size(), location), 0)
      << "'" << message << "' does not start with '" << location << "'";
  return message.substr(std::min(message.size(), location.size()));
}

TEST(ScenarioSettings, NoSettingsGiveTheBase) {
  EXPECT_TRUE(with(paper_scenario(), {}) == paper_scenario());
  EXPECT_TRUE(with(testing::walled_scenario(), {}) == testing::walled_scenario());
}

TEST(ScenarioSettings, EachKindOfKeySetsItsField) {
  const Scenario paper = paper_scenario();
  Scenario expected = paper;
  expected.dt = 0.05;
  expected.body.k_v = 1.25;
  expected.detectors.gate.tau_sigma = 0.5;
  expected.conditions.random_weight = 7.0;
  expected.classify.window_steps = 1234;
  expected.arena.start_region.x0 = 41.5;
  expected.arena.patches[1].size = 2.5;
  expected.arena.barriers[2].a = {81.0, 31.0};
  const std::size_t lsi = neuron_index(paper, "LSI");
  expected.network.neurons[lsi].time_constant = 3.0;
  expected.network.synapses[0].gated = true;
  const Scenario got = with(paper, {"dt=0.05", "math=portable", "body.k_v=1.25",
                                    "detectors.gate.tau_sigma=0.5", "conditions.random_weight=7",
                                    "classify.window_steps=1234", "arena.start_region.x0=41.5",
                                    "arena.patches[1].size=2.5", "arena.barriers[2].from=[81, 31]",
                                    "network.neurons[" + std::to_string(lsi) + "].time_constant=3",
                                    "network.synapses[0].gated=true"});
  EXPECT_TRUE(got == expected) << scenario_to_toml(got);
}

TEST(ScenarioSettings, KeysNotSetKeepTheBaseValuesNotThePapers) {
  Scenario base = testing::walled_scenario();
  base.body.k_theta = 0.75;
  base.detectors.stasis.k1 = 0.2;
  Scenario expected = base;
  expected.body.k_v = 3.0;
  EXPECT_TRUE(with(base, {"body.k_v=3"}) == expected);
}

TEST(ScenarioSettings, ListsAreReplacedWhole) {
  Scenario expected = paper_scenario();
  expected.arena.barriers.clear();
  EXPECT_TRUE(with(paper_scenario(), {"arena.barriers=[]"}) == expected);
  expected = paper_scenario();
  expected.arena.patches = {{{50.0, 50.0}, 2.0}};
  EXPECT_TRUE(with(paper_scenario(), {"arena.patches=[{x = 50, y = 50, size = 2}]"}) == expected);
}

TEST(ScenarioSettings, ValuesAreTomlAndABareWordIsAString) {
  // A string key: a neuron's name, set quoted and bare (the synapses name neurons, so the
  // renamed one must be an unwired one: an extra neuron).
  Scenario base = paper_scenario();
  base.network.neurons.push_back({"EXTRA", 1.0, 0.0, 0.0});
  const std::string key = "network.neurons[" + std::to_string(base.network.neurons.size() - 1) + "].name";
  const Scenario quoted = with(base, {key + "=\"SPARE\""});
  const Scenario bare = with(base, {key + "=SPARE"});
  EXPECT_EQ(quoted.network.neurons.back().name, "SPARE");
  EXPECT_TRUE(quoted == bare);
  EXPECT_EQ(with(paper_scenario(), {"body.k_v=2"}).body.k_v, 2.0);  // an integer is a number
  EXPECT_EQ(with(paper_scenario(), {"body.k_v=1.5e-1"}).body.k_v, 0.15);
  EXPECT_EQ(with(paper_scenario(), {" body.k_v = 0.5 "}).body.k_v, 0.5);  // spaces trimmed
  // A string is not a number, whether quoted or bare.
  EXPECT_NE(error_of(paper_scenario(), {"body.k_v=\"1\""}).find("body.k_v: expected a number"),
            std::string::npos);
  EXPECT_NE(error_of(paper_scenario(), {"body.k_v=fast"}).find("body.k_v: expected a number"),
            std::string::npos);
}

TEST(ScenarioSettings, ALaterSettingOfAKeyWins) {
  EXPECT_EQ(with(paper_scenario(), {"body.k_v=2", "body.k_v=3"}).body.k_v, 3.0);
}

TEST(ScenarioSettings, ErrorsAreTheFileReadersNamingTheSetting) {
  // The same key and value in a file and in a setting: the same message after the location.
  struct Case {
    std::string setting, file;
  };
  for (const Case& c : std::vector<Case>{
           {"body.wingspan=3", "[body]\nwingspan = 3\n"},                      // unknown key
           {"nothing.here=1", "[nothing]\nhere = 1\n"},                        // unknown table
           {"body.k_v=true", "[body]\nk_v = true\n"},                          // wrong type
           {"classify.window_steps=2.5", "[classify]\nwindow_steps = 2.5\n"},  // not an integer
           {"body.k_v=-1", "[body]\nk_v = -1\n"},                              // out of range
           {"detectors.gate.tau_sigma=1", "[detectors.gate]\ntau_sigma = 1\n"},
           {"detectors.stasis.k1=nan", "[detectors.stasis]\nk1 = nan\n"},
           {"dt=5", "dt = 5\n"},  // against the neurons' time constants
           {"math=fast", "math = \"fast\"\n"},
           {"math=libm", "math = \"libm\"\n"},  // retired
       }) {
    const std::string from_setting = error_of(paper_scenario(), {c.setting});
    const std::string from_file =
        invalid_message([&] { (void)scenario_from_toml(c.file, "f.toml"); });
    ASSERT_FALSE(from_file.empty()) << c.file;
    const std::string what = after_location(from_setting, "--set " + c.setting + ": ");
    EXPECT_EQ(what, std::regex_replace(from_file, std::regex("^f\\.toml:[0-9]+:[0-9]+: "), ""))
        << c.setting;
    EXPECT_NE(what, from_file) << "the file's message has no line: " << from_file;
  }
}

TEST(ScenarioSettings, ACheckAcrossKeysNamesTheSettingsGiven) {
  const std::size_t lcs = neuron_index(paper_scenario(), "LCS");
  const std::string set = "network.neurons[" + std::to_string(lcs) + "].time_constant=0.01";
  const std::string message = error_of(paper_scenario(), {"body.k_v=1", set});
  // dt is checked against the time constant: the message is dt's, and names both settings (it
  // cannot say which one the user meant to be the other way).
  EXPECT_EQ(message.rfind("--set body.k_v=1, --set " + set + ": dt: expected", 0), 0) << message;
  // With the key itself set, only that setting is named.
  const std::string own = error_of(paper_scenario(), {"body.k_v=1", "dt=5"});
  EXPECT_EQ(own.rfind("--set dt=5: dt: ", 0), 0) << own;
}

TEST(ScenarioSettings, ABadKeyOrValueIsNamed) {
  struct Case {
    std::string setting, needle;
  };
  for (const Case& c : std::vector<Case>{
           {"body.k_v", "--set body.k_v: expected KEY=VALUE"},
           {"=1", "--set =1: expected KEY=VALUE"},
           {"body.k_v=", "--set body.k_v=: body.k_v: expected a value"},
           {"body..k_v=1", "--set body..k_v=1: body..k_v: expected a dotted scenario key"},
           {"arena.patches[x].size=1", "arena.patches[x].size: expected a dotted scenario key"},
           {"arena.patches[9].size=1", "arena.patches[9]: no such item (the list has 4"},
           {"arena.patches.size=1", "arena.patches: a list: name one of its items"},
           {"body.k_v.x=1", "body.k_v: a value, not a table"},
           {"body[0].k_v=1", "body: not a list"},
           {"detectors.gate={w_max = 1}", "detectors.gate: expected a value, not a table"},
           {"body.k_v=[1,", "body.k_v: expected a TOML value"},
           {"body.k_v=1\ndt=3", "body.k_v: expected a TOML value"},
       }) {
    const std::string message = error_of(paper_scenario(), {c.setting});
    EXPECT_EQ(message.rfind("--set " + c.setting, 0), 0) << message;
    EXPECT_NE(message.find(c.needle), std::string::npos) << c.setting << ": " << message;
  }
}

TEST(ScenarioSettings, TheFlagNamedInMessagesIsTheCallers) {
  const std::string message = invalid_message([] {
    (void)apply_settings(paper_scenario(), std::vector<std::string>{"body.k_v=x"}, "set");
  });
  EXPECT_EQ(message, "set body.k_v=x: body.k_v: expected a number");
}

}  // namespace
}  // namespace unstuck
