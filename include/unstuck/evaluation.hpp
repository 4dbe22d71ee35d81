// `unstuck evaluate`: how fast and how falsely each stuck or loop detector fires. Agents that do
// not escape (the chemotaxis circuit alone, and with motor noise) are run on arenas of every
// family, and every detector observes their traces (observing never changes a trajectory), so a
// trace shows what happens when no alarm is acted on. Each step is labelled by its outcome on
// that trace: productive if the agent eats within a horizon H after it, hopeless if it does not,
// censored if the trace ends first. Each detector is scored over a sweep of its threshold: the
// latency from the onset of a hopeless episode, the share of episodes missed and the share of
// productive steps flagged, with bootstrap intervals over traces; hopeless episodes are broken
// down by kind by the failure classifier. docs/detectors.md gives the rules, the baselines'
// sources and the results. Pure computation: detectors.json is written by the I/O library
// (src/app/evaluation_json.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "unstuck/arena_families.hpp"
#include "unstuck/conditions.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/scale.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {

// ---------------------------------------------------------------------------------------------
// Windowed path labels (stuck, looping, productive over windows of poses). The evaluation's
// labels are the outcome labels below; these remain for choosing productive stretches of a path
// (the detector fit's test does).

enum class StepLabel : std::uint8_t { productive, stuck, looping };

/// A window is `window` consecutive poses. A window with no meal whose path stays in a box at
/// most stuck_extent wide is stuck; one with no meal, not stuck, whose box is at most
/// loop_extent wide while the heading turns at least loop_turns times net (one way) is looping.
/// A step is stuck if some stuck window covers it, else looping if some looping window does,
/// else productive.
struct LabelParams {
  long long window = 1000;    ///< poses per window (100 s at dt 0.1 s), >= 2
  double stuck_extent = 4.0;  ///< [u]: one body diameter, the failure classifier's stuck box
  double loop_extent = 40.0;  ///< [u]
  double loop_turns = 3.0;    ///< net turns of the heading within the window
};

/// The labels of a path of n poses: x, y, the heading change of each step (turn[k] is the
/// change into pose k) and whether the agent was eating at each pose. All of one length.
std::vector<StepLabel> label_path(const std::vector<double>& x, const std::vector<double>& y,
                                  const std::vector<double>& turn, const std::vector<char>& fed,
                                  const LabelParams& p);

// ---------------------------------------------------------------------------------------------
// Outcome labels.

enum class Outcome : std::uint8_t {
  productive,  ///< the agent eats within the horizon after this step
  hopeless,    ///< it does not, and the trace runs on for the whole horizon
  censored,    ///< it does not before the trace ends, which comes within the horizon
};

/// The outcome of each step of a trace of n steps, fed[k] whether the agent eats at step k:
/// step k is productive if fed[m] for some m in (k, k + horizon], else hopeless if
/// k + horizon <= n − 1 (the trace shows the whole horizon), else censored. horizon >= 1 steps.
/// Reads nothing but the meals: no pose, no box, no detector.
std::vector<Outcome> outcome_labels(const std::vector<char>& fed, long long horizon);

/// A hopeless episode: a maximal run [onset, end) of hopeless steps, and its kind.
struct Episode {
  long long onset = 0, end = 0;
  Failure kind = Failure::other;  ///< stasis, cycle or other: the failure classifier's verdict
};

/// The maximal hopeless runs of `labels`, each of kind Failure::other.
std::vector<Episode> hopeless_episodes(const std::vector<Outcome>& labels);

/// The failure classifier (FailureClassifier, with `params`) on the last
/// min(params.window_steps, end − onset) poses of the episode [onset, end) of a path: x, y and
/// the heading change into each pose. Failure::stasis, cycle or other.
Failure episode_kind(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& turn, long long onset, long long end,
                     const ClassifyParams& params);

// ---------------------------------------------------------------------------------------------
// Scores.

/// The seconds from each episode's onset to the first step in it whose score exceeds
/// `threshold` (infinity: none does). score[k] is the score after step k; dt [s] a step.
std::vector<double> episode_latencies(const std::vector<double>& score,
                                      const std::vector<Episode>& episodes, double threshold,
                                      double dt);

