// Several forager trials stepped at once, one per SIMD lane (structure of arrays across trials),
// each lane getting exactly the bits ForagerModel::step gives its trial.
//
// One step of one agent is a long chain of dependent arithmetic (field, log1p, network, turn,
// sine and cosine, collision) with little to run beside it; four or eight independent trials
// side by side give the core that many chains at once and let every arithmetic instruction serve
// that many agents.
// Every operation is the scalar step's, in the same order, on IEEE doubles (no FMA contraction),
// so a lane and the scalar step agree bit for bit (tests/forager_batch_test.cpp compares whole
// trials and final states). Branches of the scalar step become per-lane selects; its rare paths
// (a move that comes near a wall, a non-finite value, a gate exponent other than 1 or 2) run the
// scalar code for the lanes that need them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "unstuck/forager.hpp"

namespace unstuck {

/// The lane vectors of a batch of `Width` trials: GCC/Clang vector extensions, one double (or
/// integer) per lane. Aligned to 8 only, so that a type has one layout whatever the instruction
/// set a file is compiled for (natural alignment would change with it); loads are unaligned
/// ones. Written out per width because GCC drops a vector_size that depends on a template
/// parameter; not for template arguments, which would drop the alignment attribute.
template <int Width>
struct LaneVectors;
template <>
struct LaneVectors<4> {  // one AVX2 register
  using Real = double __attribute__((vector_size(32), aligned(8)));
  using Int = std::int64_t __attribute__((vector_size(32), aligned(8)));
  using Bits = std::uint64_t __attribute__((vector_size(32), aligned(8)));
};
template <>
struct LaneVectors<8> {  // one AVX-512 register
  using Real = double __attribute__((vector_size(64), aligned(8)));
  using Int = std::int64_t __attribute__((vector_size(64), aligned(8)));
  using Bits = std::uint64_t __attribute__((vector_size(64), aligned(8)));
};

/// Up to `Width` trials of a model, each with its own condition, stepped together: 4 lanes in
/// AVX2 registers or 8 in AVX-512 ones, each width compiled for its instruction set and used
/// after a run-time check of the CPU (supports()).
template <int Width>
class ForagerBatch {
 public:
  static constexpr int kLanes = Width;

  /// Whether the batch can step this model's trials on this CPU: it needs the width's
  /// instruction set (AVX2, or AVX-512 F/DQ/VL) in a GCC x86-64 build, and the portable
  /// arithmetic (math = "portable"; with "libm" use ForagerModel::step).
  static bool supports(const ForagerModel& model);

  /// A batch with every lane free. `model` must outlive it and supports(model).
  explicit ForagerBatch(const ForagerModel& model);
  ~ForagerBatch();
  ForagerBatch(const ForagerBatch&) = delete;
  ForagerBatch& operator=(const ForagerBatch&) = delete;

  /// Puts a trial in `lane` (0 <= lane < kLanes): its condition and its state, which must come
  /// from model.make_state (possibly stepped since). The lane becomes busy.
  void load(int lane, Condition condition, const ForagerState& state);
  /// Writes the lane's trial back into `state` (the one it was loaded from, or another state of
  /// the same model): every part of ForagerState but the step memo, which is reset.
  void store(int lane, ForagerState& state) const;
  /// Frees the lane: step() no longer advances it.
  void release(int lane);
  bool busy(int lane) const { return active_[lane] != 0; }

  /// One ForagerModel::step of every busy lane's trial. Allocates nothing.
  void step();

  // The lane's trial, as after its last step.
  long long steps(int lane) const { return step_[lane]; }
  int patches_left(int lane) const { return static_cast<int>(patches_left_[lane]); }
  long long fault_step(int lane) const { return fault_step_[lane]; }
  Vec2 position(int lane) const { return {x_[lane], y_[lane]}; }
  double turn(int lane) const { return turn_[lane]; }
  /// Whether the last step left the lane's position, heading and every neuron's potential with
  /// the same bits: an agent pinned against a barrier whose network has settled.
  bool stood_still(int lane) const { return still_[lane] != 0; }

  using Real = typename LaneVectors<Width>::Real;
  using Int = typename LaneVectors<Width>::Int;
  using Bits = typename LaneVectors<Width>::Bits;

 private:
  // The lane vectors first, each on a boundary of its own size (alignas: the types are aligned to
  // 8 only, see LaneVectors), so that no load or store of one straddles two cache lines; the
  // heap arrays are allocated on the same boundary.
  static constexpr std::size_t kAlign = 8 * Width;
  // Per-lane conditions, as masks (all ones where the lane's ConditionDef sets the flag:
  // inject, motor_noise, gate_fixed, gate_stasis alone, gate_stasis with gate_cyclic).
  alignas(kAlign) Int injects_{};
  Int noisy_{}, random_{}, stasis_gate_{}, cyclic_gate_{};
  Int active_{};  // all ones where busy
  Int still_{};   // all ones where the last step stood still (see stood_still)

  Real x_{}, y_{}, heading_{}, gate_{}, taste_{}, chem_left_{}, chem_right_{}, turn_{};
  Real dir_sin_{}, dir_cos_{};  // portable_sin_cos(heading_)
  Int step_{}, fault_step_{}, patches_left_{};
  Bits rng_[4]{};
  // Stasis detector.
  Real st_prev_[3]{}, st_sigma_{}, st_rate_{};
  Int st_started_{};
  // Cycle detector.
  Real cy_prev_[3]{}, cy_tau_[3]{}, cy_e0_[3]{}, cy_e1_[3]{}, cy_c_{};
  Int cy_k_{}, cy_hits_{};

  const ForagerModel* model_;
  std::size_t n_ = 0;        // neurons
  std::size_t patches_ = 0;  // food patches
  Real* lanes_ = nullptr;    // owned: v_, rate_, net_, input_ (n_ each), size_, radius_ (patches_)
  Real *v_ = nullptr, *rate_ = nullptr, *net_ = nullptr, *input_ = nullptr;
  Real *size_ = nullptr, *radius_ = nullptr;
  Int* eaten_ = nullptr;  // owned, per patch: all ones where consumed
  // Owned, where the model has at most kLanes walls and barriers (else null): field f of the
  // prepared segment i (a, b, e, len2, len, u, n; kSegmentFields doubles) in lane i of vector f,
  // from which the collision gathers each lane's segments.
  static constexpr int kSegmentFields = 12;
  Real* segment_fields_ = nullptr;
};

// step() of each width is defined in its own file, compiled for its instruction set
// (forager_batch_avx2.cpp, forager_batch_avx512.cpp); the rest in forager_batch.cpp.
template <>
void ForagerBatch<4>::step();
template <>
void ForagerBatch<8>::step();
extern template class ForagerBatch<4>;
extern template class ForagerBatch<8>;

}  // namespace unstuck
