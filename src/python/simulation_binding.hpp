// unstuck.Scenario, unstuck.run and the experiment behind unstuck.reproduce (simulation_binding.cpp).
#pragma once

#include <nanobind/nanobind.h>

namespace unstuck::python {

/// Adds Scenario, run and _reproduce_json to the module.
void bind_simulation(nanobind::module_& m);

}  // namespace unstuck::python
