// Checks of a valid scenario that warn rather than refuse: what a scenario file allows but a
// user rarely means.
#pragma once

#include <ostream>
#include <string>

#include "unstuck/forager.hpp"

namespace unstuck {

/// Writes one warning line to `out` for every patch that the body cannot reach from the start
/// region (unstuck/reachability.hpp: a flood fill at the body's radius; a patch named here is
/// certainly out of reach). Such a scenario is valid (sealing the food away is a way to make
/// every trial run to its step limit), but no trial of it can find all food. `source` names the
/// scenario. Returns the number of unreachable patches.
int warn_unreachable_patches(const Scenario& scenario, const std::string& source,
                             std::ostream& out);

}  // namespace unstuck
