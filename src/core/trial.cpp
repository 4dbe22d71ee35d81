#include "unstuck/trial.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace unstuck {

std::string_view failure_name(Failure f) {
  switch (f) {
    case Failure::none: return "";
    case Failure::stasis: return "stasis";
    case Failure::cycle: return "cycle";
    case Failure::other: return "other";
    case Failure::numerical: return "numerical";
  }
  return "?";
}

void FailureClassifier::observe(Vec2 p, double turn) {
  net_turn_ += turn;
  if (samples_ == 0) {
    x0_ = x1_ = p.x;
    y0_ = y1_ = p.y;
    first_ = p;
  } else {
    // Kept in [-pi, pi] as it goes (a step turns far less than pi), so that a pinned agent's
    // last 20,000 steps cost no remainder() each; a non-finite turn becomes NaN, never a hang.
    heading_ += turn;
    if (!(std::abs(heading_) <= std::numbers::pi))
      heading_ = std::remainder(heading_, 2 * std::numbers::pi);
  }
  x0_ = std::min(x0_, p.x);
  x1_ = std::max(x1_, p.x);
  y0_ = std::min(y0_, p.y);
  y1_ = std::max(y1_, p.y);
  // A return is an entry into the first pose's neighbourhood, counted once per pass. The heading
  // matters: a figure of eight crosses its middle twice a period, once each way.
  const Vec2 d = p - first_;
  const double r = params_.return_radius;
  const bool near =
      d.x * d.x + d.y * d.y <= r * r && std::abs(heading_) <= params_.return_heading;
  if (near && !near_first_) ++returns_;
  near_first_ = near;
  ++samples_;
}

double FailureClassifier::extent() const {
  return std::max(x1_ - x0_, y1_ - y0_);
}

double FailureClassifier::turns() const {
  return std::abs(net_turn_) / (2 * std::numbers::pi);
}

Failure FailureClassifier::classify() const {
  if (samples_ == 0) return Failure::other;
  const double box = extent();
  if (box <= params_.stuck_extent) return Failure::stasis;
  if (box <= params_.loop_extent &&
      (turns() >= params_.loop_turns || returns_ >= params_.loop_returns))
    return Failure::cycle;
  return Failure::other;
}

TrialResult trial_result(const ForagerState& state, int patches,
                         const FailureClassifier& classifier) {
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

TrialResult run_trial(const ForagerModel& model, Condition condition, std::uint64_t seed,
                      long long max_steps) {
  ForagerState state = model.make_state(seed);
  TrialResult r = run_trial(model, condition, state, max_steps);
  r.seed = seed;
  return r;
}

}  // namespace unstuck
