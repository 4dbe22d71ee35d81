// results.json: the experiment's outcome, in the layout the issue tracker pins (README).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "unstuck/experiment.hpp"

namespace unstuck {

/// Paper's Table 1 for a condition, where the paper reports it.
struct PaperRow {
  int found_all;
  double mean;  ///< NaN where the paper gives none
  double sd;
};
PaperRow paper_row(Condition c);

/// The results document. `command` is the command line that produced it.
nlohmann::ordered_json results_to_json(const ExperimentResult& result, const std::string& command,
                                       std::uint64_t scenario_hash);

/// Hash of a scenario's TOML text (FNV-1a 64), recorded so that results name their world.
std::uint64_t scenario_hash(const std::string& scenario_toml);

}  // namespace unstuck
