// The stasis detector, the cycle detector and the gate for many agents at once: n_agents
// independent detectors over n_sensors each, run on SIMD lanes by the same templates as the
// forager's step (src/core/lanes/detectors.inl: stasis_update, cycle_update, gate_lanes), so
// the detectors are written once. Each agent's row gives exactly the bits of a StasisDetector,
// a CycleDetector and gate_weight() fed the same stream (detectors.hpp, their width-1
// instances).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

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
  double stasis_level(std::size_t a) const { return reals()[real_index(a, kSigma)]; }
  double cyclic_level(std::size_t a) const { return reals()[real_index(a, kC)]; }
  /// Samples agent a has observed since its last reset.
  long long samples(std::size_t a) const { return ks()[a] + 1; }
  /// The lanes of the code observe() runs (8 or 4).
  int lanes() const { return lanes_; }

  /// One observe() of every agent, by code and width (detector_bank.cpp). `reals`, `ks`:
  /// the state (below); `scratch`: room for 2 · n_sensors lane vectors.
  using Kernel = void (*)(const DetectorParams& params, std::size_t n_agents,
                          std::size_t n_sensors, const double* sensors, const double* reward,
                          double* reals, std::int64_t* ks, double* scratch, double* stasis,
                          double* cyclic, double* gate);

 private:
  [[noreturn]] void bad_value(const double* sensors, const double* reward) const;

  // The state in blocks of lanes_ agents, as the lane templates take it: per block, real
  // vectors (lanes_ doubles each) σ, c, then per sensor the previous sample (the stasis and the
  // cycle detector keep the same one), the threshold τ and the last two event times e0, e1
  // (NaN: none yet); and an integer vector k, the index of the last sample (−1 before any).
  // Block b's reals start at b · real_block_, its k at b · lanes_. Both arrays are aligned to
  // 64 bytes (one AVX-512 vector, a cache line), so that no vector straddles two lines.
  static constexpr std::size_t kSigma = 0, kC = 1, kPerSensor = 2;
  static constexpr std::size_t kSensorFields = 4;  // previous, τ, e0, e1
  std::size_t real_index(std::size_t a, std::size_t slot) const {
    return (a / lanes_) * real_block_ + slot * lanes_ + a % lanes_;
  }
  const double* reals() const { return reinterpret_cast<const double*>(reals_.data()); }
  double* reals() { return reinterpret_cast<double*>(reals_.data()); }
  std::int64_t* ks() { return reinterpret_cast<std::int64_t*>(ks_.data()); }
  const std::int64_t* ks() const { return reinterpret_cast<const std::int64_t*>(ks_.data()); }
  struct alignas(64) RealLine {
    double v[8];
  };
  struct alignas(64) IntLine {
    std::int64_t v[8];
  };

  DetectorParams params_;
  std::size_t n_agents_;
  std::size_t n_sensors_;
  int lanes_;
  Kernel kernel_;
  std::size_t real_block_;  // doubles per block: (kPerSensor + kSensorFields · n_sensors) lanes
  std::vector<RealLine> reals_;
  std::vector<IntLine> ks_;
  std::vector<RealLine> scratch_;  // the kernel's room: 2 · n_sensors lane vectors
};

}  // namespace unstuck
