// detectors.json of `unstuck evaluate` and unstuck.evaluate(): the configuration, the labelling,
// the counts and every detector's sweep with intervals (include/unstuck/evaluation.hpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "unstuck/evaluation.hpp"

namespace unstuck {

/// detectors.json: the configuration, the labels' counts and every detector's sweep.
nlohmann::ordered_json evaluation_to_json(const EvaluationResult& r, const std::string& command);

}  // namespace unstuck
