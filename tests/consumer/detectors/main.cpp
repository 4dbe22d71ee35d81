// Feeds the installed detectors a synthetic stream with a known answer: sensors held constant
// with no reward for n steps. Each step after the first raises the stasis level by k2·dt until
// it reaches 1 (spec: ../shared/spec/detectors.md); no sensor event occurs, so the cyclic level
// stays 0; a reward resets stasis to 0. Exit status 0 if every check holds, 1 otherwise.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "unstuck/detectors.hpp"
#include "unstuck/error.hpp"

namespace {

int failures = 0;

void check(bool ok, const char* what, double got, double expected) {
  if (ok) return;
  ++failures;
  std::printf("FAIL %s: got %.17g, expected %.17g\n", what, got, expected);
}

}  // namespace

int main() {
  const unstuck::DetectorParams p;  // the forager's constants
  const double per_step = p.stasis.k2 * p.dt;
  unstuck::StasisDetector stasis(p.stasis, 3, p.dt);
  unstuck::CycleDetector cycle(p.cycle, 3, p.dt);
  const std::vector<double> sample = {0.25, -1.5, 3.0};

  // Before the clamp: after n samples, (n - 1) increments (the first sample only starts it).
  const int n = static_cast<int>(0.5 / per_step);
  double sigma = 0.0, c = 0.0;
  for (int k = 0; k < n; ++k) {
    sigma = stasis.observe(sample, 0.0);
    c = cycle.observe(sample);
  }
  const double expected = (n - 1) * per_step;
  const double first_sigma = sigma;
  check(std::abs(sigma - expected) <= 1e-12, "stasis level before the clamp", sigma, expected);
  check(c == 0.0, "cyclic level of a constant stream", c, 0.0);
  check(unstuck::gate_weight(p.gate, sigma, c) < p.gate.w_max, "gate below w_max",
        unstuck::gate_weight(p.gate, sigma, c), p.gate.w_max);

  // Long enough to reach the clamp: exactly 1, and a fully open gate (exactly w_max).
  for (int k = 0; k < 2 * n + 10; ++k) sigma = stasis.observe(sample, 0.0);
  check(sigma == 1.0, "stasis level after the clamp", sigma, 1.0);
  check(unstuck::gate_weight(p.gate, sigma, 0.0) == p.gate.w_max, "gate at stasis 1",
        unstuck::gate_weight(p.gate, sigma, 0.0), p.gate.w_max);

  // A reward resets stasis.
  sigma = stasis.observe(sample, 1.0);
  check(sigma == 0.0, "stasis level after a reward", sigma, 0.0);

  // Bad constants are refused with the name of the constant.
  unstuck::StasisParams bad = p.stasis;
  bad.k2 = -1.0;
  bool refused = false;
  try {
    unstuck::StasisDetector refuse(bad, 3, p.dt);
  } catch (const unstuck::InvalidInput& e) {
    refused = std::string(e.what()).find("k2") != std::string::npos;
  }
  check(refused, "a negative k2 refused, naming k2", refused, 1);

  std::printf("%s: %d constant samples gave stasis %.17g ((n - 1)·k2·dt = %.17g), cyclic %g\n",
              failures == 0 ? "ok" : "FAILED", n, first_sigma, expected, c);
  return failures == 0 ? 0 : 1;
}
