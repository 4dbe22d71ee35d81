// Fitting the detectors to an agent's own sensor stream (docs/spec/fitting.md): from recordings
// of normal running, the stasis, cycle and recurrence constants in the stream's own units and
// timescales, calibrated so that each detector flags at most a stated share of normal steps,
// and checked on recorded steps the fit did not see.
//
// Built on the public detector classes only: the fit chooses constants, every figure it reports
// comes from StasisDetector, CycleDetector and RecurrenceDetector run on the recordings.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "unstuck/detectors.hpp"

namespace unstuck {

/// One recording of normal running: `steps` samples of n sensors, row-major (step k's sensor i
/// at sensors[k * n + i]), and either no reward (empty) or one reward per step. The detectors
/// start afresh at each recording.
struct Recording {
  std::span<const double> sensors;
  std::span<const double> reward;
};

/// What the fit aims at.
struct FitOptions {
  /// Largest share of normal steps any detector may flag (a step is flagged when σ, c or r is
  /// above flag_level), in (0, 1).
  double false_alarm_rate = 0.01;
  /// Time [s] within which a stuck stream (one that stops changing) must be flagged; it sets the
  /// rise and decay rates and the detectors' memory. Must be stated: > 0 and at least 10 steps.
  double detection_time = 0.0;
  /// Level above which σ, c and r flag, in (0, 1). The fit sets the gate's τ_σ to it, so the
  /// gate's stasis part opens exactly where the stasis detector flags.
  double flag_level = 0.5;
  /// Share kept out of the fit for the held-out check, in [0, 0.9]: of several recordings, the
  /// last round(holdout · m) whole (at least one); of a single recording, its last steps.
  double holdout = 0.3;
  /// The fit aims each of the three detectors at margin · false_alarm_rate / 3 on the steps it
  /// sees, so that together, on steps it has not seen, they stay within the budget; in (0, 1].
  double margin = 0.5;
  /// Throws InvalidInput naming the first invalid option, given the step duration dt.
  void validate(double dt) const;
};

/// A false-alarm figure: flagged steps among normal ones, with a 95 % interval.
struct FalseAlarms {
  long long flagged = 0;
  long long steps = 0;
  double rate = 0.0;  ///< flagged / steps (0 when steps is 0)
  /// Wilson score interval on flagged / steps, each divided by the detection time in steps:
  /// flags come in runs about that long (docs/spec/fitting.md, "The held-out check").
  double low = 0.0;
  double high = 0.0;
};

/// The share of steps each detector flags, and the share any of them flags.
struct FlagRates {
  FalseAlarms stasis;
  FalseAlarms cycle;
  FalseAlarms recurrence;
  FalseAlarms any;
};

/// What the fit found and how its constants did.
struct FitReport {
  /// Whether every detector reached its training target and the held-out rate of `any` is within
  /// the budget. When false, `message` says which figure missed and by how much.
  bool reached = false;
  std::string message;
  double budget = 0.0;  ///< false_alarm_rate
  double target = 0.0;  ///< each detector's aim on the training steps: margin · budget / 3
  FlagRates training;   ///< on the steps the fit saw
  FlagRates held_out;   ///< on the held-out steps (all zero steps when holdout is 0)
  /// Share of training steps whose change rate is below the fitted τ_s.
  double still_share = 0.0;
  /// Median interval between successive events (threshold crossings) of a sensor on the training
  /// steps [s] (0 if none were seen).
  double event_interval = 0.0;
  /// Longest lap [s] whose similar intervals still raise c (one hit per lap against the decay
  /// k3): k4 · dt / k3.
  double longest_cycle = 0.0;
  /// The stream's noise at the recurrence check scale: the 90th percentile of the RMS distance of
  /// a sample from the chord between the two checks around it (sensor units).
  double chord_noise = 0.0;
};

struct FitResult {
  DetectorParams params;
  FitReport report;
};

/// Fits the detectors to recordings of normal running of n_sensors sensors, one sample every dt
/// seconds. Throws InvalidInput naming the argument for bad options, an empty recording, a
/// recording whose size is not a multiple of n_sensors, a reward of the wrong length or a value
/// that is not finite ("recording 2, step 17, sensor 3"). A fit that cannot reach the budget
/// returns with report.reached false and the figure in report.message: it never throws for that.
FitResult fit_detectors(std::span<const Recording> recordings, std::size_t n_sensors, double dt,
                        const FitOptions& options);

/// The shares of steps that the detectors with `params` flag (level above flag_level) on
/// `recordings` (each from a fresh detector), with intervals whose run length is
/// detection_time / params.dt steps. The figures fit_detectors reports are these.
FlagRates flag_rates(const DetectorParams& params, std::span<const Recording> recordings,
                     std::size_t n_sensors, double flag_level, double detection_time);

}  // namespace unstuck
