// A strategy's time constant in steps, outside the lane code so that a test can hold it to
// std::llround: the step calls it with the scenario's constants on every step.
#pragma once

#include <cstdint>

namespace unstuck {

/// A time in steps (nearest, halves away from zero, at least 1): the strategies' constants are
/// in seconds. std::llround's value written inline, without its library call on every step: the
/// truncation is exact below 2^63, and so is x − trunc(x) (every double of magnitude 2^52 or
/// more is an integer). The constants are checked finite and positive when a scenario loads; a
/// quotient of 2^60 steps or more (or an infinite one) is 2^60, beyond any run's step limit
/// (where llround's value is unspecified).
inline std::int64_t strategy_steps(double seconds, double dt) {
  constexpr std::int64_t never = std::int64_t{1} << 60;
  const double x = seconds / dt;
  if (!(x < static_cast<double>(never))) return never;
  if (!(x > 1.0)) return 1;
  const auto whole = static_cast<std::int64_t>(x);
  return whole + (x - static_cast<double>(whole) >= 0.5 ? 1 : 0);
}

}  // namespace unstuck
