#include "unstuck/conditions.hpp"

#include <array>
#include <stdexcept>

namespace unstuck {

namespace {

// The conditions, one row each, in the order every output lists them. Colours are Okabe and
// Ito's eight (src/render/plot.hpp), distinct for the common colour-vision deficiencies, then
// two of Paul Tol's muted palette (indigo, wine), made for the same: every row its own, since
// a bar chart tells them apart by colour alone; dashed curves differ by more than colour.
// Streams are the seed slots the conditions have always had, so every trial keeps its seed. The
// paper's rows are its Table 1, and the reactive row its text ("never able to find all four
// patches").
constexpr std::array kBuiltinTable = {
    ConditionDef{.name = "reactive", .label = "reactive", .colour = 0x000000, .dashed = true,
                 .paper = PaperRow{.trials = 100, .found_all = 0, .note = "from its text (\"never "
                                   "able to find all four patches\"); it reports no times for it"},
                 .stream = 0},
    ConditionDef{.name = "random", .label = "random", .colour = 0xE69F00,
                 .paper = PaperRow{.trials = 100, .found_all = 100, .mean = 25868, .sd = 12999},
                 .gate_fixed = true, .inject = true, .stream = 1},
    ConditionDef{.name = "stasis", .label = "stasis", .colour = 0x56B4E9, .dashed = true,
                 .paper = PaperRow{.trials = 100, .found_all = 90, .mean = 15074, .sd = 9476},
                 .gate_stasis = true, .inject = true, .stream = 2},
    ConditionDef{.name = "stasis+noise", .label = "stasis+noise", .colour = 0x009E73,
                 .dashed = true,
                 .paper = PaperRow{.trials = 100, .found_all = 100, .mean = 18505, .sd = 13869},
                 .gate_stasis = true, .inject = true, .motor_noise = true, .stream = 3},
    ConditionDef{.name = "stasis+cyclic", .label = "stasis+cyclic", .colour = 0xD55E00,
                 .paper = PaperRow{.trials = 100, .found_all = 100, .mean = 15438, .sd = 8587},
                 .gate_stasis = true, .gate_cyclic = true, .inject = true, .stream = 4,
                 .timeline = true},
    // Not the paper's: stasis+cyclic with the recurrence detector (docs/spec/recurrence.md) in
    // the cycle detector's place.
    ConditionDef{.name = "stasis+recurrence", .label = "stasis+recurrence", .colour = 0x0072B2,
                 .gate_stasis = true, .gate_recurrence = true, .inject = true, .stream = 9},
    // The escape strategies from the field (docs/strategies.md). No paper row: run by name.
    ConditionDef{.name = "progress+recovery", .label = "progress+recovery", .colour = 0xCC79A7,
                 .strategy = Strategy::progress_recovery, .stream = 5},
    ConditionDef{.name = "progress+random-turn", .label = "progress+random-turn",
                 .colour = 0x332288, .strategy = Strategy::progress_random_turn, .stream = 10},
    ConditionDef{.name = "reward-timeout", .label = "reward-timeout", .colour = 0x882255,
                 .dashed = true, .inject = true, .strategy = Strategy::reward_timeout,
                 .stream = 6},
    ConditionDef{.name = "levy", .label = "levy", .colour = 0xF0E442,
                 .strategy = Strategy::levy, .stream = 7},
    ConditionDef{.name = "avoid-past", .label = "avoid-past (given position)",
                 .colour = 0x999999, .dashed = true, .strategy = Strategy::avoid_past,
                 .stream = 8},
};

// The first problem of a table, as (row, what); what == nullptr if there is none.
struct TableProblem {
  std::size_t row = 0;
  const char* what = nullptr;
};

constexpr bool valid_name(std::string_view name) {
  if (name.empty()) return false;
  for (const char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '+' || c == '-')) return false;
  }
  return true;
}

