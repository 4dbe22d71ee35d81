// The experimental conditions as data: one row per condition in one table
// (src/core/conditions.cpp). The step reads a row's behaviour (what feeds the gate, what random
// current goes in), the experiment its seed slot, and every output its name, label, colour and
// the paper's Table 1 row. A condition that reuses existing behaviour is one more row; nothing
// else lists the conditions. `unstuck conditions` prints the table.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace unstuck {

/// The strategies, declared once as X(value, name, note): the Strategy value, its name (the
/// scenario's [strategies.NAME], results) and the report's one-line note (empty: the note is
/// made from the row's flags). gated-injection is the paper's: uniform random current into LMI
/// and RMI, reaching the motors through the LMI→LM and RMI→RM synapses whose weight is the
/// gate; the row's gate_* flags say what sets the gate, motor_noise adds ungated noise into LM
/// and RM. The others are the escape strategies from the field (docs/strategies.md; constants
/// in the scenario's [strategies.NAME]), each keeping the chemotaxis circuit and its motors:
/// Nav2's SimpleProgressChecker and recovery ladder (the body not having moved
/// strategies.progress-recovery.radius in .time seconds runs the next rung); reward-timeout (no
/// reward for strategies.reward-timeout.time seconds opens the gate of the row's injection at
/// .weight for .duration seconds or until a reward); Lévy-walk reorientations (Viswanathan et
/// al. 1999) while no reward has come for strategies.levy.time seconds; Balch and Arkin's
/// avoid-past (visit counts of the body's own position on a grid, and a steering current into
/// LM and RM down their gradient; given position). Every strategy but the first is a mask of
/// the step's ConditionLanes (src/core/lanes/types.hpp) and its code in lanes/strategies.inl.
#define UNSTUCK_ESCAPE_STRATEGIES(X, ...)                                                       \
  X(progress_recovery, "progress-recovery",                                                      \
    "Chemotaxis, and Nav2's progress check: no move beyond a radius for a while runs the next " \
    "recovery (spin, wait, back up), overriding the motors.", __VA_ARGS__)                       \
  X(progress_random_turn, "progress-random-turn",                                                \
    "Chemotaxis, and the same progress check with a random recovery: turn in place to a "      \
    "uniformly random heading, then drive straight for a while.", __VA_ARGS__)                  \
  X(reward_timeout, "reward-timeout",                                                            \
    "No reward for a while opens the gate on the random current into LMI and RMI at a fixed "   \
    "weight, for a fixed time or until a reward.", __VA_ARGS__)                                  \
  X(levy, "levy",                                                                                \
    "Chemotaxis, and after a while without reward a Levy walk: uniform reorientations at "      \
    "power-law intervals.", __VA_ARGS__)                                                         \
  X(avoid_past, "avoid-past",                                                                    \
    "Chemotaxis, and a steering current away from often-visited places: a grid of visit counts " \
    "of the body's position, which it is given (the paper's agent is not).", __VA_ARGS__)
#define UNSTUCK_STRATEGIES(X, ...)                      \
  X(gated_injection, "gated-injection", "", __VA_ARGS__) \
  UNSTUCK_ESCAPE_STRATEGIES(X, __VA_ARGS__)

/// How a condition perturbs the chemotaxis circuit (UNSTUCK_STRATEGIES). Every strategy runs at
/// every lane width.
enum class Strategy : std::uint8_t {
#define UNSTUCK_STRATEGY_VALUE(value, ...) value,
  UNSTUCK_STRATEGIES(UNSTUCK_STRATEGY_VALUE)
#undef UNSTUCK_STRATEGY_VALUE
};
std::string_view strategy_name(Strategy s);  ///< "gated-injection", "progress-recovery", ...
/// The report's note on a strategy ("" for gated-injection, whose note the row's flags make).
std::string_view strategy_note(Strategy s);

/// A condition's behaviour flags, declared once as X(flag, ...): ConditionDef's members and
/// the step's per-lane masks (ConditionLanes, src/core/lanes/types.hpp) are made from it. The
/// gate, the weight of the injection synapses for the next step, is fixed at
/// conditions.random_weight (gate_fixed), or gate_weight(σ or 0, c or 0) from the stasis level σ
/// and the cyclic level c of the detectors flagged (gate_stasis, gate_cyclic), with the
/// recurrence detector's level r (docs/spec/recurrence.md) in the place of c (gate_recurrence),
/// or 0 if none is. inject: uniform [−a, a] into LMI and RMI each step, a =
/// conditions.injection_amplitude. motor_noise: uniform [−a, a] into LM and RM each step,
/// ungated, a = conditions.noise_amplitude.
#define UNSTUCK_CONDITION_FLAGS(X, ...) \
  X(gate_fixed, __VA_ARGS__)            \
  X(gate_stasis, __VA_ARGS__)           \
  X(gate_cyclic, __VA_ARGS__)           \
  X(gate_recurrence, __VA_ARGS__)       \
  X(inject, __VA_ARGS__)                \
  X(motor_noise, __VA_ARGS__)

