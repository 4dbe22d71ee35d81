// The forager's agents stepped on SIMD lanes with a policy's inputs, as the Gymnasium
// environments (src/python/gym_binding.cpp) drive them: ForagerBatch of 4 or 8 lanes behind an
// interface with no lane types, so that the binding includes no header of the step's internals.
#pragma once

#include <cstdint>
#include <memory>

#include "unstuck/conditions.hpp"
#include "unstuck/forager.hpp"

namespace unstuck {

/// The code a batch's step runs: compiled for the width's instruction set (AVX2 for 4 lanes,
/// AVX-512 F/DQ/VL for 8, where the CPU has it), or the portable copy (vector extensions with no
/// target, compiled and tested on every machine and compiler, slower).
enum class BatchCode { native, portable };

/// What a policy sets in a lane's step: the motors' rates (LM's and RM's firing rates in the
/// differential drive; the network still runs) or the currents into LMI and RMI (in place of a
/// condition's random currents).
enum class PolicyInput { motors, circuit };

/// A lane as after its last step: what the chemosensors and the taste sensor read with the body
/// where it is now (what its next step senses: the step's own sense stage), its pose, counts and
/// detectors, and the food left in its patches, summed in patch order.
struct PolicyLane {
  double chem_left = 0, chem_right = 0, taste = 0;
  double x = 0, y = 0, heading = 0;
  long long steps = 0, patches_left = 0, fault_step = -1;
  double stasis = 0, cyclic = 0, gate = 0;
  double food = 0;
};

/// Up to `lanes` (4 or 8) trials of a model, each with its own condition and a policy's input,
/// stepped together: each lane gets the bits ForagerModel::step would give it with the same
/// inputs.
class PolicyBatch {
 public:
  /// Whether the native code of `lanes` lanes runs on this CPU (the portable code always does).
  static bool supports(const ForagerModel& model, int lanes);

  /// A batch with every lane free. `model` must outlive it; native code needs supports().
  PolicyBatch(const ForagerModel& model, int lanes, BatchCode code);
  ~PolicyBatch();
  PolicyBatch(PolicyBatch&&) noexcept;
  PolicyBatch& operator=(PolicyBatch&&) noexcept;

  int lanes() const;
  /// Puts a trial in `lane`: its condition and its state (from model.make_state, possibly
  /// stepped since).
  void load(int lane, Condition condition, const ForagerState& state);
  /// Writes the lane's trial, every field, into `state` (of the same model's shape).
  void store(int lane, ForagerState& state) const;
  /// The policy's input to the lane's next steps, until set again: `given` false leaves the lane
  /// to its own circuit; `left` and `right` are the motors' rates or the currents (`kind`).
  void set_input(int lane, PolicyInput kind, bool given, double left, double right);
  /// One step of every loaded lane.
  void step();
  PolicyLane read(int lane) const;

  struct Impl;  ///< the batch of the width (policy_batch.cpp)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace unstuck