/// Nearest-rank quantile q in (0, 1] of latencies (infinity for episodes never detected);
/// infinity if it falls on one; NaN if there are none.
double latency_quantile(std::vector<double> latencies, double q);

/// One trace's tally for one detector at one threshold and horizon.
struct TraceScore {
  long long productive = 0;          ///< productive steps
  long long flagged_productive = 0;  ///< productive steps flagged
  std::vector<double> latency;       ///< per episode [s], infinity: undetected
};

/// An estimate and its bootstrap interval (NaN: undefined, e.g. no episode; an infinite
/// latency: undetected).
struct Estimate {
  double value = 0.0, low = 0.0, high = 0.0;
};

/// The pooled scores of a set of traces, with percentile bootstrap intervals over traces.
struct PooledScore {
  long long episodes = 0, undetected = 0, productive = 0, flagged_productive = 0;
  Estimate false_alarm_rate;  ///< flagged productive steps / productive steps
  Estimate miss_rate;         ///< undetected episodes / episodes
  Estimate median_latency;    ///< [s], nearest rank, the undetected counted as infinitely late
  Estimate p90_latency;       ///< [s], likewise
};

/// The trace multiplicities of `resamples` bootstrap resamples of n traces (each n draws with
/// replacement), resample b drawn from its own stream seeded with derive_seed(seed, slot, b):
/// the same at any thread count or order. [b][trace].
std::vector<std::vector<int>> bootstrap_weights(std::size_t traces, int resamples,
                                                std::uint64_t seed);

/// Pools `traces` (one TraceScore each) and puts a `level` (0.95) percentile interval on each
/// statistic from the resamples `weights` (bootstrap_weights; none: each interval is the
/// estimate itself).
PooledScore pool_scores(const std::vector<const TraceScore*>& traces,
                        const std::vector<std::vector<int>>& weights, double level = 0.95);

/// A detector under test: its score per step, flagged where score > threshold.
struct DetectorDef {
  std::string name;    ///< "stasis", "nav2-progress", ...
  std::string score;   ///< what the score is, with units
  std::string source;  ///< where its rule comes from
  double default_threshold = 0.0;
  std::string default_note;        ///< why that default
  std::vector<double> thresholds;  ///< the sweep, ascending, with the default in it
  bool seconds = false;            ///< a time-out (score in seconds) rather than a level in [0, 1]
};

/// The constants of the baselines, their sources' lengths in arena units (scale.hpp).
struct BaselineParams {
  double nav2_radius = metres(0.5);         ///< required_movement_radius 0.5 m [u]
  double nav2_allowance = 10.0;             ///< movement_time_allowance [s]
  double move_base_distance = metres(0.5);  ///< oscillation_distance 0.5 m [u]
  double move_base_timeout = 10.0;          ///< [s]; move_base's default 0 switches the check off
  double reward_timeout = 300.0;            ///< [s]
};

/// Nav2's SimpleProgressChecker and move_base's oscillation check on a stream of poses, as
/// docs/detectors.md states their rules: after each pose, the seconds since Nav2's baseline and
/// since move_base's last oscillation reset.
class ProgressTimers {
 public:
  explicit ProgressTimers(const BaselineParams& b) : b_(b) {}
  struct Elapsed {
    double nav2 = 0.0, move_base = 0.0;
  };
  /// The pose at time `now` [s]; the first call is the first pose.
  Elapsed observe(Vec2 pose, double now);

 private:
  BaselineParams b_;
  Vec2 nav2_pose_{}, mb_pose_{};
  double nav2_time_ = 0.0, mb_time_ = 0.0;
  bool started_ = false;
};

/// The detectors evaluate scores, in the order every output lists them.
std::vector<DetectorDef> evaluated_detectors(const Scenario& scenario, const BaselineParams& b);

