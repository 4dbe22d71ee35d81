// A time in steps, as the strategies' constants and the evaluation's horizons are turned into
// steps: outside the lane code so that a test can hold it to std::llround, since the step calls
// it with the scenario's constants on every step.
#pragma once

#include <cstdint>

namespace unstuck {

/// A time in steps (nearest, halves away from zero, at least 1): std::llround's value written
/// inline, without its library call on every step. The truncation is exact below 2^63, and so
/// is x − trunc(x) (every double of magnitude 2^52 or more is an integer). The times are
/// checked positive where they are read; a quotient of 2^60 steps or more (or an infinite one)
/// is 2^60, beyond any run's step limit (where llround's value is unspecified).
inline std::int64_t steps_of(double seconds, double dt) {
  constexpr std::int64_t never = std::int64_t{1} << 60;
  const double x = seconds / dt;
  if (!(x < static_cast<double>(never))) return never;
  if (!(x > 1.0)) return 1;
  const auto whole = static_cast<std::int64_t>(x);
  return whole + (x - static_cast<double>(whole) >= 0.5 ? 1 : 0);
}

}  // namespace unstuck
