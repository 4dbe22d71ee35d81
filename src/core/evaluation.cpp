#include "unstuck/evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <utility>
#include <limits>
#include <numbers>
#include <thread>

#include "time_steps.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/error.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/random.hpp"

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


// ---------------------------------------------------------------------------------------------
// Outcome labels and episodes.

std::vector<Outcome> outcome_labels(const std::vector<char>& fed, long long horizon) {
  require(horizon >= 1, "horizon", "at least 1 step", static_cast<double>(horizon));
  const auto n = static_cast<long long>(fed.size());
  std::vector<Outcome> out(fed.size(), Outcome::censored);
  // Backwards, the next meal after each step.
  long long next_meal = -1;  // none after k
  for (long long k = n - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    if (next_meal >= 0 && next_meal - k <= horizon)
      out[i] = Outcome::productive;
    else if (k + horizon <= n - 1)
      out[i] = Outcome::hopeless;
    if (fed[i] != 0) next_meal = k;
  }
  return out;
}

std::vector<Episode> hopeless_episodes(const std::vector<Outcome>& labels) {
  std::vector<Episode> out;
  for (std::size_t k = 0; k < labels.size();) {
    if (labels[k] != Outcome::hopeless) {
      ++k;
      continue;
    }
    std::size_t e = k;
    while (e < labels.size() && labels[e] == Outcome::hopeless) ++e;
    out.push_back({static_cast<long long>(k), static_cast<long long>(e), Failure::other});
    k = e;
  }
  return out;
}

Failure episode_kind(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& turn, long long onset, long long end,
                     const ClassifyParams& params) {
  FailureClassifier c(params);
  for (long long k = std::max(onset, end - params.window_steps); k < end; ++k) {
    const auto i = static_cast<std::size_t>(k);
    c.observe({x[i], y[i]}, turn[i]);
  }
  return c.classify();
}

// ---------------------------------------------------------------------------------------------
// Scores and their pooling.

std::vector<double> episode_latencies(const std::vector<double>& score,
                                      const std::vector<Episode>& episodes, double threshold,
                                      double dt) {
  std::vector<double> out;
  for (const Episode& e : episodes) {
    double latency = kInf;
    for (long long k = e.onset; k < e.end; ++k) {
      if (score[static_cast<std::size_t>(k)] > threshold) {
        latency = static_cast<double>(k - e.onset) * dt;
        break;
      }
    }
    out.push_back(latency);
  }
  return out;
}

double latency_quantile(std::vector<double> latencies, double q) {
  if (latencies.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(latencies.begin(), latencies.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(latencies.size())));
  return latencies[std::max<std::size_t>(rank, 1) - 1];
}

namespace {

constexpr std::uint64_t kBootstrapSlot = 0x424F4F54ull;  // "BOOT": apart from condition slots
constexpr std::uint64_t kArenaSlot = 0x4556414Cull;      // "EVAL"
constexpr std::uint64_t kNoiseSlot = 0x4E4F495345ull;    // "NOISE": reactive+noise's stream
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The nearest-rank p-quantile of sorted values (NaN if there are none).
double sorted_quantile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return kNaN;
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::min(std::max<std::size_t>(rank, 1), sorted.size()) - 1];
}

Estimate interval(double value, std::vector<double> resampled, double level) {
  std::erase_if(resampled, [](double v) { return std::isnan(v); });
  if (resampled.empty()) return {value, value, value};
  std::sort(resampled.begin(), resampled.end());
  return {value, sorted_quantile(resampled, (1.0 - level) / 2.0),
          sorted_quantile(resampled, (1.0 + level) / 2.0)};
}

double ratio(double num, double den) {
  return den > 0.0 ? num / den : kNaN;
}

}  // namespace

std::vector<std::vector<int>> bootstrap_weights(std::size_t traces, int resamples,
                                                std::uint64_t seed) {
  std::vector<std::vector<int>> w(static_cast<std::size_t>(std::max(resamples, 0)),
                                  std::vector<int>(traces, 0));
  for (std::size_t b = 0; b < w.size(); ++b) {
    Rng rng(derive_seed(seed, kBootstrapSlot, b));
    for (std::size_t i = 0; i < traces; ++i) {
      // A uniform index: 64 random bits modulo the count (a bias below 2^-40 for any count
      // evaluate allows).
      const auto t = static_cast<std::size_t>(rng.next_u64() % traces);
      ++w[b][t];
    }
  }
  return w;
}

