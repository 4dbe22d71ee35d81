// One trial's path and internal state, step by step, for drawing: recorded live from a
// ForagerState (PathRecorder, an observer for run_trial) or read back from a CSV trace written
// by `unstuck run --trace` (read_trace).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "unstuck/forager.hpp"

namespace unstuck::render {

/// The state after one step (index 0: the start). Floats: a 10^6-step trial takes ~44 MB.
struct PathSample {
  float x = 0, y = 0;  ///< body centre [u]
  float heading = 0;   ///< [rad]
  float gate = 0;      ///< weight of the gated synapses LMI→LM, RMI→RM
  float stasis = 0;    ///< stasis level σ in [0, 1]
  float cyclic = 0;    ///< cyclic level c in [0, 1]
  float lsi = 0, rsi = 0, ts = 0;  ///< firing rates of LSI, RSI and TS
  std::int32_t patches_left = 0;
};

/// A patch eaten up at `step`.
struct EatenEvent {
  long long step = 0;
  int patch = 0;  ///< index into the scenario's patches
};

struct PathRecord {
  long long first_step = 0;          ///< step number of samples[0]
  std::vector<PathSample> samples;   ///< one per step, consecutive
  std::vector<EatenEvent> eaten;     ///< in order of step
  std::vector<PatchState> final_patches;  ///< patches at the end (eaten flags, sizes)
  long long last_step() const { return first_step + static_cast<long long>(samples.size()) - 1; }
};

/// What drove the motors at a step, from the gate weight: the random injection reaches the
/// motors scaled by the gate, so below 5% of w_max chemotaxis alone steers.
enum class Driver { chemotaxis, weak_injection, strong_injection };
inline constexpr double kWeakInjectionFrom = 0.05;   ///< gate / w_max
inline constexpr double kStrongInjectionFrom = 0.5;  ///< gate / w_max
Driver driver_of(double gate, double w_max);

/// Observer for run_trial: appends every step. Construct it on the start state.
class PathRecorder {
 public:
  PathRecorder(const ForagerModel& model, const ForagerState& start);
  void operator()(const ForagerState& state);
  /// Makes room for `samples` samples in all (the start included), so that recording a trial
  /// whose length is known does not copy its record as it grows.
  void reserve(std::size_t samples) { record_.samples.reserve(samples); }
  /// The record so far, with the final patches of the last state seen.
  PathRecord take();

 private:
  void add(const ForagerState& s);
  ForagerModel::Wiring wiring_;
  PathRecord record_;
  std::vector<bool> was_eaten_;
  std::vector<PatchState> last_patches_;
};

/// Reads a trace CSV (columns step, x, y, gate, stasis, cyclic, patches_left required; heading,
/// lsi, rsi, ts optional) recorded in the world of `scenario`. Which patch was eaten when
/// patches_left drops is inferred as the uneaten patch nearest the agent. Throws InvalidInput
/// naming the file and line on a missing column, a non-number, a gap in the steps or a
/// patches_left that does not fit the scenario.
PathRecord read_trace(const std::filesystem::path& path, const Scenario& scenario);

/// Checks that a trace read with read_trace() can have been recorded in `scenario`, as far as
/// a trace shows it: a trace from step 0 starts with every patch; the body stays inside the
/// arena and clear of every barrier (to within its radius, less a rounding tolerance of
/// 10⁻³ (1 + radius)); and it touches the patch taken as eaten whenever patches_left drops.
/// Throws InvalidInput "TRACE: step K: what differs: the trace does not fit the scenario NAME
/// (...)". Another arena's walls, barriers, patches or body radius show this way once the path
/// comes near them; a difference the path never shows (a network constant) cannot be seen.
void check_trace_fits(const PathRecord& record, const Scenario& scenario,
                      const std::string& trace_name, const std::string& scenario_name);

}  // namespace unstuck::render
