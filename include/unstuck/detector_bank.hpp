// The stasis detector, the cycle detector and the gate for many agents at once: n_agents
// independent detectors over n_sensors each, run on SIMD lanes by the same templates as the
// forager's step (src/core/lanes/detectors.inl: stasis_update, cycle_update, gate_lanes) on the
// same state structs (BasicStasisState, BasicCycleState), so the detectors are written once. Each agent's row gives exactly the bits of a StasisDetector,
// a CycleDetector and gate_weight() fed the same stream (detectors.hpp, their width-1
// instances).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "unstuck/detectors.hpp"

namespace unstuck {

class DetectorBank {
 public:
  /// Which code observe() runs: the lane templates compiled for AVX-512 (8 lanes) or AVX2 (4)
  /// where the CPU has them (else as portable), or the portable 8-lane copy (vector
  /// extensions compiled for no particular instruction set). Every code gives the same bits.
  enum class Code { native, portable };

  /// n_agents >= 1, n_sensors >= 1. Validates params (InvalidInput naming the constant).
  DetectorBank(const DetectorParams& params, std::size_t n_agents, std::size_t n_sensors,
               Code code = Code::native);

  /// Feeds every agent its next sample: sensors is n_agents x n_sensors, row-major (agent a's
  /// sensor i at sensors[a * n_sensors + i]); reward has n_agents values. Writes each agent's
  /// stasis level, cyclic level and gate weight after the update into the three n_agents
  /// arrays. A value that is not finite throws InvalidInput naming it ("sensors[a, i]" or
  /// "reward[a]") before any state changes.
  void observe(const double* sensors, const double* reward, double* stasis, double* cyclic,
               double* gate);

  /// Returns agents to their initial state (no sample seen): every agent if mask is null, else
  /// agent a where mask[a] is true.
  void reset(const bool* mask = nullptr);

  std::size_t agents() const { return n_agents_; }
  std::size_t sensors() const { return n_sensors_; }
  const DetectorParams& params() const { return params_; }

  /// Agent a's state (for tests and inspection).
  double stasis_level(std::size_t a) const;
  double cyclic_level(std::size_t a) const;
  /// Samples agent a has observed since its last reset.
  long long samples(std::size_t a) const;
  /// Agent a's whole state, as a StasisDetector and a CycleDetector fed the same stream hold it.
  StasisState stasis_state(std::size_t a) const;
  CycleState cycle_state(std::size_t a) const;
  /// Sets agent a's state (as stasis_state and cycle_state give it, e.g. from a pickled bank):
  /// the bank then continues as those two detectors would, bit for bit. Checked as
  /// StasisDetector::restore and CycleDetector::restore check, before anything changes.
  void restore(std::size_t a, const StasisState& stasis, const CycleState& cycle);
  /// The lanes of the code observe() runs (8 or 4).
  int lanes() const { return lanes_; }
  /// The code observe() runs: "avx512" (8 lanes), "avx2" (4) or "baseline" (the portable 8-lane
  /// copy, compiled for the baseline instruction set: Code::portable, or a CPU or compiler
  /// without the native code).
  const char* kernel_name() const { return kernel_name_; }

  DetectorBank(const DetectorBank& other);
  DetectorBank& operator=(const DetectorBank& other);
  DetectorBank(DetectorBank&&) noexcept;
  DetectorBank& operator=(DetectorBank&&) noexcept;
  ~DetectorBank();

  /// The agents' state (detector_bank.cpp): blocks of lanes() agents, each block a
  /// BasicStasisState and a BasicCycleState (detectors.hpp) of one SIMD vector per field, the
  /// structs StasisDetector and CycleDetector keep for one agent.
  struct Blocks;
  /// One observe() of every agent, by code and width (detector_bank.cpp).
  using Kernel = void (*)(const DetectorParams& params, std::size_t n_agents,
                          std::size_t n_sensors, const double* sensors, const double* reward,
                          Blocks& blocks, double* stasis, double* cyclic, double* gate);

 private:
  [[noreturn]] void bad_value(const double* sensors, const double* reward) const;

  DetectorParams params_;
  std::size_t n_agents_;
  std::size_t n_sensors_;
  int lanes_;
  Kernel kernel_;
  const char* kernel_name_;
  std::unique_ptr<Blocks> blocks_;
};

}  // namespace unstuck
