// unstuck.run_trial and unstuck.run_experiment (simulation_binding.cpp).
#pragma once

#include <nanobind/nanobind.h>

namespace unstuck::python {

/// Adds run_trial and run_experiment to the module.
void bind_simulation(nanobind::module_& m);

}  // namespace unstuck::python
