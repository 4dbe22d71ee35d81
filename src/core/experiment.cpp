#include "unstuck/experiment.hpp"

#include <array>
#include <chrono>
#include <mutex>
#include <thread>

#include "unstuck/error.hpp"
#include "unstuck/limits.hpp"
#include "forager_batch.hpp"
#include "unstuck/random.hpp"

namespace unstuck {

void ExperimentConfig::validate() const {
  // Whole numbers, so written as such (require() writes a double: 1e+05).
  if (trials < 1 || trials > limits::kMaxTrials)
    throw InvalidInput("trials: expected a value in [1, " + std::to_string(limits::kMaxTrials) +
                       "], got " + std::to_string(trials));
  if (threads < 0 || threads > limits::kMaxThreads)
    throw InvalidInput("threads: expected 0 (all cores) or a count up to " +
                       std::to_string(limits::kMaxThreads) + ", got " + std::to_string(threads));
  if (max_steps < 1 || max_steps > limits::kMaxSteps)
    throw InvalidInput("max_steps: expected a value in [1, 10^12], got " +
                       std::to_string(max_steps));
  require(lanes == 0 || lanes == 1 || lanes == 4 || lanes == 8, "lanes", "0, 1, 4 or 8", lanes);
  if (conditions.empty()) throw InvalidInput("conditions: expected at least one condition");
  // A condition compared with itself says nothing, and its trials would be run twice.
  for (std::size_t i = 0; i < conditions.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (conditions[j] == conditions[i])
        throw InvalidInput("conditions: expected each condition once, got '" +
                           std::string(conditions[i].name()) + "' twice");
    }
  }
}

int batch_width(int lanes, const ForagerModel& model) {
  const bool wide = lanes == 0 || lanes >= 8;
  if (wide && ForagerBatch<8>::supports(model)) return 8;
  if ((wide || lanes >= 4) && ForagerBatch<4>::supports(model)) return 4;
  return 1;
}

std::uint64_t trial_seed(std::uint64_t seed, Condition c, int trial) {
  return derive_seed(seed, c.def().stream, static_cast<std::uint64_t>(trial));
}

std::uint64_t start_seed(std::uint64_t seed, int trial) {
  return derive_start_seed(seed, static_cast<std::uint64_t>(trial));
}

std::uint64_t start_seed(std::uint64_t seed, Condition c, int trial, Starts starts) {
  return starts == Starts::shared ? start_seed(seed, trial) : trial_seed(seed, c, trial);
}

void check_conditions(const ForagerModel& model, std::span<const Condition> conditions) {
  for (Condition c : conditions)
    if (c.def().gate_recurrence) model.require_recurrence();
}

ForagerState make_trial_state(const ForagerModel& model, std::uint64_t seed, Condition c,
                              int trial, Starts starts) {
  if (c.def().gate_recurrence) model.require_recurrence();
  const std::uint64_t own = trial_seed(seed, c, trial);
  // Independent starts draw the pose, then the noise, from the trial's one stream, as
  // run_trial(model, condition, seed, ...) does: the trials the golden results pin.
  return starts == Starts::shared ? model.make_state(start_seed(seed, trial), own)
                                  : model.make_state(own);
}

std::string_view starts_name(Starts s) {
  return s == Starts::shared ? "shared" : "independent";
}

std::optional<Starts> parse_starts(std::string_view name) {
  if (name == "shared") return Starts::shared;
  if (name == "independent") return Starts::independent;
  return std::nullopt;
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

// Throws TrialCancelled when *stop is set (never, for a null stop), looking every 4,096 steps,
// so that a stop request is honoured within milliseconds even in a 10^6-step trial.
struct StopCheck {
  static constexpr long long kEvery = 4096;  // a SparseObserver
  const std::atomic<bool>* stop;
  void operator()(const ForagerState& s) const {
    if (stop != nullptr && s.step % kEvery == 0 && stop->load(std::memory_order_relaxed))
      throw TrialCancelled{};
  }
};

}  // namespace

