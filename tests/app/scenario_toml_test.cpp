// Scenario TOML: exact write -> read round trips, and strict reading whose errors name the
// file, line, column and key.
#include "scenario_toml.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>

#include "invalid_message.hpp"
#include "test_scenarios.hpp"
#include "unstuck/error.hpp"
#include "unstuck/random.hpp"

namespace unstuck {
namespace {

using unstuck::testing::invalid_message;

std::string read_error(const std::string& text, const std::string& source = "test.toml") {
  try {
    (void)scenario_from_toml(text, source);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

// "source:LINE:COL: " at the start of the message, with the given line.
bool at_line(const std::string& message, const std::string& source, int line) {
  const std::regex pattern("^" + source + ":" + std::to_string(line) + ":[0-9]+: ");
  return std::regex_search(message, pattern);
}

// A scenario unlike the paper's in every section, with awkward numbers.
Scenario unusual_scenario() {
  Scenario s = testing::walled_scenario();
  s.dt = 0.05;
  s.arena.width = 123.456789;
  s.arena.height = 0.1 + 0.2 + 99.0;
  s.arena.barriers.push_back({{10.0 / 3.0, 70.0}, {1e-7 + 20.0, 70.0}});
  s.arena.barriers.push_back({{-0.0, 99.0}, {50.5, 99.0}});
  s.arena.patches = {{{50.0, 80.0}, 1.0}, {{100.0 / 7.0, 20.0}, 0.7}};
  s.arena.start_region = {30.5, 10.25, 90.125, 45.0};
  s.food = {2.75, 0.0123, 0.051};
  s.body = {1.75, 0.9, 12.5, 1.5, 0.13, 2.5e-4};
  for (std::size_t i = 0; i < s.network.neurons.size(); ++i) {
    NeuronDef& n = s.network.neurons[i];
    n.time_constant = 0.05 + 0.01 * static_cast<double>(i);
    n.threshold = -0.1 * static_cast<double>(i);
    n.bias = i % 2 ? 1.0 / 3.0 : -2.0e-3;
  }
  s.network.neurons.push_back({"odd \"name\" \\ here", 1.0, 0.0, 0.0});
  s.network.synapses.push_back({"LM", "odd \"name\" \\ here", -1.0 / 9.0, true});
  s.network.neurons.push_back({"tab\tnew\nline\x01", 1.0, 0.0, 0.0});  // control characters
  s.detectors.stasis = {0.031, 0.047, 0.0125};
  s.detectors.cycle = {0.033, 0.0101, 1.7, 0.9};
  s.detectors.gate = {3.25, 0.4, 1.5};
  s.detectors.recurrence = {48, 7, 12.5, 0.00123, 0.0456, 0.031, 0.0072};
  s.conditions = {0.9, 3.3, 0.07};
  s.classify = {123456789012LL, 3.5, 45.0, 7.25, 987654321, 0.125, 0.3};
  return s;
}

TEST(ScenarioToml, PaperScenarioRoundTripsExactly) {
  const Scenario paper = paper_scenario();
  const std::string text = scenario_to_toml(paper);
  const Scenario back = scenario_from_toml(text, "paper.toml");
  EXPECT_TRUE(back == paper);
  // Writing again gives the same text.
  EXPECT_EQ(scenario_to_toml(back), text);
}

TEST(ScenarioToml, UnusualScenarioRoundTripsExactly) {
  Scenario s = unusual_scenario();
  // The detectors' own dt is not a file key (Scenario::dt overrides it); it reads back as the
  // built-in scenario's.
  s.detectors.dt = paper_scenario().detectors.dt;
  ASSERT_NO_THROW(ForagerModel{s});
  const Scenario back = scenario_from_toml(scenario_to_toml(s), "unusual.toml");
  EXPECT_TRUE(back == s);
  EXPECT_EQ(back.arena.height, 0.1 + 0.2 + 99.0);
  EXPECT_EQ(back.network.neurons.back().name, "tab\tnew\nline\x01");
  EXPECT_EQ(back.network.neurons[back.network.neurons.size() - 2].name, "odd \"name\" \\ here");
  EXPECT_EQ(back.classify.window_steps, 123456789012LL);
  EXPECT_EQ(back.classify.loop_returns, 987654321);
  EXPECT_EQ(back.arena.barriers, s.arena.barriers);
}

TEST(ScenarioToml, FileRoundTrip) {
  const auto dir = testing::scratch_dir("scenario_toml");
  const auto path = dir / "s.toml";
  Scenario s = unusual_scenario();
  s.detectors.dt = paper_scenario().detectors.dt;
  {
    std::ofstream out(path);
    out << scenario_to_toml(s);
  }
  EXPECT_TRUE(load_scenario(path) == s);
  std::filesystem::remove_all(dir);
}

TEST(ScenarioToml, MissingKeysTakeThePaperValues) {
  EXPECT_TRUE(scenario_from_toml("", "empty.toml") == paper_scenario());
  Scenario expected = paper_scenario();
  expected.body.radius = 1.5;
  // A wider arena, given as an integer: accepted for a number.
  const long long width = static_cast<long long>(std::ceil(expected.arena.width)) + 10;
  expected.arena.width = static_cast<double>(width);
  const std::string text =
      "[body]\nradius = 1.5\n[arena]\nwidth = " + std::to_string(width) + "\n";
  EXPECT_TRUE(scenario_from_toml(text, "partial.toml") == expected);
}

TEST(ScenarioToml, UnknownKeyNamesFileLineColumnAndKey) {
  const std::string m = read_error("dt = 0.1\n[body]\nradius = 2.0\nwingspan = 3.0\n");
  EXPECT_TRUE(at_line(m, "test.toml", 4)) << m;
  EXPECT_NE(m.find("body.wingspan"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown key"), std::string::npos) << m;
  EXPECT_NE(m.find("radius"), std::string::npos) << m;  // lists what is expected

  const std::string top = read_error("\n\n[bogus]\nx = 1\n");
  EXPECT_TRUE(at_line(top, "test.toml", 3) || at_line(top, "test.toml", 4)) << top;
  EXPECT_NE(top.find("bogus"), std::string::npos) << top;

  const std::string nested =
      read_error("[[arena.patches]]\nx = 50.0\ny = 50.0\nsize = 1.0\ncolour = \"red\"\n");
  EXPECT_TRUE(at_line(nested, "test.toml", 5)) << nested;
  EXPECT_NE(nested.find("arena.patches[0].colour"), std::string::npos) << nested;
}

TEST(ScenarioToml, WrongTypeNamesFileLineColumnAndKey) {
  std::string m = read_error("[body]\n\nradius = \"big\"\n");
  EXPECT_TRUE(at_line(m, "test.toml", 3)) << m;
  EXPECT_NE(m.find("body.radius"), std::string::npos) << m;
  EXPECT_NE(m.find("expected a number"), std::string::npos) << m;

  m = read_error("[classify]\nwindow_steps = 2.5\n");
  EXPECT_TRUE(at_line(m, "test.toml", 2)) << m;
  EXPECT_NE(m.find("classify.window_steps"), std::string::npos) << m;
  EXPECT_NE(m.find("integer"), std::string::npos) << m;

  m = read_error("[[arena.barriers]]\nfrom = [1.0]\nto = [2.0, 3.0]\n");
  EXPECT_TRUE(at_line(m, "test.toml", 2)) << m;
  EXPECT_NE(m.find("arena.barriers[0].from"), std::string::npos) << m;

  m = read_error("body = 3\n");
  EXPECT_TRUE(at_line(m, "test.toml", 1)) << m;
  EXPECT_NE(m.find("body"), std::string::npos) << m;
  EXPECT_NE(m.find("table"), std::string::npos) << m;

  m = read_error(
      "[[network.neurons]]\nname = \"A\"\n[[network.synapses]]\nfrom = \"A\"\nto = \"A\"\n"
      "weight = 1.0\ngated = 1\n");
  EXPECT_TRUE(at_line(m, "test.toml", 7)) << m;
  EXPECT_NE(m.find("network.synapses[0].gated"), std::string::npos) << m;
}

TEST(ScenarioToml, DecoysAndRegrowthReadWriteAndNameTheirKeys) {
  // Written only where set: a scenario without them keeps its bytes (and its hash).
  const std::string paper = scenario_to_toml(paper_scenario());
  EXPECT_EQ(paper.find("decoy"), std::string::npos);
  EXPECT_EQ(paper.find("regrow_rate"), std::string::npos);
  Scenario s = paper_scenario();
  s.food.regrow_rate = 0.0125;
  s.arena.patches.push_back({{60.0, 45.0}, 2.5, true});
  const std::string text = scenario_to_toml(s);
  EXPECT_NE(text.find("regrow_rate = 0.0125"), std::string::npos) << text;
  EXPECT_NE(text.find("decoy = true"), std::string::npos) << text;
  const Scenario back = scenario_from_toml(text, "task.toml");
  EXPECT_TRUE(back == s);
  EXPECT_TRUE(back.arena.patches.back().decoy);
  EXPECT_FALSE(back.arena.patches.front().decoy);
  EXPECT_EQ(back.food.regrow_rate, 0.0125);
  EXPECT_EQ(scenario_to_toml(back), text);
  // "decoy = false" reads as no decoy.
  EXPECT_FALSE(scenario_from_toml("[[arena.patches]]\nx = 30.0\ny = 22.0\nsize = 1.0\n"
                                  "decoy = false\n",
                                  "t.toml")
                   .arena.patches[0]
                   .decoy);

  std::string m = read_error("[[arena.patches]]\nx = 30.0\ny = 22.0\nsize = 1.0\ndecoy = 1\n");
  EXPECT_TRUE(at_line(m, "test.toml", 5)) << m;
  EXPECT_NE(m.find("arena.patches[0].decoy"), std::string::npos) << m;
  EXPECT_NE(m.find("true or false"), std::string::npos) << m;
  m = read_error("[food]\nregrow_rate = \"fast\"\n");
  EXPECT_TRUE(at_line(m, "test.toml", 2)) << m;
  EXPECT_NE(m.find("food.regrow_rate"), std::string::npos) << m;
  m = read_error("[food]\n\nregrow_rate = -0.5\n");
  EXPECT_TRUE(at_line(m, "test.toml", 3)) << m;
  EXPECT_NE(m.find("food.regrow_rate"), std::string::npos) << m;
  EXPECT_NE(m.find(">= 0"), std::string::npos) << m;
  // Only decoys: no food to find.
  m = read_error("[[arena.patches]]\nx = 30.0\ny = 22.0\nsize = 1.0\ndecoy = true\n");
  EXPECT_NE(m.find("arena.patches"), std::string::npos) << m;
  EXPECT_NE(m.find("not a decoy"), std::string::npos) << m;
}

TEST(ScenarioToml, RetiredMathLibraryIsRefusedByName) {
  // Files written before the step was written once may say math = "portable": still read.
  EXPECT_EQ(scenario_from_toml("math = \"portable\"\n", "m.toml"), paper_scenario());
  EXPECT_EQ(scenario_to_toml(paper_scenario()).find("math"), std::string::npos);
  for (const char* text : {"dt = 0.1\nmath = \"libm\"\n", "dt = 0.1\nmath = \"fast\"\n"}) {
    const std::string m = read_error(text);
    EXPECT_TRUE(at_line(m, "test.toml", 2)) << m;
    EXPECT_NE(m.find("math"), std::string::npos) << m;
    EXPECT_NE(m.find("retired"), std::string::npos) << m;
  }
}

TEST(ScenarioToml, SyntaxErrorNamesFileLineAndColumn) {
  std::string m = read_error("dt = = 0.1\n", "broken.toml");
  EXPECT_TRUE(at_line(m, "broken.toml", 1)) << m;
  EXPECT_NE(m.find("syntax"), std::string::npos) << m;

  m = read_error("[body]\nradius = 2.0\nk_v = \n");
  EXPECT_TRUE(at_line(m, "test.toml", 3)) << m;

  m = read_error("[body]\nradius = 2.0\nradius = 3.0\n");  // duplicate key
  EXPECT_TRUE(at_line(m, "test.toml", 3)) << m;
}

TEST(ScenarioToml, SemanticErrorNamesKeyAndLine) {
  std::string m = read_error("# comment\n[body]\nradius = -1.0\n");
  EXPECT_TRUE(at_line(m, "test.toml", 3)) << m;
  EXPECT_NE(m.find("body.radius"), std::string::npos) << m;
  EXPECT_NE(m.find("-1"), std::string::npos) << m;  // what was given

  m = read_error("[[arena.patches]]\nx = 50.0\ny = 50.0\nsize = -1.0\n");
  EXPECT_TRUE(at_line(m, "test.toml", 4)) << m;
  EXPECT_NE(m.find("arena.patches[0].size"), std::string::npos) << m;

  m = read_error("dt = 0.0\n");
  EXPECT_TRUE(at_line(m, "test.toml", 1)) << m;
  EXPECT_NE(m.find("dt"), std::string::npos) << m;

  // A network without a required neuron names it (every other neuron of the paper's given).
  std::string text;
  for (const NeuronDef& n : paper_scenario().network.neurons) {
    if (n.name != "RMI") text += "[[network.neurons]]\nname = \"" + n.name + "\"\n";
  }
  m = read_error(text);
  EXPECT_NE(m.find("RMI"), std::string::npos) << m;
  EXPECT_EQ(m.rfind("test.toml:", 0), 0u) << m;
}

// A detector constant's error names its key with the section and points at its line.
TEST(ScenarioToml, DetectorErrorNamesTheSectionKeyAndItsLine) {
  std::string m = read_error("[detectors.gate]\ntau_sigma = 1.5\n");
  EXPECT_TRUE(at_line(m, "test.toml", 2)) << m;
  EXPECT_NE(m.find("detectors.gate.tau_sigma"), std::string::npos) << m;
  m = read_error("[detectors.stasis]\n\nk1 = -1.0\n");
  EXPECT_TRUE(at_line(m, "test.toml", 3)) << m;
  EXPECT_NE(m.find("detectors.stasis.k1"), std::string::npos) << m;
  m = read_error("[detectors.cycle]\nwindow = 0.0\n");
  EXPECT_TRUE(at_line(m, "test.toml", 2)) << m;
  EXPECT_NE(m.find("detectors.cycle.window"), std::string::npos) << m;
}

// The recurrence detector's section (docs/spec/recurrence.md): integers where it counts, and
// its errors named with the key and line, the lag checked against the ring's memory.
TEST(ScenarioToml, RecurrenceSectionReadsAndNamesItsKeys) {
  const Scenario s = scenario_from_toml(
      "[detectors.recurrence]\nslots = 32\nstride = 10\nlag = 12.5\ntolerance = 0.002\n"
      "excursion = 0.03\ngrowth = 0.02\ndecay = 0.004\n",
      "test.toml");
  const RecurrenceParams& r = s.detectors.recurrence;
  EXPECT_EQ(r.slots, 32);
  EXPECT_EQ(r.stride, 10);
  EXPECT_EQ(r.lag, 12.5);
  EXPECT_EQ(r.tolerance, 0.002);
  EXPECT_EQ(r.excursion, 0.03);
  EXPECT_EQ(r.growth, 0.02);
  EXPECT_EQ(r.decay, 0.004);
  EXPECT_NE(scenario_to_toml(paper_scenario()).find("[detectors.recurrence]"), std::string::npos);

  std::string m = read_error("[detectors.recurrence]\nslots = 2.5\n");
  EXPECT_TRUE(at_line(m, "test.toml", 2)) << m;
  EXPECT_NE(m.find("detectors.recurrence.slots: expected an integer"), std::string::npos) << m;
  // 32 slots · 10 samples · 0.1 s = 32 s of memory: a lag of 40 s leaves the detector nothing to
  // return to. The file is read (its other conditions can run); the runs that use the detector
  // are refused, naming the lag, the memory and the step.
  const Scenario long_lag = scenario_from_toml(
      "[detectors.recurrence]\nslots = 32\nstride = 10\nlag = 40.0\n", "test.toml");
  m = invalid_message([&] { ForagerModel(long_lag).require_recurrence(); });
  EXPECT_NE(m.find("detectors.recurrence.lag: expected"), std::string::npos) << m;
  EXPECT_NE(m.find("32 s at dt = 0.1 s"), std::string::npos) << m;
  m = read_error("[detectors.recurrence]\n\ntolerance = 0.0\n");
  EXPECT_TRUE(at_line(m, "test.toml", 3)) << m;
  EXPECT_NE(m.find("detectors.recurrence.tolerance"), std::string::npos) << m;
  m = read_error("[detectors.recurrence]\nwindow = 1.0\n");
  EXPECT_TRUE(at_line(m, "test.toml", 2)) << m;
  EXPECT_NE(m.find("detectors.recurrence.window: unknown key"), std::string::npos) << m;
  // The scenario's dt is the detector's: a shorter step shortens the memory.
  const Scenario short_step =
      scenario_from_toml("dt = 0.01\n[detectors.recurrence]\nlag = 20.0\n", "test.toml");
  m = invalid_message([&] { ForagerModel(short_step).require_recurrence(); });
  EXPECT_NE(m.find("detectors.recurrence.lag"), std::string::npos) << m;
}

TEST(ScenarioToml, MissingFileIsNamed) {
  try {
    (void)load_scenario("/nonexistent/dir/none.toml");
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/none.toml"), std::string::npos);
  }
}

TEST(ScenarioToml, FormatDoubleRoundTripsShortest) {
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(100.0), "100.0");
  EXPECT_EQ(format_double(-3.0), "-3.0");
  EXPECT_EQ(format_double(1e300), "1e+300");
  Rng rng(5);
  for (int i = 0; i < 10000; ++i) {
    const double v = std::ldexp(rng.uniform(-1, 1), static_cast<int>(rng.uniform(-300, 300)));
    const std::string text = format_double(v);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), v) << text;
  }
}

}  // namespace
}  // namespace unstuck