constexpr TableProblem table_problem(std::span<const ConditionDef> table) {
  if (table.empty()) return {0, "the table has no rows"};
  if (table.size() > 256) return {256, "more than 256 rows (a Condition is one byte)"};
  for (std::size_t i = 0; i < table.size(); ++i) {
    const ConditionDef& d = table[i];
    if (!valid_name(d.name))
      return {i, "name: expected lower-case letters, digits, '+' and '-', not empty"};
    if (d.label.empty()) return {i, "label: expected text"};
    if (d.colour > 0xFFFFFF) return {i, "colour: expected 0xRRGGBB"};
    if (d.gate_fixed && (d.gate_stasis || d.gate_cyclic || d.gate_recurrence))
      return {i, "gate: fixed or from the detectors, not both"};
    if (d.strategy == Strategy::reward_timeout && (!d.inject || d.gate_fixed || d.gate_stasis))
      return {i, "strategy: reward-timeout sets the gate of the row's injection: expected inject "
                 "and no gate_* flag"};
    if (d.gate_cyclic && !d.gate_stasis)
      return {i, "gate: the cyclic level feeds the gate only with the stasis level"};
    if (d.gate_recurrence && !d.gate_stasis)
      return {i, "gate: the recurrence level feeds the gate only with the stasis level"};
    if (d.gate_cyclic && d.gate_recurrence)
      return {i, "gate: the cyclic or the recurrence level, not both"};
    if (d.paper && (d.paper->trials < 1 || d.paper->found_all < 0 ||
                    d.paper->found_all > d.paper->trials))
      return {i, "paper: expected 0 <= found_all <= trials, trials >= 1"};
    for (std::size_t j = 0; j < i; ++j) {
      if (table[j].name == d.name) return {i, "name: already an earlier row's"};
      if (table[j].stream == d.stream) return {i, "stream: already an earlier row's"};
      if (table[j].colour == d.colour)
        return {i, "colour: already an earlier row's (the figures tell the rows apart by it)"};
    }
  }
  return {};
}

static_assert(table_problem(kBuiltinTable).what == nullptr, "the built-in condition table");

std::span<const ConditionDef> active_table = kBuiltinTable;

}  // namespace

std::string_view strategy_name(Strategy s) {
  switch (s) {
#define UNSTUCK_STRATEGY_NAME(value, name, ...) \
  case Strategy::value:                          \
    return name;
    UNSTUCK_STRATEGIES(UNSTUCK_STRATEGY_NAME)
#undef UNSTUCK_STRATEGY_NAME
  }
  return "?";
}

std::string_view strategy_note(Strategy s) {
  switch (s) {
#define UNSTUCK_STRATEGY_NOTE(value, name, note, ...) \
  case Strategy::value:                          \
    return note;
    UNSTUCK_STRATEGIES(UNSTUCK_STRATEGY_NOTE)
#undef UNSTUCK_STRATEGY_NOTE
  }
  return "";
}

Condition Condition::at(std::size_t index) {
  if (index >= active_table.size())
    throw std::out_of_range("condition " + std::to_string(index) + ": the table has " +
                            std::to_string(active_table.size()) + " rows");
  return Condition(static_cast<std::uint8_t>(index));
}

const ConditionDef& Condition::def() const {
  return active_table[index_];
}

std::span<const ConditionDef> condition_table() {
  return active_table;
}

std::vector<Condition> all_conditions() {
  std::vector<Condition> all;
  for (std::size_t i = 0; i < active_table.size(); ++i) all.push_back(Condition::at(i));
  return all;
}

std::vector<Condition> paper_conditions() {
  std::vector<Condition> paper;
  for (std::size_t i = 0; i < active_table.size(); ++i)
    if (active_table[i].paper) paper.push_back(Condition::at(i));
  return paper;
}

std::optional<Condition> parse_condition(std::string_view name) {
  for (std::size_t i = 0; i < active_table.size(); ++i) {
    if (active_table[i].name == name) return Condition::at(i);
  }
  return std::nullopt;
}

std::string condition_choices() {
  std::string out;
  for (std::size_t i = 0; i < active_table.size(); ++i) {
    if (i > 0) out += i + 1 == active_table.size() ? " or " : ", ";
    out += active_table[i].name;
  }
  return out;
}

std::string condition_table_error(std::span<const ConditionDef> table) {
  const TableProblem p = table_problem(table);
  if (p.what == nullptr) return "";
  std::string where = "condition table, row " + std::to_string(p.row);
  if (p.row < table.size() && !table[p.row].name.empty())
    where += " (" + std::string(table[p.row].name) + ")";
  return where + ": " + p.what;
}

ConditionTableOverride::ConditionTableOverride(std::span<const ConditionDef> table)
    : previous_(active_table) {
  if (const std::string error = condition_table_error(table); !error.empty())
    throw std::invalid_argument(error);
  active_table = table;
}

ConditionTableOverride::~ConditionTableOverride() {
  active_table = previous_;
}

}  // namespace unstuck
