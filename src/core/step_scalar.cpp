// ForagerModel::step: the width-1 instance of lanes/step.inl, on one agent's ForagerState.
#include "lanes/prelude.hpp"

#include <cstring>

#include "fixed_point.hpp"

#define UNSTUCK_LANES_ISA 0
#include "lanes/isa_begin.inl"

namespace unstuck {
namespace lanes_scalar {
// clang-format off
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/ctrnn.inl"
#include "lanes/motion.inl"
#include "lanes/step.inl"
// clang-format on
}  // namespace lanes_scalar
#include "lanes/isa_end.inl"

void ForagerModel::step(Condition condition, ForagerState& state) const {
  const ConditionLanes<1> masks = condition_lanes(condition);
  lanes_scalar::step_lanes<1>(*this, lanes_scalar::StepInputs<1>{masks}, state, -1, nullptr);
}

void ForagerModel::step(const ConditionDef& behaviour, ForagerState& state) const {
  const ConditionDef& d = behaviour;  // UNSTUCK_CONDITION_MASKS reads the row as d
  ConditionLanes<1> masks;
#define UNSTUCK_SET_MASK(mask, flag) masks.mask = (flag) ? -1 : 0;
  UNSTUCK_CONDITION_MASKS(UNSTUCK_SET_MASK)
#undef UNSTUCK_SET_MASK
  lanes_scalar::step_lanes<1>(*this, lanes_scalar::StepInputs<1>{masks}, state, -1, nullptr);
}

// The sensing stage of the step (lanes/step.inl: sense, sensor_points, field_at), for one agent
// and for one lane of a batch.

double ForagerModel::concentration(const std::vector<PatchState>& patches, Vec2 at) const {
  const double x[1] = {at.x}, y[1] = {at.y};
  double c[1];
  lanes_scalar::field_at<1, 1>(
      patches.size(),
      [&patches](std::size_t p) {
        const PatchState& q = patches[p];
        return lanes_scalar::PatchView<1>{q.center, q.size, q.radius, q.eaten ? -1 : 0};
      },
      x, y, c);
  return c[0];
}

Vec2 ForagerModel::left_sensor(const ForagerState& s) const {
  const SinCos h = portable_sin_cos(s.heading);
  double x[2], y[2];
  lanes_scalar::sensor_points<1>(*this, s.position.x, s.position.y, h.cos, h.sin, x, y);
  return {x[0], y[0]};
}

Vec2 ForagerModel::right_sensor(const ForagerState& s) const {
  const SinCos h = portable_sin_cos(s.heading);
  double x[2], y[2];
  lanes_scalar::sensor_points<1>(*this, s.position.x, s.position.y, h.cos, h.sin, x, y);
  return {x[1], y[1]};
}

template <int W>
SensorReading read_sensors(const ForagerModel& model, const LaneState<W>& s, int lane) {
  const std::vector<PatchDef>& defs = model.scenario().arena.patches;
  const auto in = lanes_scalar::sense<1>(
      model, s.position.x[lane], s.position.y[lane], s.heading_dir.x[lane], s.heading_dir.y[lane],
      [&](std::size_t p) {
        return lanes_scalar::PatchView<1>{defs[p].center, s.patches.size[p][lane],
                                          s.patches.radius[p][lane], s.patches.eaten[p][lane]};
      });
  return {in.chem_left, in.chem_right, in.meal >= 0 ? 1.0 : 0.0};
}
template SensorReading read_sensors<4>(const ForagerModel&, const LaneState<4>&, int);
template SensorReading read_sensors<8>(const ForagerModel&, const LaneState<8>&, int);

}  // namespace unstuck

namespace unstuck {

void repeat_fixed_point(const ForagerModel& model, ForagerState& s, long long count) {
  const ForagerModel::Wiring& w = model.wiring();
  const DetectorParams& dp = model.scenario().detectors;
  const double watched[3] = {s.network.rate[w.lsi], s.network.rate[w.rsi], s.network.rate[w.ts]};
  const auto three = std::integral_constant<std::size_t, 3>{};
  // σ: a sample seen again gives σ a function of σ alone; once an update changes no bit, no later
  // one does (it settles within 1 / (k2·Δt) or 1 / (k1·Δt) updates).
  for (long long k = 0; k < count; ++k) {
    const double sigma = s.stasis.sigma, rate = s.stasis.rate;
    const bool repeat =
        s.stasis.started != 0 && std::memcmp(s.stasis.previous, watched, sizeof watched) == 0;
    lanes_scalar::stasis_update<1>(dp.stasis, dp.dt, s.stasis, watched, s.taste, -1, three);
    if (repeat &&
        std::bit_cast<std::uint64_t>(sigma) == std::bit_cast<std::uint64_t>(s.stasis.sigma) &&
        std::bit_cast<std::uint64_t>(rate) == std::bit_cast<std::uint64_t>(s.stasis.rate))
      break;
  }
  // c and the thresholds (independent of σ): the first update makes the sample the previous one
  // if it is not already, every later one repeats it.
  long long left = count;
  if (!(s.cycle.k >= 0 && std::memcmp(s.cycle.previous, watched, sizeof watched) == 0)) {
    lanes_scalar::cycle_update<1>(dp.cycle, dp.dt, s.cycle, watched, -1, three);
    --left;
  }
  if (left > 0)
    lanes_scalar::cycle_repeat(dp.cycle, dp.dt, s.cycle, 3, left);
  s.gate = 0.0;  // the shut gate of a condition whose fixed point this is
  s.step += count;
}

}  // namespace unstuck
