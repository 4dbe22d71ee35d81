// ForagerModel::step: the width-1 instance of lanes/step.inl, on one agent's ForagerState.
#include "lanes/prelude.hpp"

#include <cstring>

#include "fixed_point.hpp"
#define UNSTUCK_LANES_ISA 0

namespace unstuck {
namespace lanes_scalar {
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/ctrnn.inl"
#include "lanes/motion.inl"
#include "lanes/step.inl"
}  // namespace lanes_scalar

void ForagerModel::step(Condition condition, ForagerState& state) const {
  lanes_scalar::step_lanes<1>(*this, condition_lanes(condition), state, -1, nullptr);
}

}  // namespace unstuck

namespace unstuck {

void repeat_fixed_point(const ForagerModel& model, ForagerState& s, long long count) {
  const ForagerModel::Wiring& w = model.wiring();
  const DetectorParams& dp = model.scenario().detectors;
  const double watched[3] = {s.network.rate[w.lsi], s.network.rate[w.rsi], s.network.rate[w.ts]};
  const auto three = std::integral_constant<std::size_t, 3>{};
  // A sample seen again gives σ a function of σ alone, and (crossing no threshold) τ and c
  // functions of themselves: once an update changes no bit, no later one does but the clock's.
  // Stopping there matters beyond speed: a threshold decaying towards a zero input stalls among
  // the subnormal numbers, where every further update is slow arithmetic.
  bool stasis_settled = false, cycle_settled = false;
  for (long long k = 0; k < count; ++k) {
    if (!stasis_settled) {
      const double sigma = s.stasis.sigma, rate = s.stasis.rate;
      const bool repeat = s.stasis.started != 0 &&
                          std::memcmp(s.stasis.previous, watched, sizeof watched) == 0;
      lanes_scalar::stasis_update<1>(dp.stasis, dp.dt, s.stasis.previous, s.stasis.sigma,
                                     s.stasis.rate, s.stasis.started, watched, s.taste, -1, three);
      stasis_settled = repeat && std::bit_cast<std::uint64_t>(sigma) ==
                                     std::bit_cast<std::uint64_t>(s.stasis.sigma) &&
                       std::bit_cast<std::uint64_t>(rate) == std::bit_cast<std::uint64_t>(s.stasis.rate);
    }
    if (!cycle_settled) {
      double tau[3];
      std::memcpy(tau, s.cycle.tau, sizeof tau);
      const double c = s.cycle.c;
      const bool repeat =
          s.cycle.k >= 0 && std::memcmp(s.cycle.previous, watched, sizeof watched) == 0;
      lanes_scalar::cycle_update<1>(dp.cycle, dp.dt, s.cycle.previous, s.cycle.tau, s.cycle.e0,
                                    s.cycle.e1, s.cycle.c, s.cycle.k, s.cycle.hits, watched, -1,
                                    three);
      cycle_settled = repeat && std::memcmp(tau, s.cycle.tau, sizeof tau) == 0 &&
                      std::bit_cast<std::uint64_t>(c) == std::bit_cast<std::uint64_t>(s.cycle.c);
      if (cycle_settled) s.cycle.k += count - 1 - k;  // the clock runs on
    }
    if (stasis_settled && cycle_settled) break;
  }
  s.gate = 0.0;  // the shut gate of a condition whose fixed point this is
  s.step += count;
}

}  // namespace unstuck
