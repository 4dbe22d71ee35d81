// ForagerBatch's portable step: lanes/step.inl in GCC/Clang vector extensions of 4 and 8 lanes
// with no target pragma, so that the lane code compiles, runs and is tested on every machine and
// compiler (the compiler splits each vector into what the baseline instruction set has).
#include "lanes/prelude.hpp"

#define UNSTUCK_LANES_ISA 0
#include "lanes/isa_begin.inl"

namespace unstuck::lanes_portable {
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/ctrnn.inl"
#include "lanes/motion.inl"
#include "lanes/step.inl"

template <int W>
void step(const ForagerModel& model, const ConditionLanes<W>& condition, LaneState<W>& state,
          const typename LaneVectors<W>::Int* active, typename LaneVectors<W>::Int* still,
          const typename LaneVectors<W>::Real* segment_fields, const ActionLanes<W>* action) {
  *still = step_lanes<W>(model, StepInputs<W>{condition, action}, state, *active, segment_fields);
}
}  // namespace unstuck::lanes_portable
#include "lanes/isa_end.inl"

namespace unstuck::batch_step {
template <>
ForagerBatch<4>::StepFn portable_step<4>() {
  return &lanes_portable::step<4>;
}
template <>
ForagerBatch<8>::StepFn portable_step<8>() {
  return &lanes_portable::step<8>;
}
}  // namespace unstuck::batch_step