/// An agent whose traces evaluate scores: a behaviour the step runs, and whether it is a row of
/// the condition table (whose trial streams it then uses).
struct EvaluatedAgent {
  std::string name;  ///< "reactive", "reactive+noise", or a table row's name
  ConditionDef behaviour;
  std::optional<Condition> row;  ///< the table row, if it is one
  /// No injection, no gate, no strategy: nothing an alarm would change acts on its path, so its
  /// trace shows what happens without one.
  bool observer() const;
};

/// The default agents: the chemotaxis circuit alone (the table's reactive row) and the same
/// circuit with the stasis+noise row's ungated motor noise (conditions.noise_amplitude into LM
/// and RM), so that paths from one start vary.
std::vector<EvaluatedAgent> observer_agents();
/// The agent named `name`: "reactive+noise", or any row of the condition table.
std::optional<EvaluatedAgent> parse_evaluated_agent(std::string_view name);
/// "reactive+noise" and the table's names, for messages.
std::string evaluated_agent_choices();

/// One arena the traces run on (the model outlives the evaluation).
struct EvaluationArena {
  ArenaFamily family = ArenaFamily::paper;
  std::uint64_t seed = 0;  ///< the arena's seed (`unstuck arena --family --seed`), 0 for paper
  const ForagerModel* model = nullptr;
};

/// The experiment seed of an arena's traces, from the evaluation's seed, the arena's family and
/// its seed (so that an arena's traces do not depend on which other arenas run): trial K of
/// every agent starts from start_seed(this, K) (ExperimentConfig's shared starts), so the
/// agents are paired.
std::uint64_t evaluation_trace_seed(std::uint64_t seed, const EvaluationArena& arena);

struct EvaluateConfig {
  std::vector<EvaluatedAgent> agents;  ///< the agents whose traces are scored, >= 1
  std::vector<EvaluationArena> arenas;  ///< >= 1
  int trials = 8;                       ///< per agent and arena, >= 1
  std::uint64_t seed = 1;
  long long max_steps = 50000;  ///< per trace, >= 2 × the longest horizon
  /// The outcome horizons H [s], ascending, each at least one step.
  std::vector<double> horizons = {60.0, 300.0, 1000.0};
  int bootstrap = 1000;  ///< resamples of the traces for the intervals, >= 0 (0: none)
  int threads = 0;       ///< 0: all hardware threads
  BaselineParams baselines;
};

/// Scores of episodes of one kind (point estimates).
struct KindScore {
  long long episodes = 0, undetected = 0;
  double median_latency = 0.0;  ///< [s]; NaN with no episode
};

/// One detector at one threshold and horizon.
struct ThresholdScore {
  double threshold = 0.0;
  PooledScore all;
  KindScore stasis, cycle, other;  ///< the episodes by the failure classifier's kind
};

struct HorizonResult {
  double horizon = 0.0;  ///< [s]
  long long horizon_steps = 0;
  long long productive_steps = 0, hopeless_steps = 0, censored_steps = 0;
  long long episodes = 0, stasis_episodes = 0, cycle_episodes = 0, other_episodes = 0;
  std::vector<std::vector<ThresholdScore>> scores;  ///< [detector][threshold]
};

struct EvaluationResult {
  EvaluateConfig config;
  std::vector<DetectorDef> detectors;
  std::vector<HorizonResult> horizons;  ///< one per config.horizons
  long long traces = 0, steps = 0;
  long long meals = 0;  ///< steps at which an agent ate, over all traces
  /// Traces a numerical fault cut short (a non-finite state: labelled and scored up to it).
  long long numerical_traces = 0;
  /// Traces that ended by eating all food.
  long long finished_traces = 0;
};

/// Runs the traces (for each arena, agent and trial K < trials: the start of trial K of
/// evaluation_trace_seed(seed, arena), the agent's own stream), labels them by outcome at each
/// horizon, and scores every detector with bootstrap intervals over traces, on config.threads
/// threads (the result is the same at any count). Throws InvalidInput naming the field of an
/// invalid config.
EvaluationResult evaluate_detectors(const EvaluateConfig& config);

}  // namespace unstuck
