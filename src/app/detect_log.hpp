// `unstuck detect` without the command line: runs the stasis and cycle detectors and the gate
// over a logged sensor stream (CSV with a header and one row per step), streaming, one row in
// memory at a time. Kept apart from the CLI so that it can be tested and fuzzed on its own.
#pragma once

#include <atomic>
#include <functional>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "unstuck/detectors.hpp"

namespace unstuck {

/// Which columns feed the detectors.
struct DetectColumns {
  /// Sensor column names; empty: every column except the reward column, `step` and `time`.
  std::vector<std::string> sensors;
  /// Reward column name. If the file has none and this is the default name, the reward is 0
  /// and a note says so; any other missing name is an error.
  std::string reward = "reward";
};

/// Which detector gives the `cyclic` column and feeds the gate with it.
enum class CycleDetectorKind {
  interval,    ///< the paper's cycle detector (CycleDetector), the default
  recurrence,  ///< the recurrence detector (RecurrenceDetector, docs/spec/recurrence.md)
};

/// Reads the log from `in` (named `source` in messages), then calls open_output() once the
/// header is valid and writes "step,stasis,cyclic,gate" and one row per input row to it, numbers
/// in round-trip precision; `cyclic` is the level of the `cycle` detector.
/// Notes go to `notes`. Returns the number of rows. Bad input throws
/// InvalidInput naming the source, line and column (or the --sensors/--reward flag).
/// `params` must be valid.
/// A whole sensor log in memory (for fitting): the chosen sensor columns' names, their values
/// row-major (row k's sensor i at values[k * sensors.size() + i]) and each row's reward (0 when
/// the file has no reward column).
struct SensorLog {
  std::vector<std::string> sensors;
  std::vector<double> values;
  std::vector<double> reward;
};

/// Reads a log with the same columns, checks and messages as detect_log.
SensorLog read_sensor_log(std::istream& in, const std::string& source,
                          const DetectColumns& columns, std::ostream& notes);

/// `stop`, if given, is read every 1,024 rows: once set, detect_log returns early (the caller
/// then discards the partial output: Ctrl-C leaves no file behind).
long long detect_log(std::istream& in, const std::string& source, const DetectColumns& columns,
                     const DetectorParams& params, const std::function<std::ostream&()>& open_output,
                     std::ostream& notes, CycleDetectorKind cycle = CycleDetectorKind::interval,
                     const std::atomic<bool>* stop = nullptr);

}  // namespace unstuck
