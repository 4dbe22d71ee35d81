// results.json: the experiment's outcome, in the layout the README documents.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "unstuck/experiment.hpp"

namespace unstuck {

/// A condition's paper row as results.json records it: {found_all, mean_steps, sd_steps}, null
/// for a condition the paper did not run.
nlohmann::ordered_json paper_json(const std::optional<PaperRow>& paper);

/// The condition table, as `unstuck conditions --json` prints it: {"conditions": [row, ...]},
/// each row's ConditionDef fields by their names (colour as "#rrggbb", strategy by
/// strategy_name), deterministic(), and paper (as paper_json, plus trials and note; null if
/// none).
nlohmann::ordered_json conditions_to_json();

/// The results document. `command` is the command line that produced it.
nlohmann::ordered_json results_to_json(const ExperimentResult& result, const std::string& command,
                                       std::uint64_t scenario_hash);

/// Hash of a scenario's TOML text (FNV-1a 64), recorded so that results name their world.
std::uint64_t scenario_hash(const std::string& scenario_toml);

}  // namespace unstuck
