#include "unstuck/trial.hpp"

#include "fixed_point.hpp"

#include <algorithm>
#include <bit>
#include <string_view>
#include <type_traits>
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
  const BasicStrategyState<AgentFieldTypes>& st = state.strategy;
  r.rungs = {st.fired_clear, st.fired_spin, st.fired_wait, st.fired_backup};
  r.rung_failures = st.rung_failures;
  r.gave_up = st.gave_up;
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

namespace unstuck {

namespace {

template <class T>
std::uint64_t field_bits(const T& v) {
  if constexpr (std::is_same_v<T, bool>)
    return v ? 1 : 0;
  else if constexpr (std::is_same_v<T, double>)
    return std::bit_cast<std::uint64_t>(v);
  else
    return static_cast<std::uint64_t>(v);
}

}  // namespace

void FixedPointKey::take(ForagerState& s) {
  bits_.clear();  // keeps its capacity: no allocation after the first take
  ForagerState::for_each_field(
      [this](Field field, const auto& v) {
        if (field.kind == FieldKind::state) bits_.push_back(field_bits(v));
      },
      s);
}

bool FixedPointKey::matches(ForagerState& s) const {
  std::size_t i = 0;  // key words compared
  bool same = true;
  ForagerState::for_each_field(
      [&](Field field, const auto& v) {
        if (same && field.kind == FieldKind::state)
          same = i < bits_.size() && bits_[i++] == field_bits(v);
      },
      s);
  return same && i == bits_.size();
}

void advance_trial(const ForagerModel& model, Condition condition, ForagerState& s,
                   long long max_steps, FailureClassifier& classifier, StepObserver observer) {
  if (condition.def().gate_recurrence) model.require_recurrence();
  const long long watch_from = max_steps - model.scenario().classify.window_steps;
  const auto running = [&] { return s.step < max_steps && s.patches_left > 0 && s.fault_step < 0; };
  const auto looked_at = [&] {
    if (observer.call != nullptr) observer.call(observer.context, s);
    if (s.step > watch_from) classifier.observe(s.position, s.turn);
  };
  // Only a condition with no random draws and a shut gate can reach a fixed point.
  const bool may_fix = condition.deterministic();
  FixedPointKey key;
  bool still = false;  // the last step left the pose with the same bits
  while (running()) {
    const bool check = may_fix && still;
    if (check) key.take(s);
    const Vec2 p0 = s.position;
    const double h0 = s.heading;
    model.step(condition, s);
    looked_at();
    if (check && running() && key.matches(s)) break;  // a fixed point: every step from here alike
    still = std::bit_cast<std::uint64_t>(p0.x) == std::bit_cast<std::uint64_t>(s.position.x) &&
            std::bit_cast<std::uint64_t>(p0.y) == std::bit_cast<std::uint64_t>(s.position.y) &&
            std::bit_cast<std::uint64_t>(h0) == std::bit_cast<std::uint64_t>(s.heading);
  }
  // At the fixed point: the steps up to the next one the observer or the classifier looks at, in
  // one stretch each.
  while (running()) {
    long long until = std::min<long long>(max_steps, std::max<long long>(watch_from, s.step));
    if (observer.every > 0)
      until = std::min<long long>(until, (s.step / observer.every + 1) * observer.every - 1);
    if (until > s.step) {
      repeat_fixed_point(model, s, until - s.step);
      continue;
    }
    repeat_fixed_point(model, s, 1);
    looked_at();
  }
}

}  // namespace unstuck