/// A condition's row of the paper's Table 1 ("Escaping Static and Cyclic Behavior in Autonomous
/// Agents"): trials run, how many found all food, and the mean and sd of their steps where the
/// paper gives them.
struct PaperRow {
  int trials = 100;
  int found_all = 0;
  std::optional<double> mean = std::nullopt, sd = std::nullopt;
  /// Where the row comes from when not from Table 1 itself (empty for Table 1), as the
  /// report says it: "from its text (...)".
  std::string_view note = {};
};

/// One condition. Every field has a default, so a row names only what it sets.
struct ConditionDef {
  std::string_view name = {};   ///< "stasis+cyclic": the CLI, results.json, the journal, files
  std::string_view label = {};  ///< for figures, captions and the report
  std::uint32_t colour = 0x000000;  ///< 0xRRGGBB in every multi-condition figure
  bool dashed = false;  ///< its survival curve is dashed, so curves differ by more than colour
  std::optional<PaperRow> paper = std::nullopt;  ///< the paper's result, if it ran this condition
  /// The row's behaviour: UNSTUCK_CONDITION_FLAGS, each false unless set.
#define UNSTUCK_DECLARE_FLAG(flag, ...) bool flag = false;
  UNSTUCK_CONDITION_FLAGS(UNSTUCK_DECLARE_FLAG)
#undef UNSTUCK_DECLARE_FLAG
  Strategy strategy = Strategy::gated_injection;
  /// The condition slot derive_seed() takes: each trial's seed is derive_seed(seed, stream,
  /// trial), so a row keeps its trials' seeds wherever it sits in the table. Unique.
  std::uint64_t stream = 0;
  bool timeline = false;  ///< the report draws its typical trial against time too

  /// No random draws and a gate that is always 0: a trial can reach a fixed point that every
  /// later step repeats (the reactive fixed-point shortcut applies).
  constexpr bool deterministic() const {
    return strategy == Strategy::gated_injection && !gate_fixed && !gate_stasis && !gate_cyclic &&
           !gate_recurrence && !inject && !motor_noise;
  }
};

/// A condition: an index into condition_table(), cheap to copy, compare and store per lane.
/// The default is the table's first row.
class Condition {
 public:
  constexpr Condition() = default;
  /// Row `index` of the table (throws std::out_of_range past its end).
  static Condition at(std::size_t index);

  constexpr std::size_t index() const { return index_; }
  const ConditionDef& def() const;
  std::string_view name() const { return def().name; }
  bool deterministic() const { return def().deterministic(); }
  friend constexpr bool operator==(Condition, Condition) = default;

 private:
  constexpr explicit Condition(std::uint8_t index) : index_(index) {}
  std::uint8_t index_ = 0;
};

/// The conditions, in the order every output lists them (the built-in table unless a
/// ConditionTableOverride is alive).
std::span<const ConditionDef> condition_table();
/// Every condition of the table, in its order.
std::vector<Condition> all_conditions();
/// The rows with a paper row (the paper's experiment), in the table's order: what `reproduce`
/// and ExperimentConfig run unless told which.
std::vector<Condition> paper_conditions();
std::optional<Condition> parse_condition(std::string_view name);
/// The names, for messages: "reactive, random, stasis, stasis+noise or stasis+cyclic".
std::string condition_choices();

/// Why a table is not one the step and the outputs can run (empty if it is): at least one row
/// and at most 256; names unique, of lower-case letters, digits, '+' and '-'; labels not empty;
/// streams unique; a gate either fixed or from the detectors, the cyclic or the recurrence level
/// (not both) only with the stasis level (the lane step's gate masks); colours 0xRRGGBB and
/// unique; a paper row's counts in range.
std::string condition_table_error(std::span<const ConditionDef> table);

/// For tests: makes `table` the condition table while it lives (it must outlive this), after
/// checking it with condition_table_error (std::invalid_argument if it fails). Not to be
/// created while another thread reads conditions.
class ConditionTableOverride {
 public:
  explicit ConditionTableOverride(std::span<const ConditionDef> table);
  ~ConditionTableOverride();
  ConditionTableOverride(const ConditionTableOverride&) = delete;
  ConditionTableOverride& operator=(const ConditionTableOverride&) = delete;

 private:
  std::span<const ConditionDef> previous_;
};

}  // namespace unstuck
