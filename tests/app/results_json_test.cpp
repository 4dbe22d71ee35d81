// results.json from a hand-built experiment result: the pinned keys, nulls where a statistic
// does not exist, exact 64-bit seeds, and the scenario hash.
#include "results_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "condition_names.hpp"

namespace unstuck {
namespace {

ExperimentResult hand_built() {
  ExperimentResult r;
  r.config.trials = 3;
  r.config.seed = std::numeric_limits<std::uint64_t>::max();  // beyond 2^53: must stay exact
  r.config.max_steps = 1000;
  r.config.conditions = {testing::condition("reactive"), testing::condition("random"),
                         testing::condition("stasis+cyclic")};
  ConditionResult reactive, random, cyclic;
  reactive.condition = testing::condition("reactive");
  reactive.runs = {{11, false, 1000, 1, Failure::stasis, -1},
                   {12, false, 1000, 0, Failure::other, -1},
                   {13, false, 400, 0, Failure::numerical, 400}};
  random.condition = testing::condition("random");
  random.runs = {{0xFFFFFFFFFFFFFFF1ull, true, 300, 2, Failure::none, -1},
                 {22, false, 1000, 1, Failure::cycle, -1},
                 {23, false, 1000, 1, Failure::cycle, -1}};
  cyclic.condition = testing::condition("stasis+cyclic");
  cyclic.runs = {{31, true, 100, 2, Failure::none, -1},
                 {32, true, 200, 2, Failure::none, -1},
                 {33, true, 600, 2, Failure::none, -1}};
  r.conditions = {reactive, random, cyclic};
  summarize_experiment(r);
  r.wall_seconds = 0.5;
  return r;
}

TEST(ResultsJson, PinnedKeysAndValues) {
  const ExperimentResult r = hand_built();
  // Through text and back, as a reader of the file sees it.
  const auto doc = nlohmann::json::parse(results_to_json(r, "unstuck reproduce", 42).dump(2));
  EXPECT_EQ(doc["seed"].get<std::uint64_t>(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(doc["trials"], 3);
  EXPECT_EQ(doc["max_steps"], 1000);
  EXPECT_EQ(doc["total_steps"], 2400 + 2300 + 900);
  EXPECT_EQ(doc["wall_seconds"], 0.5);
  ASSERT_EQ(doc["conditions"].size(), 3u);

  const auto& reactive = doc["conditions"][0];
  EXPECT_EQ(reactive["name"], "reactive");
  EXPECT_EQ(reactive["trials"], 3);
  EXPECT_EQ(reactive["found_all"], 0);
  EXPECT_TRUE(reactive["mean_steps"].is_null());
  EXPECT_TRUE(reactive["sd_steps"].is_null());
  ASSERT_EQ(reactive["runs"].size(), 3u);
  EXPECT_EQ(reactive["runs"][0]["failure"], "stasis");
  EXPECT_EQ(reactive["runs"][1]["failure"], "other");
  EXPECT_EQ(reactive["runs"][2]["failure"], "numerical");
  EXPECT_EQ(reactive["runs"][2]["steps"], 400);

  const auto& random = doc["conditions"][1];
  EXPECT_EQ(random["name"], "random");
  EXPECT_EQ(random["found_all"], 1);
  EXPECT_EQ(random["mean_steps"], 300.0);
  EXPECT_TRUE(random["sd_steps"].is_null());  // one success: no standard deviation
  const auto& run0 = random["runs"][0];
  EXPECT_EQ(run0["trial"], 0);
  EXPECT_EQ(run0["seed"].get<std::uint64_t>(), 0xFFFFFFFFFFFFFFF1ull);
  EXPECT_EQ(run0["found_all"], true);
  EXPECT_EQ(run0["steps"], 300);
  EXPECT_EQ(run0["patches_eaten"], 2);
  EXPECT_TRUE(run0["failure"].is_null());
  EXPECT_EQ(random["runs"][2]["trial"], 2);
  EXPECT_EQ(random["runs"][2]["failure"], "cycle");
  // Independent starts, the default: a run's start seed is its own trial seed.
  EXPECT_EQ(doc["starts"], "independent");
  for (std::size_t ci = 0; ci < r.conditions.size(); ++ci) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(doc["conditions"][ci]["runs"][i]["start_seed"].get<std::uint64_t>(),
                trial_seed(r.config.seed, r.conditions[ci].condition, i));
    }
  }

  const auto& cyclic = doc["conditions"][2];
  EXPECT_EQ(cyclic["name"], "stasis+cyclic");
  EXPECT_EQ(cyclic["found_all"], 3);
  EXPECT_EQ(cyclic["mean_steps"], 300.0);
  EXPECT_NEAR(cyclic["sd_steps"].get<double>(), std::sqrt(70000.0), 1e-9);

  // Pairs in condition order; a test needs two successes on each side.
  ASSERT_EQ(doc["comparisons"].size(), 3u);
  for (const auto& c : doc["comparisons"]) {
    for (const char* key : {"a", "b", "t", "df", "p"}) ASSERT_TRUE(c.contains(key)) << key;
    EXPECT_TRUE(c["t"].is_null());  // reactive has none, random only one
    EXPECT_TRUE(c["df"].is_null());
    EXPECT_TRUE(c["p"].is_null());
  }
  EXPECT_EQ(doc["comparisons"][0]["a"], "reactive");
  EXPECT_EQ(doc["comparisons"][0]["b"], "random");
  EXPECT_EQ(doc["comparisons"][2]["a"], "random");
  EXPECT_EQ(doc["comparisons"][2]["b"], "stasis+cyclic");
}

TEST(ResultsJson, ComparisonCarriesTheWelchTest) {
  ExperimentResult r = hand_built();
  r.conditions[1].runs[1] = {22, true, 500, 2, Failure::none, -1};  // random: 2 successes
  summarize_experiment(r);
  const auto doc = results_to_json(r, "", 0);
  const auto& c = doc["comparisons"][2];
  ASSERT_TRUE(r.comparisons[2].test);
  EXPECT_EQ(c["t"].get<double>(), r.comparisons[2].test->t);
  EXPECT_EQ(c["df"].get<double>(), r.comparisons[2].test->df);
  EXPECT_EQ(c["p"].get<double>(), r.comparisons[2].test->p);
  EXPECT_GE(c["p"].get<double>(), 0.0);
  EXPECT_LE(c["p"].get<double>(), 1.0);
}

TEST(ResultsJson, ScenarioHashIsFnv1a64) {
  EXPECT_EQ(scenario_hash(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(scenario_hash("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(scenario_hash("foobar"), 0x85944171f73967e8ull);
}

// Each condition's "paper" is its row of the condition table; null for one the paper did not run.
TEST(ResultsJson, PaperRowsComeFromTheConditionTable) {
  const nlohmann::ordered_json doc = results_to_json(hand_built(), "unstuck reproduce", 0);
  EXPECT_EQ(doc["conditions"][0]["paper"].dump(),
            R"({"found_all":0,"mean_steps":null,"sd_steps":null})");
  EXPECT_EQ(doc["conditions"][1]["paper"].dump(),
            R"({"found_all":100,"mean_steps":25868.0,"sd_steps":12999.0})");
  EXPECT_EQ(doc["conditions"][2]["paper"].dump(),
            R"({"found_all":100,"mean_steps":15438.0,"sd_steps":8587.0})");
  EXPECT_TRUE(paper_json(std::nullopt).is_null());
}

// Shared starts: a run's start seed is its trial's, whatever the condition.
TEST(ResultsJson, SharedStartsRecordOneStartSeedPerTrial) {
  ExperimentResult r = hand_built();
  r.config.starts = Starts::shared;
  const auto doc = nlohmann::json::parse(results_to_json(r, "unstuck reproduce", 42).dump());
  EXPECT_EQ(doc["starts"], "shared");
  for (std::size_t ci = 0; ci < r.conditions.size(); ++ci) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(doc["conditions"][ci]["runs"][i]["start_seed"].get<std::uint64_t>(),
                start_seed(r.config.seed, i));
    }
  }
}

}  // namespace
}  // namespace unstuck
