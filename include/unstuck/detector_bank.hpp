// The stasis detector, the cycle detector and the gate for many agents at once: n_agents
// independent detectors over n_sensors each, their state in structure-of-arrays form so that one
// observe() updates every agent in loops over contiguous memory. Each agent's row gives exactly
// the bits of a StasisDetector, a CycleDetector and gate_weight() fed the same stream
// (detectors.hpp; the arithmetic is theirs, operation for operation, in the same order).
#pragma once

#include <cstddef>
#include <vector>

#include "unstuck/detectors.hpp"

namespace unstuck {

class DetectorBank {
 public:
  /// n_agents >= 1, n_sensors >= 1. Validates params (InvalidInput naming the constant).
  DetectorBank(const DetectorParams& params, std::size_t n_agents, std::size_t n_sensors);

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
  double stasis_level(std::size_t a) const { return storage_[kSigma * row_stride_ + a]; }
  double cyclic_level(std::size_t a) const { return storage_[kC * row_stride_ + a]; }
  /// Samples agent a has observed since its last reset.
  long long samples(std::size_t a) const {
    return static_cast<long long>(storage_[kK * row_stride_ + a]);
  }

 private:
  [[noreturn]] void bad_value(const double* sensors, const double* reward) const;
  // Row r of the state (see storage_).
  double* row(std::size_t r) { return storage_.data() + r * row_stride_; }

  DetectorParams params_;
  std::size_t n_agents_;
  std::size_t n_sensors_;
  // Every array of the state is a row of n_agents doubles in one block, row_stride_ apart. The
  // stride is a whole number of 4 KiB pages plus three cache lines, so that the rows start in
  // different cache sets: with page-aligned rows, the twenty-odd streams of one update would
  // all fall in the same sets of the L1 cache and evict each other (twice as slow at 4,096
  // agents).
  std::size_t row_stride_;
  std::vector<double> storage_;
  // The rows, in this order: per agent, k (samples seen since reset, as a double: exact below
  // 2^53, and t = k·dt then converts it as the detectors' static_cast<double>(k) does, in vector
  // code), σ, c, and two scratch rows (this sample's summed absolute change and its
  // similar-interval events); then n_sensors rows each of the previous sample, the adaptive
  // thresholds τ, the time e1 of the last event and the interval
  // e1 − e0 between the last two (NaN = none yet).
  static constexpr std::size_t kK = 0, kSigma = 1, kC = 2, kChange = 3, kHits = 4;
  static constexpr std::size_t kPerSensor = 5;  // the first per-sensor row
  double* sensor_row(std::size_t field, std::size_t i) {
    return row(kPerSensor + field * n_sensors_ + i);
  }
  static constexpr std::size_t kPrevious = 0, kTau = 1, kE1 = 2, kInterval = 3;
  static constexpr std::size_t kFields = 4;  // per-sensor rows per sensor
};

}  // namespace unstuck
