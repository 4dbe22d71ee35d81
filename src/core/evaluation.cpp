#include "unstuck/evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <thread>

#include "unstuck/detectors.hpp"
#include "unstuck/error.hpp"
#include "unstuck/experiment.hpp"

namespace unstuck {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The largest (or, with Less = greater, smallest) value of each window [k, k + w) of v, for
// k = 0 .. n − w: a monotone deque, linear in n.
template <class Better>
std::vector<double> window_extreme(const std::vector<double>& v, std::size_t w, Better better) {
  std::vector<double> out;
  std::deque<std::size_t> q;
  for (std::size_t i = 0; i < v.size(); ++i) {
    while (!q.empty() && !better(v[q.back()], v[i])) q.pop_back();
    q.push_back(i);
    if (q.front() + w <= i) q.pop_front();
    if (i + 1 >= w) out.push_back(v[q.front()]);
  }
  return out;
}

}  // namespace

std::vector<StepLabel> label_path(const std::vector<double>& x, const std::vector<double>& y,
                                  const std::vector<double>& turn, const std::vector<char>& fed,
                                  const LabelParams& p) {
  const std::size_t n = x.size();
  const auto w = static_cast<std::size_t>(p.window);
  std::vector<StepLabel> labels(n, StepLabel::productive);
  if (n < w) return labels;  // no whole window: nothing confined is seen
  const auto greater = [](double a, double b) { return a > b; };
  const auto less = [](double a, double b) { return a < b; };
  const std::vector<double> x_max = window_extreme(x, w, greater),
                            x_min = window_extreme(x, w, less);
  const std::vector<double> y_max = window_extreme(y, w, greater),
                            y_min = window_extreme(y, w, less);
  // Prefix sums: turns into poses 1 .. k, meals at poses 0 .. k − 1.
  std::vector<double> turned(n + 1, 0.0);
  std::vector<long long> meals(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    turned[k + 1] = turned[k] + (k > 0 ? turn[k] : 0.0);
    meals[k + 1] = meals[k] + (fed[k] != 0 ? 1 : 0);
  }
  // Coverage by stuck and by looping windows, as difference arrays.
  std::vector<long long> stuck(n + 1, 0), looping(n + 1, 0);
  for (std::size_t k = 0; k + w <= n; ++k) {
    if (meals[k + w] - meals[k] > 0) continue;
    const double extent = std::max(x_max[k] - x_min[k], y_max[k] - y_min[k]);
    // The heading changes within the window: into poses k + 1 .. k + w − 1.
    const double turns = std::abs(turned[k + w] - turned[k + 1]) / (2 * std::numbers::pi);
    if (extent <= p.stuck_extent) {
      ++stuck[k];
      --stuck[k + w];
    } else if (extent <= p.loop_extent && turns >= p.loop_turns) {
      ++looping[k];
      --looping[k + w];
    }
  }
  long long s = 0, l = 0;
  for (std::size_t k = 0; k < n; ++k) {
    s += stuck[k];
    l += looping[k];
    labels[k] = s > 0 ? StepLabel::stuck : l > 0 ? StepLabel::looping : StepLabel::productive;
  }
  return labels;
}

std::vector<Episode> episodes_of(const std::vector<StepLabel>& labels) {
  std::vector<Episode> out;
  for (std::size_t k = 0; k < labels.size();) {
    if (labels[k] == StepLabel::productive) {
      ++k;
      continue;
    }
    std::size_t e = k;
    while (e < labels.size() && labels[e] == labels[k]) ++e;
    out.push_back({static_cast<long long>(k), static_cast<long long>(e), labels[k]});
    k = e;
  }
  return out;
}

ProgressTimers::Elapsed ProgressTimers::observe(Vec2 pose, double now) {
  // Nav2's SimpleProgressChecker::check: no baseline yet, or a pose farther than
  // required_movement_radius from it, makes the pose the baseline and now its time; no progress
  // once the time since the baseline exceeds movement_time_allowance.
  if (!started_ || std::hypot(pose.x - nav2_pose_.x, pose.y - nav2_pose_.y) > b_.nav2_radius) {
    nav2_pose_ = pose;
    nav2_time_ = now;
  }
  // move_base's executeCycle: oscillation_distance or more from the oscillation pose resets the
  // pose and its time (both set when the goal arrives: the first pose); oscillating once the
  // last reset plus oscillation_timeout is before now.
  if (!started_ || std::hypot(pose.x - mb_pose_.x, pose.y - mb_pose_.y) >= b_.move_base_distance) {
    mb_pose_ = pose;
    mb_time_ = now;
  }
  started_ = true;
  return {now - nav2_time_, now - mb_time_};
}

