// ForagerBatch<4>'s native step: lanes/step.inl in 256-bit AVX2 vectors (no
// FMA, which is a separate extension never enabled here, so the operations stay the scalar
// step's).
#include "lanes/prelude.hpp"

#define UNSTUCK_LANES_ISA 2
#include "lanes/isa_begin.inl"
namespace unstuck::lanes_avx2 {
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/ctrnn.inl"
#include "lanes/motion.inl"
#include "lanes/step.inl"

void step(const ForagerModel& model, const ConditionLanes<4>& condition, LaneState<4>& state,
          const LaneVectors<4>::Int* active, LaneVectors<4>::Int* still,
          const LaneVectors<4>::Real* segment_fields, const ActionLanes<4>* action) {
  *still = step_lanes<4>(model, StepInputs<4>{condition, action}, state, *active, segment_fields);
}
}  // namespace unstuck::lanes_avx2
#include "lanes/isa_end.inl"

namespace unstuck::batch_step {
template <>
ForagerBatch<4>::StepFn native_step<4>() {
  return &lanes_avx2::step;
}
}  // namespace unstuck::batch_step
