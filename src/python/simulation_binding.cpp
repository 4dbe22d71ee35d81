// The forager's trials and experiment for Python, as the C++ core has them today (run_trial,
// run_experiment) on the built-in paper scenario: unstuck.run_trial and unstuck.run_experiment.
// Kept apart from the detectors' binding, since the simulation core is being reworked; the
// scenario bindings (Scenario.load, set) are not here yet.
#include "simulation_binding.hpp"

#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "unstuck/conditions.hpp"
#include "unstuck/error.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/trial.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace unstuck::python {
namespace {

Condition condition_arg(const std::string& name, const std::string& what) {
  if (auto c = parse_condition(name)) return *c;
  throw nb::value_error(
      (what + ": unknown condition '" + name + "' (expected " + condition_choices() + ")").c_str());
}

Starts starts_arg(const std::string& name) {
  if (auto s = parse_starts(name)) return *s;
  throw nb::value_error(
      ("starts: unknown start mode '" + name + "' (expected independent or shared)").c_str());
}

const ForagerModel& paper_model() {
  static const ForagerModel model(paper_scenario());
  return model;
}

nb::dict run_dict(const TrialResult& r, int trial, std::uint64_t start) {
  nb::dict d;
  d["trial"] = trial;
  d["seed"] = r.seed;
  d["start_seed"] = start;
  d["found_all"] = r.found_all;
  d["steps"] = r.steps;
  d["patches_eaten"] = r.patches_eaten;
  if (r.failure == Failure::none)
    d["failure"] = nb::none();
  else
    d["failure"] = std::string(failure_name(r.failure));
  if (r.failure == Failure::numerical) d["fault_step"] = r.fault_step;
  return d;
}

// Runs work() on another thread while this one, holding the GIL only briefly, checks for
// Python signals every 50 ms: Ctrl-C sets stop, waits for the work to wind down, and raises
// KeyboardInterrupt.
template <class Work>
auto interruptible(std::atomic<bool>& stop, Work work) {
  auto future = std::async(std::launch::async, work);
  for (;;) {
    bool ready = false;
    {
      nb::gil_scoped_release release;
      ready = future.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready;
    }
    if (ready) break;
    if (PyErr_CheckSignals() != 0) {
      stop.store(true);
      {
        nb::gil_scoped_release release;
        future.wait();
      }
      throw nb::python_error();
    }
  }
  try {
    return future.get();
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
}

nb::dict run_trial_py(const std::string& condition_name_arg, std::uint64_t seed, int trial,
                      long long max_steps, const std::string& starts_name_arg) {
  const Condition condition = condition_arg(condition_name_arg, "condition");
  const Starts starts = starts_arg(starts_name_arg);
  if (trial < 0)
    throw nb::value_error(("trial: expected a value >= 0, got " + std::to_string(trial)).c_str());
  if (max_steps < 1)
    throw nb::value_error(
        ("max_steps: expected a value >= 1, got " + std::to_string(max_steps)).c_str());
  const ForagerModel& model = paper_model();
  std::atomic<bool> stop{false};
  const TrialResult result = interruptible(stop, [&] {
    ForagerState state = make_trial_state(model, seed, condition, trial, starts);
    TrialResult r = run_trial(model, condition, state, max_steps);
    r.seed = trial_seed(seed, condition, trial);
    return r;
  });
  nb::dict d = run_dict(result, trial, start_seed(seed, condition, trial, starts));
  d["condition"] = std::string(condition.name());
  return d;
}

nb::dict run_experiment_py(int trials, std::uint64_t seed, long long max_steps,
                           const std::optional<std::vector<std::string>>& conditions, int threads,
                           int lanes, const std::string& starts_name_arg) {
  ExperimentConfig config;
  config.trials = trials;
  config.seed = seed;
  config.max_steps = max_steps;
  config.threads = threads;
  config.lanes = lanes;
  config.starts = starts_arg(starts_name_arg);
  if (conditions) {
    config.conditions.clear();
    for (const std::string& name : *conditions)
      config.conditions.push_back(condition_arg(name, "conditions"));
  }
  try {
    config.validate();
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
  const ForagerModel& model = paper_model();
  std::atomic<bool> stop{false};
  ExperimentHooks hooks;
  hooks.stop = &stop;
  const ExperimentResult result =
      interruptible(stop, [&] { return run_experiment(model, config, hooks); });

  nb::dict doc;
  doc["seed"] = config.seed;
  doc["trials"] = config.trials;
  doc["max_steps"] = config.max_steps;
  doc["starts"] = std::string(starts_name(config.starts));
  doc["total_steps"] = result.total_steps;
  doc["wall_seconds"] = result.wall_seconds;
  nb::list conds;
  for (const ConditionResult& cr : result.conditions) {
    nb::dict c;
    c["name"] = std::string(cr.condition.name());
    c["trials"] = cr.runs.size();
    c["found_all"] = cr.found_all;
    c["mean_steps"] = cr.found_all > 0 ? nb::object(nb::float_(cr.steps.mean)) : nb::none();
    c["sd_steps"] = cr.found_all > 1 ? nb::object(nb::float_(cr.steps.sd)) : nb::none();
    nb::list runs;
    for (std::size_t i = 0; i < cr.runs.size(); ++i) {
      const int trial = static_cast<int>(i);
      runs.append(
          run_dict(cr.runs[i], trial, start_seed(config.seed, cr.condition, trial, config.starts)));
    }
    c["runs"] = runs;
    conds.append(c);
  }
  doc["conditions"] = conds;
  nb::list comparisons;
  for (const Comparison& cmp : result.comparisons) {
    nb::dict c;
    c["a"] = std::string(cmp.a.name());
    c["b"] = std::string(cmp.b.name());
    c["t"] = cmp.test ? nb::object(nb::float_(cmp.test->t)) : nb::none();
    c["df"] = cmp.test ? nb::object(nb::float_(cmp.test->df)) : nb::none();
    c["p"] = cmp.test ? nb::object(nb::float_(cmp.test->p)) : nb::none();
    comparisons.append(c);
  }
  doc["comparisons"] = comparisons;
  return doc;
}

}  // namespace

void bind_simulation(nb::module_& m) {
  m.def("run_trial", &run_trial_py, "condition"_a, nb::kw_only(), "seed"_a = 1, "trial"_a = 0,
        "max_steps"_a = 1'000'000, "starts"_a = "independent",
        "One trial of the paper's foraging task on the built-in scenario: exactly trial `trial`\n"
        "of `unstuck reproduce --seed SEED` for that condition (and of `unstuck run`).\n"
        "condition: a name of the condition table (unstuck conditions lists them); starts:\n"
        "independent or shared. Returns a dict with the keys of a run in results.json\n"
        "(trial, seed, start_seed, found_all, steps, patches_eaten, failure) and condition.\n"
        "Runs without the GIL; Ctrl-C stops it (KeyboardInterrupt).");
  m.def("run_experiment", &run_experiment_py, nb::kw_only(), "trials"_a = 100, "seed"_a = 1,
        "max_steps"_a = 1'000'000, "conditions"_a = nb::none(), "threads"_a = 0, "lanes"_a = 0,
        "starts"_a = "independent",
        "The paper's experiment on the built-in scenario, as `unstuck reproduce` runs it (same\n"
        "trials, same results whatever threads and lanes). conditions: a list of names\n"
        "(default: all five). Returns a dict with the keys results.json has for them: seed,\n"
        "trials, max_steps, starts, total_steps, wall_seconds, conditions (name, trials,\n"
        "found_all, mean_steps, sd_steps, runs) and comparisons (a, b, t, df, p).\n"
        "Runs without the GIL; Ctrl-C stops it (KeyboardInterrupt).");
}

}  // namespace unstuck::python
