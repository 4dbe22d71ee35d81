// ForagerBatch<8>'s native step: lanes/step.inl in 512-bit AVX-512 vectors (F, DQ and VL; no
// FMA, which is a separate extension never enabled here, so the operations stay the scalar
// step's).
#include "lanes/prelude.hpp"

#define UNSTUCK_LANES_ISA 3
#include "lanes/isa_begin.inl"
namespace unstuck::lanes_avx512 {
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/ctrnn.inl"
#include "lanes/motion.inl"
#include "lanes/step.inl"

void step(const ForagerModel& model, const ConditionLanes<8>& condition, LaneState<8>& state,
          const LaneVectors<8>::Int* active, LaneVectors<8>::Int* still,
          const LaneVectors<8>::Real* segment_fields, const ActionLanes<8>* action) {
  *still = step_lanes<8>(model, StepInputs<8>{condition, action}, state, *active, segment_fields);
}
}  // namespace unstuck::lanes_avx512
#include "lanes/isa_end.inl"

namespace unstuck::batch_step {
template <>
ForagerBatch<8>::StepFn native_step<8>() {
  return &lanes_avx512::step;
}
}  // namespace unstuck::batch_step