PooledScore pool_scores(const std::vector<const TraceScore*>& traces,
                        const std::vector<std::vector<int>>& weights, double level) {
  PooledScore p;
  // Every episode's latency and trace, in ascending latency (the undetected last).
  std::vector<std::pair<double, std::size_t>> eps;
  for (std::size_t t = 0; t < traces.size(); ++t) {
    p.productive += traces[t]->productive;
    p.flagged_productive += traces[t]->flagged_productive;
    for (const double l : traces[t]->latency) {
      eps.emplace_back(l, t);
      p.undetected += std::isinf(l) ? 1 : 0;
    }
  }
  p.episodes = static_cast<long long>(eps.size());
  std::stable_sort(eps.begin(), eps.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<double> sorted;
  for (const auto& e : eps) sorted.push_back(e.first);
  const double fa = ratio(static_cast<double>(p.flagged_productive),
                          static_cast<double>(p.productive));
  const double miss = ratio(static_cast<double>(p.undetected), static_cast<double>(p.episodes));
  const double median = sorted_quantile(sorted, 0.5), p90 = sorted_quantile(sorted, 0.9);
  std::vector<double> r_fa, r_miss, r_median, r_p90;
  for (const std::vector<int>& w : weights) {
    double prod = 0, flagged = 0, n = 0, undetected = 0;
    for (std::size_t t = 0; t < traces.size(); ++t) {
      prod += w[t] * static_cast<double>(traces[t]->productive);
      flagged += w[t] * static_cast<double>(traces[t]->flagged_productive);
    }
    for (const auto& e : eps) {
      n += w[e.second];
      undetected += std::isinf(e.first) ? w[e.second] : 0;
    }
    r_fa.push_back(ratio(flagged, prod));
    r_miss.push_back(ratio(undetected, n));
    // Weighted nearest rank: the first episode whose cumulative weight reaches ceil(q n).
    for (const double q : {0.5, 0.9}) {
      double v = kNaN;
      if (n > 0) {
        const double rank = std::max(1.0, std::ceil(q * n));
        double cum = 0;
        for (const auto& e : eps) {
          cum += w[e.second];
          if (cum >= rank) {
            v = e.first;
            break;
          }
        }
      }
      (q == 0.5 ? r_median : r_p90).push_back(v);
    }
  }
  p.false_alarm_rate = interval(fa, r_fa, level);
  p.miss_rate = interval(miss, r_miss, level);
  p.median_latency = interval(median, r_median, level);
  p.p90_latency = interval(p90, r_p90, level);
  return p;
}

// ---------------------------------------------------------------------------------------------
// Agents and arenas.

bool EvaluatedAgent::observer() const {
  const ConditionDef& d = behaviour;
  return d.strategy == Strategy::gated_injection && !d.gate_fixed && !d.gate_stasis &&
         !d.gate_cyclic && !d.gate_recurrence && !d.inject;
}

std::vector<EvaluatedAgent> observer_agents() {
  std::vector<EvaluatedAgent> out;
  for (const char* name : {"reactive", "reactive+noise"}) out.push_back(*parse_evaluated_agent(name));
  return out;
}

std::optional<EvaluatedAgent> parse_evaluated_agent(std::string_view name) {
  if (name == "reactive+noise") {
    ConditionDef d;
    d.name = "reactive+noise";
    d.label = "reactive+noise";
    d.motor_noise = true;
    return EvaluatedAgent{"reactive+noise", d, std::nullopt};
  }
  if (const std::optional<Condition> c = parse_condition(name))
    return EvaluatedAgent{std::string(c->name()), c->def(), *c};
  return std::nullopt;
}

std::string evaluated_agent_choices() {
  return "reactive+noise, " + condition_choices();
}

std::uint64_t evaluation_trace_seed(std::uint64_t seed, const EvaluationArena& arena) {
  return derive_seed(seed, kArenaSlot + static_cast<std::uint64_t>(arena.family), arena.seed);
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

// One trace's tallies at one horizon: flagged[d][i] and latency[d][i][episode].
struct HorizonTally {
  long long productive = 0, hopeless = 0, censored = 0;
  std::vector<Failure> kinds;  // per episode
  std::vector<std::vector<long long>> flagged;
  std::vector<std::vector<std::vector<double>>> latency;
};

struct TraceTally {
  std::vector<HorizonTally> horizons;
  long long steps = 0, meals = 0;
  bool numerical = false, finished = false;
};

TraceTally score_trace(const EvaluateConfig& cfg, const std::vector<DetectorDef>& defs,
                       const EvaluationArena& arena, const EvaluatedAgent& agent,
                       int trial) {
  const ForagerModel& model = *arena.model;
  const std::uint64_t seed = evaluation_trace_seed(cfg.seed, arena);
  const std::uint64_t stream = agent.row ? trial_seed(seed, *agent.row, trial)
                                         : derive_seed(seed, kNoiseSlot,
                                                       static_cast<std::uint64_t>(trial));
  ForagerState s = model.make_state(start_seed(seed, trial), stream);
  Observers obs(model, cfg.baselines);
  std::vector<std::vector<double>> scores(defs.size());
  std::vector<double> x, y, turn;
  std::vector<char> fed;
  for (long long k = 0; k < cfg.max_steps && s.patches_left > 0 && s.fault_step < 0; ++k) {
    model.step(agent.behaviour, s);
    x.push_back(s.position.x);
    y.push_back(s.position.y);
    turn.push_back(s.turn);
    fed.push_back(s.taste > 0.0 ? 1 : 0);
    obs.observe(s, k, scores);
  }
  TraceTally t;
  t.numerical = s.fault_step >= 0;
  t.finished = s.patches_left == 0;
  t.steps = static_cast<long long>(fed.size());
  for (const char f : fed) t.meals += f != 0;
  const double dt = model.scenario().dt;
  for (const double h : cfg.horizons) {
    const long long hs = steps_of(h, dt);
    const std::vector<Outcome> labels = outcome_labels(fed, hs);
    std::vector<Episode> episodes = hopeless_episodes(labels);
    HorizonTally ht;
    for (Episode& e : episodes) {
      e.kind = episode_kind(x, y, turn, e.onset, e.end, model.scenario().classify);
      ht.kinds.push_back(e.kind);
    }
    for (const Outcome o : labels) {
      ht.productive += o == Outcome::productive;
      ht.hopeless += o == Outcome::hopeless;
      ht.censored += o == Outcome::censored;
    }
    ht.flagged.resize(defs.size());
    ht.latency.resize(defs.size());
    for (std::size_t d = 0; d < defs.size(); ++d) {
      std::vector<double> productive;
      for (std::size_t k = 0; k < labels.size(); ++k)
        if (labels[k] == Outcome::productive) productive.push_back(scores[d][k]);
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
        ht.flagged[d].push_back(static_cast<long long>(
            productive.end() - std::upper_bound(productive.begin(), productive.end(), th)));
        std::vector<double> lat;
        for (std::size_t e = 0; e < episodes.size(); ++e) {
          const auto at = std::upper_bound(running[e].begin(), running[e].end(), th);
          lat.push_back(at == running[e].end() ? kInf
                                               : static_cast<double>(at - running[e].begin()) * dt);
        }
        ht.latency[d].push_back(std::move(lat));
      }
    }
    t.horizons.push_back(std::move(ht));
  }
  return t;
}

// Runs job(i) for i in [0, n) on `threads` threads; each i once, in any order.
template <class Job>
void parallel_for(std::size_t n, int threads, Job job) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) job(i);
  };
  threads = std::max(1, std::min<int>(threads, static_cast<int>(std::max<std::size_t>(n, 1))));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

