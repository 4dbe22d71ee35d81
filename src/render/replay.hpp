// Replays: one or more recorded trials as an animated, self-contained HTML page (`unstuck
// view`, docs/viewer.md). A replay draws what was recorded (from a ForagerState observer, or a
// trace CSV); it never simulates. Long trials are thinned where nothing happens and kept step by
// step around every event, so that a 10^6-step trial stays under 5 MB.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "unstuck/conditions.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/trial.hpp"

namespace unstuck::render {

/// The state after one step (index 0: the start), as the page shows it. Position and heading
/// keep the recording's double bits; the levels are drawn only, as floats.
struct ReplaySample {
  long long step = 0;
  double x = 0, y = 0, heading = 0;
  float stasis = 0;  ///< σ
  float level = 0;   ///< the condition's cycle level: c, or r for a recurrence condition
  float gate = 0;    ///< weight of the gated synapses
  float taste = 0;
  std::int32_t patches_left = 0;
  /// What the condition's escape strategy is doing (0: nothing): progress-recovery's action
  /// under way (1 spin, 2 wait, 3 back up), reward-timeout's open window (1), Lévy's walk (1).
  std::int8_t action = 0;
};

/// A patch's size and radius after a step that ate from it (or, with food.regrow_rate, grew it
/// by a hundredth of its first size since the last record, brought it back or made it full).
struct ReplayBite {
  long long step = 0;
  int patch = 0;
  double size = 0, radius = 0;
};

/// A moment that matters, marked on the timelines; its neighbourhood is kept step by step.
struct ReplayMark {
  enum class Kind { meal, gate_open, gate_shut, rung, verdict };
  Kind kind = Kind::meal;
  long long step = 0;
  std::string label;  ///< e.g. "patch 3 eaten up", "gate opens", "spin", "failure: cycle"
};
std::string_view mark_kind_name(ReplayMark::Kind k);  ///< "meal", "gate-open", ...

/// One recorded trial and what the page says about it.
struct ReplayTrial {
  std::string title;                  ///< e.g. "stasis+cyclic, seed 1, trial 0"
  std::string condition;              ///< its name, or "" for a trace of unknown condition
  std::uint32_t colour = 0;           ///< the condition's colour 0xRRGGBB
  bool recurrence = false;            ///< the level is r (the recurrence detector's), else c
  std::vector<ReplaySample> samples;  ///< every step, consecutive
  std::vector<ReplayBite> bites;      ///< in step order; none from a trace (it has no sizes)
  std::vector<ReplayMark> marks;      ///< in step order (find_marks)
  std::string outcome;                ///< plain text: found all / failure and steps
  long long window_from = -1;         ///< first step the failure classifier looked at, or −1
  std::string run_command;            ///< `unstuck run ...` that replays it, or ""
};

/// Observer for advance_trial: records every step of one trial into a ReplayTrial.
class ReplayRecorder {
 public:
  ReplayRecorder(const ForagerModel& model, Condition condition, const ForagerState& start);
  void operator()(const ForagerState& state);
  void reserve(std::size_t steps) { trial_.samples.reserve(steps); }
  ReplayTrial take() { return std::move(trial_); }

 private:
  void add(const ForagerState& s);
  ForagerModel::Wiring wiring_;
  Condition condition_;
  ReplayTrial trial_;
  std::vector<double> last_size_;
  std::vector<double> full_size_;  // each patch's first size: regrowth is recorded in steps of
                                   // a hundredth of it
  std::vector<bool> last_eaten_;
};

/// Runs trial `trial` of `condition` (experiment seed `seed`, start poses `starts`) for at most
/// `max_steps`, as `unstuck run` and the experiment run it, recording every step: its replay
/// with its marks (find_marks), the failure classifier's verdict, its outcome and the
/// `unstuck run` that replays it, `run_flags` (e.g. " --scenario FILE") added to that. `also`,
/// if it has a call, sees every step's state after the replay's recorder (a path recorder: the
/// figure and the replay of one trial from one run).
ReplayTrial record_replay(const ForagerModel& model, Condition condition, std::uint64_t seed,
                          int trial, Starts starts, long long max_steps,
                          const std::string& run_flags = "", StepObserver also = {});

/// The `unstuck view` command that writes the replay of that trial to `out`, `flags` (e.g.
/// " --scenario scenario.toml") added: what a report prints beside a trial's figure.
std::string view_command(Condition condition, std::uint64_t seed, int trial, Starts starts,
                         long long max_steps, const std::string& flags, const std::string& out);

/// A word as a shell reads it back: itself if plain, else single-quoted.
std::string shell_word(const std::string& word);

/// Adds the marks every page shows, found from the samples: meals (patches_left drops), the gate
/// opening and shutting (crossing 5 % of w_max, where the path figures change colour: Driver)
/// and a strategy's rungs (action becomes non-zero). Keeps marks already there (a verdict).
void find_marks(ReplayTrial& trial, double w_max);

/// Which samples a page keeps: every step within `window` steps of a mark, every step of a meal
/// (taste > 0, so patches shrink smoothly), the first and last, and elsewhere the steps that are
/// multiples of `stride`. thin_samples picks the smallest power-of-two stride (and, should the
/// windows alone be too many, a narrower window) that keeps at most `budget` samples.
struct Thinning {
  long long window = 0;
  long long stride = 1;
  std::vector<std::size_t> kept;  ///< indices into samples, ascending
};
inline constexpr long long kReplayWindow = 100;            ///< steps kept each side of a mark
inline constexpr std::size_t kReplaySampleBudget = 60000;  ///< samples per page, all trials
Thinning thin_samples(const ReplayTrial& trial, std::size_t budget,
                      long long window = kReplayWindow);

struct ReplayPage {
  std::string title;
  std::string command;  ///< the command line that made the page
  std::string scenario_label;
  const Scenario* scenario = nullptr;
  std::vector<ReplayTrial> trials;  ///< side by side, in sync (one for a single replay)
  std::size_t budget = kReplaySampleBudget;
};

/// The whole page: the scenario's arena, the trials' thinned samples (base64 columns), the
/// player's script and style, inline. No network, no external file.
std::string replay_html(const ReplayPage& page);

}  // namespace unstuck::render
