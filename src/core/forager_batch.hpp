// Several forager trials stepped at once, one per SIMD lane (structure of arrays across trials),
// each lane getting exactly the bits ForagerModel::step gives its trial: both run the one step of
// lanes/step.inl, at width 1 and at width W.
//
// One step of one agent is a long chain of dependent arithmetic (field, log1p, network, turn,
// sine and cosine, collision) with little to run beside it; four or eight independent trials
// side by side give the core that many chains at once and let every arithmetic instruction serve
// that many agents.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lanes/action.hpp"
#include "lanes/types.hpp"
#include "policy_batch.hpp"  // BatchCode
#include "unstuck/forager.hpp"

namespace unstuck {

/// Up to `Width` trials of a model, each with its own condition, stepped together.
template <int Width>
class ForagerBatch {
 public:
  static constexpr int kLanes = Width;
  using Real = typename LaneVectors<Width>::Real;
  using Int = typename LaneVectors<Width>::Int;

  /// Whether the native code can step this model's trials on this CPU: it needs the width's
  /// instruction set in a GCC x86-64 build. The portable code always can.
  static bool supports(const ForagerModel& model);

  /// A batch with every lane free. `model` must outlive it; native code needs supports(model).
  explicit ForagerBatch(const ForagerModel& model, BatchCode code = BatchCode::native);
  ForagerBatch(const ForagerBatch&) = delete;
  ForagerBatch& operator=(const ForagerBatch&) = delete;

  /// Puts a trial in `lane` (0 <= lane < kLanes): its condition and its state, which must come
  /// from model.make_state (possibly stepped since). The lane becomes busy.
  void load(int lane, Condition condition, const ForagerState& state);
  /// Writes the lane's trial back into `state` (the one it was loaded from, or another state of
  /// the same model): every field of the state.
  void store(int lane, ForagerState& state) const;
  /// Frees the lane: step() no longer advances it.
  void release(int lane);
  bool busy(int lane) const { return active_[lane] != 0; }

  /// One ForagerModel::step of every busy lane's trial. Allocates nothing. `action`: a policy's
  /// inputs to the step (lanes/action.hpp), or null for the paper's step.
  void step(const ActionLanes<Width>* action = nullptr);
  /// Every lane's trial, as after its last step (read only: the Gymnasium environments read
  /// their observations and rewards from it in bulk).
  const LaneState<Width>& lanes() const { return state_; }

  // The lane's trial, as after its last step.
  long long steps(int lane) const { return state_.step[lane]; }
  int patches_left(int lane) const { return static_cast<int>(state_.patches_left[lane]); }
  long long fault_step(int lane) const { return state_.fault_step[lane]; }
  Vec2 position(int lane) const { return {state_.position.x[lane], state_.position.y[lane]}; }
  double turn(int lane) const { return state_.turn[lane]; }
  /// Whether the last step left the lane's position, heading and every neuron's potential with
  /// the same bits: an agent pinned against a barrier whose network has settled.
  bool stood_still(int lane) const { return still_[lane] != 0; }

  /// The step of each code and width (defined in step_avx2.cpp, step_avx512.cpp and
  /// step_portable.cpp): advances the lanes of *active, sets *still to those that stood still.
  /// Vectors pass by pointer only: the caller is compiled for another instruction set.
  using StepFn = void (*)(const ForagerModel&, const ConditionLanes<Width>&, LaneState<Width>&,
                          const Int* active, Int* still, const Real* segment_fields,
                          const ActionLanes<Width>* action);

 private:
  const ForagerModel* model_;
  StepFn step_fn_;
  LaneState<Width> state_;
  ConditionLanes<Width> conditions_;
  Int active_{};  // all ones where busy
  Int still_{};   // all ones where the last step stood still (see stood_still)
  // Where the model has at most kLanes walls and barriers (else empty): the segments' fields
  // gathered for the step's collision in rounds (lanes/motion.inl).
  RealLanes<Width> segment_fields_;
};

/// What the chemosensors and the taste sensor read with a body where it is now: what its next
/// step senses (the step's sense stage, lanes/step.inl), the Gymnasium environments'
/// observation.
struct SensorReading {
  double chem_left, chem_right, taste;
};
/// The reading of lane `lane` of a batch state (step_scalar.cpp).
template <int W>
SensorReading read_sensors(const ForagerModel& model, const LaneState<W>& s, int lane);

namespace batch_step {
// The steps, by code (each file compiled for its instruction set).
template <int W>
typename ForagerBatch<W>::StepFn native_step();
template <int W>
typename ForagerBatch<W>::StepFn portable_step();
}  // namespace batch_step

extern template class ForagerBatch<4>;
extern template class ForagerBatch<8>;

}  // namespace unstuck