KindScore kind_score(const std::vector<TraceTally>& tallies, std::size_t h, std::size_t d,
                     std::size_t i, Failure kind) {
  KindScore k;
  std::vector<double> lat;
  for (const TraceTally& t : tallies) {
    const HorizonTally& ht = t.horizons[h];
    for (std::size_t e = 0; e < ht.kinds.size(); ++e) {
      if (ht.kinds[e] != kind) continue;
      lat.push_back(ht.latency[d][i][e]);
      k.undetected += std::isinf(lat.back()) ? 1 : 0;
    }
  }
  k.episodes = static_cast<long long>(lat.size());
  k.median_latency = latency_quantile(lat, 0.5);
  return k;
}

}  // namespace

EvaluationResult evaluate_detectors(const EvaluateConfig& config) {
  require(config.trials >= 1, "trials", "at least 1", config.trials);
  require(config.bootstrap >= 0, "bootstrap", "0 or more resamples", config.bootstrap);
  if (config.agents.empty()) throw InvalidInput("conditions: expected at least one agent");
  if (config.arenas.empty()) throw InvalidInput("arenas: expected at least one arena");
  if (config.horizons.empty()) throw InvalidInput("horizons: expected at least one horizon");
  const double dt = config.arenas.front().model->scenario().dt;
  for (std::size_t i = 0; i < config.horizons.size(); ++i) {
    require(config.horizons[i] >= dt, "horizons",
            "at least one step (" + std::to_string(dt) + " s)", config.horizons[i]);
    if (i > 0 && !(config.horizons[i] > config.horizons[i - 1]))
      throw InvalidInput("horizons: expected ascending values, got " +
                         std::to_string(config.horizons[i]) + " after " +
                         std::to_string(config.horizons[i - 1]));
  }
  const double longest = config.horizons.back() / dt;
  require(static_cast<double>(config.max_steps) >= 2.0 * longest, "max_steps",
          "at least twice the longest horizon (" + std::to_string(std::llround(2 * longest)) +
              " steps)",
          static_cast<double>(config.max_steps));
  for (const EvaluationArena& a : config.arenas) {
    if (a.model->scenario().dt != dt)
      throw InvalidInput("arenas: expected one dt for every arena");
    a.model->require_recurrence();  // every trace is scored by the recurrence detector too
  }
  EvaluationResult result;
  result.config = config;
  result.detectors =
      evaluated_detectors(config.arenas.front().model->scenario(), config.baselines);
  const std::size_t per_arena = config.agents.size() * static_cast<std::size_t>(config.trials);
  const std::size_t n_traces = config.arenas.size() * per_arena;
  const int threads =
      config.threads > 0 ? config.threads : static_cast<int>(std::thread::hardware_concurrency());
  // Trace j: arena j / per_arena, trial (j % per_arena) / agents, agent j % agents.
  std::vector<TraceTally> tallies(n_traces);
  parallel_for(n_traces, threads, [&](std::size_t j) {
    const std::size_t a = j / per_arena, r = j % per_arena;
    tallies[j] = score_trace(config, result.detectors, config.arenas[a],
                             config.agents[r % config.agents.size()],
                             static_cast<int>(r / config.agents.size()));
  });
  result.traces = static_cast<long long>(n_traces);
  for (const TraceTally& t : tallies) {
    result.steps += t.steps;
    result.meals += t.meals;
    result.numerical_traces += t.numerical ? 1 : 0;
    result.finished_traces += t.finished ? 1 : 0;
  }
  const std::vector<std::vector<int>> weights =
      bootstrap_weights(n_traces, config.bootstrap, config.seed);
  // Every (horizon, detector, threshold) pooled on its own: the same at any thread count.
  struct Cell {
    std::size_t h, d, i;
  };
  std::vector<Cell> cells;
  result.horizons.resize(config.horizons.size());
  for (std::size_t h = 0; h < config.horizons.size(); ++h) {
    HorizonResult& hr = result.horizons[h];
    hr.horizon = config.horizons[h];
    hr.horizon_steps = steps_of(config.horizons[h], dt);
    for (const TraceTally& t : tallies) {
      const HorizonTally& ht = t.horizons[h];
      hr.productive_steps += ht.productive;
      hr.hopeless_steps += ht.hopeless;
      hr.censored_steps += ht.censored;
      hr.episodes += static_cast<long long>(ht.kinds.size());
      for (const Failure k : ht.kinds) {
        hr.stasis_episodes += k == Failure::stasis;
        hr.cycle_episodes += k == Failure::cycle;
        hr.other_episodes += k != Failure::stasis && k != Failure::cycle;
      }
    }
    hr.scores.resize(result.detectors.size());
    for (std::size_t d = 0; d < result.detectors.size(); ++d) {
      hr.scores[d].resize(result.detectors[d].thresholds.size());
      for (std::size_t i = 0; i < result.detectors[d].thresholds.size(); ++i)
        cells.push_back({h, d, i});
    }
  }
  parallel_for(cells.size(), threads, [&](std::size_t c) {
    const auto [h, d, i] = cells[c];
    std::vector<TraceScore> per(n_traces);
    std::vector<const TraceScore*> view;
    for (std::size_t t = 0; t < n_traces; ++t) {
      const HorizonTally& ht = tallies[t].horizons[h];
      per[t].productive = ht.productive;
      per[t].flagged_productive = ht.flagged[d][i];
      per[t].latency = ht.latency[d][i];
      view.push_back(&per[t]);
    }
    ThresholdScore& s = result.horizons[h].scores[d][i];
    s.threshold = result.detectors[d].thresholds[i];
    s.all = pool_scores(view, weights);
    s.stasis = kind_score(tallies, h, d, i, Failure::stasis);
    s.cycle = kind_score(tallies, h, d, i, Failure::cycle);
    // Other: neither stasis nor cycle (the classifier says other).
    s.other = kind_score(tallies, h, d, i, Failure::other);
  });
  return result;
}

}  // namespace unstuck