std::vector<DetectorDef> evaluated_detectors(const Scenario& sc, const BaselineParams& b) {
  std::vector<double> levels;
  for (int i = 0; i < 100; ++i) levels.push_back(i / 100.0);
  std::vector<double> seconds;  // 0.5 s to about 2,000 s, 12 a decade
  for (int i = -4; i <= 40; ++i) seconds.push_back(std::pow(10.0, i / 12.0));
  const auto with = [](std::vector<double> t, double d) {
    t.push_back(d);
    std::sort(t.begin(), t.end());
    t.erase(std::unique(t.begin(), t.end()), t.end());
    return t;
  };
  const double tau = sc.detectors.gate.tau_sigma;
  const std::string spec = "../shared/spec/detectors.md";
  std::vector<DetectorDef> d;
  d.push_back({"stasis", "stasis level sigma", spec, tau,
               "tau_sigma: where stasis starts opening the gate", with(levels, tau), false});
  d.push_back(
      {"interval-cycle", "cyclic level c", spec, 0.0, "c > 0 opens the gate", levels, false});
  d.push_back({"recurrence", "recurrence level r", "docs/spec/recurrence.md", 0.0,
               "r > 0 opens the gate", levels, false});
  d.push_back({"gate-stasis+cyclic", "gate_weight(sigma, c) / w_max", spec, 0.0, "the gate open",
               levels, false});
  d.push_back({"gate-stasis+recurrence", "gate_weight(sigma, r) / w_max", "docs/spec/recurrence.md",
               0.0, "the gate open", levels, false});
  d.push_back({"nav2-progress",
               "seconds since the pose last moved more than required_movement_radius from its "
               "baseline",
               "Nav2 nav2_controller/plugins/simple_progress_checker.cpp", b.nav2_allowance,
               "movement_time_allowance 10 s", with(seconds, b.nav2_allowance), true});
  d.push_back({"move_base-oscillation",
               "seconds since the pose last moved oscillation_distance from the last reset",
               "ROS move_base/src/move_base.cpp (oscillation_timeout, oscillation_distance)",
               b.move_base_timeout, "its default 0 is off; 10 s, Nav2's allowance",
               with(seconds, b.move_base_timeout), true});
  d.push_back({"reward-timeout", "seconds since the last reward (taste)",
               "a step budget without reward, as RL environments' time limits", b.reward_timeout,
               "300 s, our choice", with(seconds, b.reward_timeout), true});
  return d;
}

namespace {

// The detectors' scores after each step of one agent, fed what the agent's state shows.
class Observers {
 public:
  Observers(const ForagerModel& model, const BaselineParams& b)
      : model_(model),
        b_(b),
        stasis_(model.scenario().detectors.stasis, 3, model.scenario().detectors.dt),
        cycle_(model.scenario().detectors.cycle, 3, model.scenario().detectors.dt),
        recurrence_(model.scenario().detectors.recurrence, 3, model.scenario().detectors.dt) {}

  // The scores after the step that left state s, the k-th (k = 0 for the first).
  void observe(const ForagerState& s, long long k, std::vector<std::vector<double>>& scores) {
    const ForagerModel::Wiring& w = model_.wiring();
    const double x[3] = {s.network.rate[w.lsi], s.network.rate[w.rsi], s.network.rate[w.ts]};
    const double sigma = stasis_.observe(x, s.taste);
    const double c = cycle_.observe(x);
    const double r = recurrence_.observe(x);
    const GateParams& g = model_.scenario().detectors.gate;
    const double scale = g.w_max > 0.0 ? 1.0 / g.w_max : 1.0;
    const double dt = model_.scenario().dt;
    const double now = static_cast<double>(k) * dt;
    const ProgressTimers::Elapsed e = timers_.observe(s.position, now);
    if (s.taste > 0.0 || k == 0) reward_time_ = now;
    const double v[] = {sigma,
                        c,
                        r,
                        gate_weight(g, sigma, c) * scale,
                        gate_weight(g, sigma, r) * scale,
                        e.nav2,
                        e.move_base,
                        now - reward_time_};
    for (std::size_t d = 0; d < scores.size(); ++d) scores[d].push_back(v[d]);
  }

