// One trial of the foraging task: from a seeded start until all food is eaten or a step limit,
// with the failure of an unfinished trial classified from its last steps.
#pragma once

#include <cstdint>
#include <string_view>

#include "unstuck/forager.hpp"

namespace unstuck {

/// Why a trial did not find all food.
enum class Failure {
  none,       ///< found all food
  stasis,     ///< stuck in place
  cycle,      ///< looping: confined to a small region while turning round and round
  other,      ///< neither (e.g. still searching)
  numerical,  ///< the state became non-finite
};
std::string_view failure_name(Failure f);  ///< "", "stasis", "cycle", "other", "numerical"

/// Classifies a path from the poses of its last steps: stasis if it stays within a box
/// `stuck_extent` wide; cycle if it stays within `loop_extent` while its heading turns at least
/// `loop_turns` full turns in one direction; otherwise other.
class FailureClassifier {
 public:
  explicit FailureClassifier(const ClassifyParams& params) : params_(params) {}
  /// Adds one step's position and heading change [rad].
  void observe(Vec2 position, double turn);
  Failure classify() const;
  long long samples() const { return samples_; }

 private:
  ClassifyParams params_;
  long long samples_ = 0;
  double x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0;
  double net_turn_ = 0.0;
};

struct TrialResult {
  std::uint64_t seed = 0;
  bool found_all = false;
  long long steps = 0;  ///< steps simulated: to the last patch eaten, or the limit
  int patches_eaten = 0;
  Failure failure = Failure::none;
  long long fault_step = -1;  ///< with Failure::numerical, the first non-finite step
  friend bool operator==(const TrialResult&, const TrialResult&) = default;
};

/// An observer that sees nothing; run_trial's default.
struct NoObserver {
  void operator()(const ForagerState&) const {}
};

/// Runs a trial from `state` (fresh from model.make_state) until all food is eaten, the state
/// goes non-finite, or max_steps. observe(const ForagerState&) is called after every step.
template <class Observer = NoObserver>
TrialResult run_trial(const ForagerModel& model, Condition condition, ForagerState& state,
                      long long max_steps, Observer&& observe = {}) {
  FailureClassifier classifier(model.scenario().classify);
  const long long watch_from = max_steps - model.scenario().classify.window_steps;
  const int patches = state.patches_left;
  while (state.step < max_steps && state.patches_left > 0 && state.fault_step < 0) {
    model.step(condition, state);
    observe(static_cast<const ForagerState&>(state));
    if (state.step > watch_from) classifier.observe(state.position, state.turn);
  }
  TrialResult r;
  r.steps = state.step;
  r.patches_eaten = patches - state.patches_left;
  r.found_all = state.patches_left == 0;
  if (state.fault_step >= 0) {
    r.failure = Failure::numerical;
    r.fault_step = state.fault_step;
    r.found_all = false;
  } else if (!r.found_all) {
    r.failure = classifier.classify();
  }
  return r;
}

/// A trial of `condition` from the start drawn by seed.
TrialResult run_trial(const ForagerModel& model, Condition condition, std::uint64_t seed,
                      long long max_steps);

}  // namespace unstuck
