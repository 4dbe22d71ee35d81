// How a condition perturbs the agent, in words, from its row of the condition table: the
// sentence the path figures' captions and the report give each condition.
#pragma once

#include <string>

#include "unstuck/forager.hpp"

namespace unstuck::render {

/// What reaches the motors under `condition`, with the scenario's amplitudes, e.g. "The stasis
/// and cycle detectors together open the gate." One or two sentences.
std::string condition_note(const ConditionDef& condition, const ConditionParams& params);

}  // namespace unstuck::render