 private:
  const ForagerModel& model_;
  BaselineParams b_;
  StasisDetector stasis_;
  CycleDetector cycle_;
  RecurrenceDetector recurrence_;
  ProgressTimers timers_{b_};
  double reward_time_ = 0.0;
};

struct TraceTally {
  std::vector<std::vector<ThresholdResult>> results;
  long long productive = 0, stuck = 0, looping = 0, stuck_episodes = 0, looping_episodes = 0;
  bool numerical = false;  // a numerical fault ended the trace
};

TraceTally score_trace(const ForagerModel& model, const EvaluateConfig& cfg,
                       const std::vector<DetectorDef>& defs, Condition condition, int trial) {
  ForagerState s = model.make_state(trial_seed(cfg.seed, condition, trial));
  Observers obs(model, cfg.baselines);
  std::vector<std::vector<double>> scores(defs.size());
  std::vector<double> x, y, turn;
  std::vector<char> fed;
  for (long long k = 0; k < cfg.max_steps && s.patches_left > 0 && s.fault_step < 0; ++k) {
    model.step(condition, s);
    x.push_back(s.position.x);
    y.push_back(s.position.y);
    turn.push_back(s.turn);
    fed.push_back(s.taste > 0.0 ? 1 : 0);
    obs.observe(s, k, scores);
  }
  const std::vector<StepLabel> labels = label_path(x, y, turn, fed, cfg.labels);
  const std::vector<Episode> episodes = episodes_of(labels);
  const double dt = model.scenario().dt;
  TraceTally t;
  t.numerical = s.fault_step >= 0;
  for (const StepLabel l : labels) {
    t.productive += l == StepLabel::productive;
    t.stuck += l == StepLabel::stuck;
    t.looping += l == StepLabel::looping;
  }
  for (const Episode& e : episodes)
    (e.kind == StepLabel::stuck ? t.stuck_episodes : t.looping_episodes)++;
  t.results.resize(defs.size());
  for (std::size_t d = 0; d < defs.size(); ++d) {
    std::vector<double> productive;
    for (std::size_t k = 0; k < labels.size(); ++k)
      if (labels[k] == StepLabel::productive) productive.push_back(scores[d][k]);
    std::sort(productive.begin(), productive.end());
    // Per episode, the running maximum of the score from its onset: the first step past a
    // threshold is where it first exceeds it.
    std::vector<std::vector<double>> running(episodes.size());
    for (std::size_t e = 0; e < episodes.size(); ++e) {
      double m = -kInf;
      for (long long k = episodes[e].onset; k < episodes[e].end; ++k)
        running[e].push_back(m = std::max(m, scores[d][static_cast<std::size_t>(k)]));
    }
    for (const double th : defs[d].thresholds) {
      ThresholdResult r;
      r.threshold = th;
      r.flagged_productive = static_cast<long long>(
          productive.end() - std::upper_bound(productive.begin(), productive.end(), th));
      for (std::size_t e = 0; e < episodes.size(); ++e) {
        const auto at = std::upper_bound(running[e].begin(), running[e].end(), th);
        const double latency =
            at == running[e].end() ? kInf : static_cast<double>(at - running[e].begin()) * dt;
        (episodes[e].kind == StepLabel::stuck ? r.stuck_latency : r.looping_latency)
            .push_back(latency);
      }
      t.results[d].push_back(std::move(r));
    }
  }
  return t;
}

}  // namespace

EvaluationResult evaluate_detectors(const ForagerModel& model, const EvaluateConfig& config) {
  require(config.trials >= 1, "trials", "at least 1", config.trials);
  require(config.labels.window >= 2, "window", "at least 2 steps",
          static_cast<double>(config.labels.window));
  require(config.max_steps >= config.labels.window, "max_steps",
          "at least the label window (" + std::to_string(config.labels.window) + " steps)",
          static_cast<double>(config.max_steps));
  if (config.conditions.empty()) throw InvalidInput("conditions: expected at least one condition");
  model.require_recurrence();  // every trace is scored by the recurrence detector too
  EvaluationResult result;
  result.config = config;
  result.detectors = evaluated_detectors(model.scenario(), config.baselines);
  const std::size_t n_traces = config.conditions.size() * static_cast<std::size_t>(config.trials);
  std::vector<TraceTally> tallies(n_traces);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t job; (job = next.fetch_add(1)) < n_traces;) {
      const Condition c = config.conditions[job % config.conditions.size()];
      const int trial = static_cast<int>(job / config.conditions.size());
      tallies[job] = score_trace(model, config, result.detectors, c, trial);
    }
  };
  int threads =
      config.threads > 0 ? config.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min<int>(threads, static_cast<int>(n_traces)));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  // Merged in trace order: the same result at any thread count.
  result.results.resize(result.detectors.size());
  for (std::size_t d = 0; d < result.detectors.size(); ++d) {
    for (const double th : result.detectors[d].thresholds)
      result.results[d].push_back({th, 0, {}, {}});
  }
  for (const TraceTally& t : tallies) {
    result.productive_steps += t.productive;
    result.stuck_steps += t.stuck;
    result.looping_steps += t.looping;
    result.stuck_episodes += t.stuck_episodes;
    result.looping_episodes += t.looping_episodes;
    result.numerical_traces += t.numerical ? 1 : 0;
    for (std::size_t d = 0; d < t.results.size(); ++d) {
      for (std::size_t i = 0; i < t.results[d].size(); ++i) {
        ThresholdResult& into = result.results[d][i];
        const ThresholdResult& from = t.results[d][i];
        into.flagged_productive += from.flagged_productive;
        into.stuck_latency.insert(into.stuck_latency.end(), from.stuck_latency.begin(),
                                  from.stuck_latency.end());
        into.looping_latency.insert(into.looping_latency.end(), from.looping_latency.begin(),
                                    from.looping_latency.end());
      }
    }
  }
  result.traces = static_cast<long long>(n_traces);
  return result;
}

double latency_quantile(std::vector<double> latencies, double q) {
  if (latencies.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(latencies.begin(), latencies.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(latencies.size())));
  return latencies[std::max<std::size_t>(rank, 1) - 1];
}

}  // namespace unstuck
