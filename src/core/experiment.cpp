#include "unstuck/experiment.hpp"

#include <chrono>
#include <mutex>
#include <thread>

#include "unstuck/error.hpp"
#include "unstuck/random.hpp"

namespace unstuck {

void ExperimentConfig::validate() const {
  require(trials >= 1, "trials", "at least 1", trials);
  require(threads >= 0, "threads", "0 (all cores) or more", threads);
  require(max_steps >= 1, "max_steps", "at least 1", static_cast<double>(max_steps));
  if (conditions.empty()) throw InvalidInput("conditions: expected at least one condition");
}

std::uint64_t trial_seed(std::uint64_t seed, Condition c, int trial) {
  return derive_seed(seed, static_cast<std::uint64_t>(c), static_cast<std::uint64_t>(trial));
}

void summarize_experiment(ExperimentResult& result) {
  result.total_steps = 0;
  for (ConditionResult& cr : result.conditions) {
    std::vector<double> steps;
    for (const TrialResult& r : cr.runs) {
      result.total_steps += r.steps;
      if (r.found_all) steps.push_back(static_cast<double>(r.steps));
    }
    cr.found_all = static_cast<int>(steps.size());
    cr.steps = summarize(steps);
  }
  result.comparisons.clear();
  for (std::size_t i = 0; i < result.conditions.size(); ++i) {
    for (std::size_t j = i + 1; j < result.conditions.size(); ++j) {
      const ConditionResult& a = result.conditions[i];
      const ConditionResult& b = result.conditions[j];
      result.comparisons.push_back({a.condition, b.condition, welch_t_test(a.steps, b.steps)});
    }
  }
}

namespace {

struct TrialCancelled {};

// A trial that also stops, by throwing TrialCancelled, when *stop is set: checked every 4,096
// steps, so that a stop request is honoured within milliseconds even in a 10^6-step trial.
TrialResult run_stoppable_trial(const ForagerModel& model, Condition c, std::uint64_t seed,
                                long long max_steps, const std::atomic<bool>* stop) {
  if (stop == nullptr) return run_trial(model, c, seed, max_steps);
  ForagerState state = model.make_state(seed);
  TrialResult r = run_trial(model, c, state, max_steps, [stop](const ForagerState& s) {
    if ((s.step & 0xFFF) == 0 && stop->load(std::memory_order_relaxed)) throw TrialCancelled{};
  });
  r.seed = seed;
  return r;
}

}  // namespace

ExperimentResult run_experiment(const ForagerModel& model, const ExperimentConfig& config,
                                const ExperimentHooks& hooks) {
  config.validate();
  const auto started = std::chrono::steady_clock::now();
  ExperimentResult result;
  result.config = config;
  for (Condition c : config.conditions) {
    ConditionResult cr;
    cr.condition = c;
    cr.runs.resize(static_cast<std::size_t>(config.trials));
    result.conditions.push_back(std::move(cr));
  }
  // Jobs ordered trial-major, so that an interrupted run has done some of every condition; the
  // longest trials (reactive ones run to the limit) are then spread over all workers.
  const std::size_t n_conditions = config.conditions.size();
  const std::size_t n_jobs = n_conditions * static_cast<std::size_t>(config.trials);
  std::vector<char> done(n_jobs, 0);
  std::atomic<std::size_t> next{0};
  std::atomic<long long> simulated{0};
  std::mutex report;
  auto worker = [&] {
    for (;;) {
      if (hooks.stop != nullptr && hooks.stop->load()) return;
      const std::size_t job = next.fetch_add(1);
      if (job >= n_jobs) return;
      const std::size_t ci = job % n_conditions;
      const int trial = static_cast<int>(job / n_conditions);
      const Condition c = config.conditions[ci];
      TrialResult& slot = result.conditions[ci].runs[static_cast<std::size_t>(trial)];
      if (hooks.known) {
        if (auto k = hooks.known(ci, trial)) {
          slot = *k;
          done[job] = 1;
          continue;
        }
      }
      TrialResult r;
      try {
        r = run_stoppable_trial(model, c, trial_seed(config.seed, c, trial), config.max_steps,
                                hooks.stop);
      } catch (const TrialCancelled&) {
        return;  // not done: a resumed run starts this trial again from its seed
      }
      slot = r;
      done[job] = 1;
      simulated.fetch_add(r.steps, std::memory_order_relaxed);
      if (hooks.on_trial) {
        std::lock_guard lock(report);
        hooks.on_trial(ci, trial, r);
      }
    }
  };
  int threads = config.threads > 0 ? config.threads
                                   : static_cast<int>(std::thread::hardware_concurrency());
  if (threads < 1) threads = 1;
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  for (char d : done) result.complete = result.complete && d != 0;
  summarize_experiment(result);
  result.simulated_steps = simulated.load();
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace unstuck
