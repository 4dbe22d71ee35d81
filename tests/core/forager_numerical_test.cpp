// Numerical faults: a network whose currents overflow makes the state non-finite; the trial
// must stop at that very step with failure "numerical", never crash or carry NaN on.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_process.hpp"
#include "condition_names.hpp"
#include "robust_scenarios.hpp"
#include "scenario_toml.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {
namespace {

// A neuron "BLOW" that charges slowly (time constant 50 s, bias 10) and drives LM through two
// synapses of weight 1e308: once its rate passes 0.9 the motor's input current overflows to
// +inf (or, with `nan`, meets an equal and opposite -inf and becomes NaN) some steps in.
Scenario blowing_scenario(bool nan) {
  Scenario s = testing::robust_scenario();
  s.network.neurons.push_back({"BLOW", 50.0, 0.0, 10.0});
  s.network.synapses.push_back({"BLOW", "LM", 1e308, false});
  s.network.synapses.push_back({"BLOW", "LM", 1e308, false});
  if (nan) {
    s.network.synapses.push_back({"BLOW", "LM", -1e308, false});
    s.network.synapses.push_back({"BLOW", "LM", -1e308, false});
  }
  return s;
}

bool finite_state(const ForagerState& st) {
  bool ok = std::isfinite(st.position.x) && std::isfinite(st.position.y) &&
            std::isfinite(st.heading) && std::isfinite(st.gate);
  for (double v : st.network.v) ok = ok && std::isfinite(v);
  for (double v : st.network.rate) ok = ok && std::isfinite(v);
  return ok;
}

TEST(ForagerNumerical, OverflowStopsTheTrialAtTheFaultStep) {
  for (bool nan : {false, true}) {
    const ForagerModel model(blowing_scenario(nan));
    for (Condition c : all_conditions()) {
      ForagerState state = model.make_state(trial_seed(3, c, 0));
      long long first_bad = -1;
      long long observed = 0;
      const TrialResult r = run_trial(model, c, state, 100000, [&](const ForagerState& st) {
        ++observed;
        if (first_bad < 0 && !finite_state(st)) first_bad = st.step;
      });
      SCOPED_TRACE(std::string(c.name()) + (nan ? " nan" : " inf"));
      ASSERT_GT(first_bad, 1) << "the fault must come some steps in";
      EXPECT_EQ(r.failure, Failure::numerical);
      EXPECT_EQ(r.fault_step, first_bad);
      EXPECT_EQ(state.fault_step, first_bad);
      EXPECT_EQ(r.steps, first_bad) << "the trial stops at the step that went bad";
      EXPECT_EQ(observed, first_bad);
      EXPECT_FALSE(r.found_all);
    }
  }
}

TEST(ForagerNumerical, AHealthyNetworkNeverFaults) {
  const ForagerModel model(testing::robust_scenario());
  for (Condition c : all_conditions()) {
    const TrialResult r = run_trial(model, c, trial_seed(3, c, 0), 5000);
    EXPECT_NE(r.failure, Failure::numerical);
    EXPECT_EQ(r.fault_step, -1);
  }
}

TEST(ForagerNumerical, CommandsReportTheFaultAsAResult) {
  const auto dir = testing::scratch_dir("numerical");
  const auto file = dir / "blow.toml";
  testing::write_text(file, scenario_to_toml(blowing_scenario(false)));
  const ForagerModel model(blowing_scenario(false));
  const TrialResult expected =
      run_trial(model, testing::condition("random"), trial_seed(5, testing::condition("random"), 1),
                100000);
  ASSERT_EQ(expected.failure, Failure::numerical);

  const auto run = testing::run_cli({"run", "--condition", "random", "--seed", "5", "--trial",
                                     "1", "--scenario", file.string(), "--max-steps", "100000"},
                                    dir);
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("failure        numerical"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("fault step     " + std::to_string(expected.fault_step)),
            std::string::npos)
      << run.out;

  const auto rep = testing::run_cli({"reproduce", "--seed", "5", "--trials", "2", "--conditions",
                                     "random", "--scenario", file.string(), "--max-steps",
                                     "100000", "--out", (dir / "out").string()},
                                    dir);
  ASSERT_EQ(rep.status, 0) << rep.err;
  const auto j = nlohmann::json::parse(testing::read_text(dir / "out" / "results.json"));
  const auto& r1 = j["conditions"][0]["runs"][1];
  EXPECT_EQ(r1["failure"], "numerical");
  EXPECT_EQ(r1["fault_step"], expected.fault_step);
  EXPECT_EQ(r1["steps"], expected.fault_step);
  EXPECT_EQ(j["conditions"][0]["failures"]["numerical"], 2);
}

}  // namespace
}  // namespace unstuck
