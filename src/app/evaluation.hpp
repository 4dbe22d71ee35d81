// `unstuck evaluate`: how fast and how falsely each stuck or loop detector fires. Forager trials
// are labelled step by step from the body's path alone (productive, stuck, looping: no detector
// under test is consulted), every detector runs as an observer on the same traces (observing
// never changes a trajectory), and each is scored over a sweep of its threshold: the latency
// from the onset of a stuck or looping episode, and the share of productive time it flags.
// docs/detectors.md gives the rules, the baselines' sources and the results.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "unstuck/conditions.hpp"
#include "unstuck/forager.hpp"

namespace unstuck {

enum class StepLabel : std::uint8_t { productive, stuck, looping };

/// The labelling rule. A window is `window` consecutive poses. A window with no meal whose path
/// stays in a box at most stuck_extent wide is stuck; one with no meal, not stuck, whose box is
/// at most loop_extent wide while the heading turns at least loop_turns times net (one way) is
/// looping. A step is stuck if some stuck window covers it, else looping if some looping window
/// does, else productive.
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

/// A maximal run of stuck (or looping) steps [onset, end).
struct Episode {
  long long onset = 0, end = 0;
  StepLabel kind = StepLabel::stuck;
};
std::vector<Episode> episodes_of(const std::vector<StepLabel>& labels);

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

/// The constants of the baselines, in the forager's units (docs/detectors.md maps them).
struct BaselineParams {
  double nav2_radius = 4.0;         ///< required_movement_radius 0.5 m -> one body diameter [u]
  double nav2_allowance = 10.0;     ///< movement_time_allowance [s]
  double move_base_distance = 4.0;  ///< oscillation_distance 0.5 m -> one body diameter [u]
  double move_base_timeout = 10.0;  ///< [s]; move_base's default 0 switches the check off
  double reward_timeout = 300.0;    ///< [s]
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

struct EvaluateConfig {
  std::vector<Condition> conditions;  ///< the agents whose traces are scored
  int trials = 10;                    ///< per condition, >= 1
  std::uint64_t seed = 1;
  long long max_steps = 20000;  ///< per trace, >= window
  int threads = 0;              ///< 0: all hardware threads
  LabelParams labels;
  BaselineParams baselines;
};

/// One detector's result at one threshold.
struct ThresholdResult {
  double threshold = 0.0;
  long long flagged_productive = 0;  ///< productive steps flagged
  /// Per episode, the seconds from its onset to the first flagged step in it (infinity: never).
  std::vector<double> stuck_latency, looping_latency;
};

struct EvaluationResult {
  EvaluateConfig config;
  std::vector<DetectorDef> detectors;
  std::vector<std::vector<ThresholdResult>> results;  ///< [detector][threshold]
  long long productive_steps = 0, stuck_steps = 0, looping_steps = 0;
  long long stuck_episodes = 0, looping_episodes = 0;
  long long traces = 0;
  /// Traces a numerical fault cut short (a non-finite state: labelled and scored up to it).
  long long numerical_traces = 0;
};

/// Runs the traces (trials of each condition from trial_seed(seed, condition, trial), as
/// reproduce's with independent starts), labels them and scores every detector. Throws
/// InvalidInput naming the field of an invalid config.
EvaluationResult evaluate_detectors(const ForagerModel& model, const EvaluateConfig& config);

/// Nearest-rank quantile q in (0, 1] of latencies (infinity for episodes never detected);
/// infinity if it falls on one.
double latency_quantile(std::vector<double> latencies, double q);

/// detectors.json: the configuration, the labels' counts and every detector's sweep.
nlohmann::ordered_json evaluation_to_json(const EvaluationResult& r, const std::string& command);

}  // namespace unstuck