ExperimentResult run_experiment(const ForagerModel& model, const ExperimentConfig& config,
                                const ExperimentHooks& hooks) {
  config.validate();
  check_conditions(model, config.conditions);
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
  // The next job to run, skipping (and recording) those hooks.known already has; nullopt when
  // none is left or a stop was requested.
  const auto take_job = [&]() -> std::optional<std::size_t> {
    for (;;) {
      if (hooks.stop != nullptr && hooks.stop->load()) return std::nullopt;
      const std::size_t job = next.fetch_add(1);
      if (job >= n_jobs) return std::nullopt;
      const std::size_t ci = job % n_conditions;
      const int trial = static_cast<int>(job / n_conditions);
      if (hooks.known) {
        if (auto k = hooks.known(ci, trial)) {
          result.conditions[ci].runs[static_cast<std::size_t>(trial)] = *k;
          done[job] = 1;
          continue;
        }
      }
      return job;
    }
  };
  const auto condition_of = [&](std::size_t job) { return config.conditions[job % n_conditions]; };
  const auto trial_of = [&](std::size_t job) { return static_cast<int>(job / n_conditions); };
  const auto seed_of = [&](std::size_t job) {
    return trial_seed(config.seed, condition_of(job), trial_of(job));
  };
  const auto state_of = [&](std::size_t job) {
    return make_trial_state(model, config.seed, condition_of(job), trial_of(job), config.starts);
  };
  const auto finish = [&](std::size_t job, TrialResult r) {
    const std::size_t ci = job % n_conditions;
    const int trial = trial_of(job);
    r.seed = seed_of(job);
    result.conditions[ci].runs[static_cast<std::size_t>(trial)] = r;
    done[job] = 1;
    simulated.fetch_add(r.steps, std::memory_order_relaxed);
    if (hooks.on_trial) {
      std::lock_guard lock(report);
      hooks.on_trial(ci, trial, r);
    }
  };
  // One trial after another, each with ForagerModel::step.
  auto scalar_worker = [&] {
    while (const std::optional<std::size_t> job = take_job()) {
      TrialResult r;
      try {
        ForagerState state = state_of(*job);
        r = run_trial(model, condition_of(*job), state, config.max_steps, StopCheck{hooks.stop});
      } catch (const TrialCancelled&) {
        return;  // not done: a resumed run starts this trial again from its seed
      }
      finish(*job, r);
    }
  };
  // kLanes trials at once, a lane taking the next job as soon as its trial ends.
  // A deterministic (reactive) agent that stands still is handed to advance_trial, whose
  // fixed-point wrapper makes a pinned agent's steps cheap. Either way every trial's steps are
  // those of ForagerModel::step.
  auto batch_worker = [&]<int kLanes>() {
    struct Lane {
      std::size_t job;
      Condition condition;
      ForagerState state;
      FailureClassifier classifier;
      int patches;
      bool may_fix;  // condition.deterministic(), looked up once
      int still = 0;
      bool waiting = false;  // taken, not yet loaded (see `aligned` below)
    };
    const long long watch_from = config.max_steps - model.scenario().classify.window_steps;
    ForagerBatch<kLanes> batch(model);
    std::array<std::optional<Lane>, kLanes> lanes;
    // A trial whose gate the recurrence detector feeds starts on a batch step that is a multiple
    // of the detector's stride, so that all such lanes check on the same steps and the check's
    // loop over the ring runs once for all of them. The trials' bits do not depend on it.
    const long long stride = model.scenario().detectors.recurrence.stride;
    long long clock = 0;  // batch steps so far
    const auto aligned = [&] { return clock % stride == 0; };
    const auto fill = [&](int li) {
      std::optional<Lane>& lane = lanes[static_cast<std::size_t>(li)];
      lane.reset();
      batch.release(li);
      if (const std::optional<std::size_t> job = take_job()) {
        lane.emplace(Lane{*job, condition_of(*job), state_of(*job),
                          FailureClassifier(model.scenario().classify), 0,
                          condition_of(*job).deterministic()});
        lane->patches = lane->state.patches_left;
        lane->waiting = lane->condition.def().gate_recurrence && !aligned();
        if (!lane->waiting) batch.load(li, lane->condition, lane->state);
      }
    };
    for (int li = 0; li < kLanes; ++li) fill(li);
    long long until_check = 4096;
    for (;;) {
      int busy = 0;
      for (const std::optional<Lane>& lane : lanes) busy += lane.has_value() ? 1 : 0;
      if (busy == 0) return;
      // A batch step costs about the same however many lanes are busy: once the jobs have run
      // out, the last trials go faster one after the other in the width-1 step, when they are
      // few enough. Four AVX2 lanes step for about 1.4 width-1 steps (instructions and time,
      // docs/performance.md): one trial left; eight AVX-512 lanes for about three: two left.
      constexpr int kScalarTail = kLanes == 8 ? 2 : 1;
      const bool scalar_is_faster = busy <= kScalarTail && next.load() >= n_jobs;
      if (!scalar_is_faster) {
        for (int li = 0; li < kLanes && aligned(); ++li) {
          std::optional<Lane>& slot = lanes[static_cast<std::size_t>(li)];
          if (slot && slot->waiting) {
            slot->waiting = false;
            batch.load(li, slot->condition, slot->state);
          }
        }
        batch.step();
        ++clock;
      }
      if (--until_check == 0) {
        until_check = 4096;
        if (hooks.stop != nullptr && hooks.stop->load()) return;  // lanes' trials not done
      }
      for (int li = 0; li < kLanes; ++li) {
        std::optional<Lane>& slot = lanes[static_cast<std::size_t>(li)];
        if (!slot) continue;
        Lane& lane = *slot;
        bool ended = false;
        if (lane.waiting && !scalar_is_faster) continue;
        if (!scalar_is_faster) {
          const long long step = batch.steps(li);
          if (step > watch_from) lane.classifier.observe(batch.position(li), batch.turn(li));
          ended =
              step >= config.max_steps || batch.patches_left(li) == 0 || batch.fault_step(li) >= 0;
          lane.still = batch.stood_still(li) ? lane.still + 1 : 0;
          if (!ended && !(lane.may_fix && lane.still >= 8)) continue;
        }
        if (!lane.waiting) batch.store(li, lane.state);
        if (!ended) {
          try {
            advance_trial(model, lane.condition, lane.state, config.max_steps, lane.classifier,
                          StopCheck{hooks.stop});
          } catch (const TrialCancelled&) {
            return;
          }
        }
        finish(lane.job, trial_result(lane.state, lane.patches, lane.classifier));
        fill(li);
      }
    }
  };
  const int width = batch_width(config.lanes, model);
  auto worker = [&] {
    if (width == 8)
      batch_worker.template operator()<8>();
    else if (width == 4)
      batch_worker.template operator()<4>();
    else
      scalar_worker();
  };
  int threads =
      config.threads > 0 ? config.threads : static_cast<int>(std::thread::hardware_concurrency());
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
