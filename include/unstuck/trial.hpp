// One trial of the foraging task: from a seeded start until all food is eaten or a step limit,
// with the failure of an unfinished trial classified from its last steps.
#pragma once

#include <algorithm>
#include <array>
#include <concepts>
#include <cstdint>
#include <string_view>
#include <type_traits>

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
/// `loop_turns` full turns in one direction, or while it comes back `loop_returns` times to the
/// pose it began with (within `return_radius` and `return_heading`: a closed orbit whose turns
/// cancel, such as a figure of eight round two patches); otherwise other.
class FailureClassifier {
 public:
  explicit FailureClassifier(const ClassifyParams& params) : params_(params) {}
  /// Adds one step's position and heading change [rad].
  void observe(Vec2 position, double turn);
  Failure classify() const;
  long long samples() const { return samples_; }
  /// Times the path came back to its first pose (entered its neighbourhood from outside).
  long long returns() const { return returns_; }
  /// Width [u] of the smallest axis-aligned box holding the path (0 before any sample).
  double extent() const;
  /// Net full turns of the heading, either direction.
  double turns() const;

 private:
  ClassifyParams params_;
  long long samples_ = 0;
  double x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0;
  double net_turn_ = 0.0;
  Vec2 first_{};                 // the first pose's position; its heading is 0 in heading_
  double heading_ = 0.0;         // heading relative to the first pose's, in [-pi, pi]
  bool near_first_ = true;       // within the return neighbourhood at the last sample
  long long returns_ = 0;
};

struct TrialResult {
  std::uint64_t seed = 0;
  bool found_all = false;
  long long steps = 0;  ///< steps simulated: to the last patch eaten, or the limit
  int patches_eaten = 0;
  Failure failure = Failure::none;
  long long fault_step = -1;  ///< with Failure::numerical, the first non-finite step
  /// progress-recovery's rungs started in the trial (clear, spin, wait, back up), the rungs
  /// that failed (a blocked back-up) and the times its retries ran out; 0 for other conditions.
  std::array<long long, 4> rungs{};
  long long rung_failures = 0;
  long long gave_up = 0;
  friend bool operator==(const TrialResult&, const TrialResult&) = default;
};

/// An observer that sees nothing; run_trial's default.
struct NoObserver {
  static constexpr long long kEvery = 0;  // never looks (see SparseObserver)
  void operator()(const ForagerState&) const {}
};

/// An observer that looks only at the states whose step is a multiple of its kEvery (0: at
/// none), and ignores the others. advance_trial may then skip calling it for those others,
/// which lets a reactive trial at its fixed point run its steps in long stretches.
template <class O>
concept SparseObserver = requires {
  { std::remove_cvref_t<O>::kEvery } -> std::convertible_to<long long>;
};

/// An observer of a trial's states, type-erased: call(context, state) after a step; `every` as
/// SparseObserver's kEvery (1: every step, 0: none).
struct StepObserver {
  long long every = 0;
  void* context = nullptr;
  void (*call)(void*, const ForagerState&) = nullptr;
};

/// Steps a trial on from `state` until all food is eaten, the state goes non-finite, or
/// max_steps, feeding `classifier` the steps of the last ClassifyParams::window_steps before the
/// limit and calling the observer after every step it looks at. A trial whose condition draws no
/// random numbers and keeps its gate shut (reactive) that reaches a fixed point (a step that left
/// every part of the state a step reads with the same bits: an agent pinned against a barrier
/// whose network has settled) takes every later step as what it is, the detectors observing the
/// same sample again, in stretches between the steps an observer or the classifier looks at: the
/// same bits as stepping, which makes a pinned trial of 10^6 steps cheap.
void advance_trial(const ForagerModel& model, Condition condition, ForagerState& state,
                   long long max_steps, FailureClassifier& classifier, StepObserver observer);

/// The same with any observer, observe(const ForagerState&).
template <class Observer = NoObserver>
void advance_trial(const ForagerModel& model, Condition condition, ForagerState& state,
                   long long max_steps, FailureClassifier& classifier, Observer&& observe = {}) {
  using O = std::remove_cvref_t<Observer>;
  StepObserver erased;
  if constexpr (std::is_same_v<O, NoObserver>) {
    erased.every = 0;
  } else {
    if constexpr (SparseObserver<Observer>)
      erased.every = O::kEvery;
    else
      erased.every = 1;
    erased.context = const_cast<void*>(static_cast<const void*>(&observe));
    erased.call = [](void* c, const ForagerState& s) { (*static_cast<O*>(c))(s); };
  }
  advance_trial(model, condition, state, max_steps, classifier, erased);
}

/// The result of a trial that started with `patches` patches and ended in `state`, its failure
/// classified from what `classifier` was fed (seed left 0).
TrialResult trial_result(const ForagerState& state, int patches,
                         const FailureClassifier& classifier);

/// Runs a trial from `state` (fresh from model.make_state) until all food is eaten, the state
/// goes non-finite, or max_steps. observe(const ForagerState&) is called after every step.
template <class Observer = NoObserver>
TrialResult run_trial(const ForagerModel& model, Condition condition, ForagerState& state,
                      long long max_steps, Observer&& observe = {}) {
  FailureClassifier classifier(model.scenario().classify);
  const int patches = state.patches_left;
  advance_trial(model, condition, state, max_steps, classifier, observe);
  return trial_result(state, patches, classifier);
}

/// A trial of `condition` from the start drawn by seed.
TrialResult run_trial(const ForagerModel& model, Condition condition, std::uint64_t seed,
                      long long max_steps);

}  // namespace unstuck
