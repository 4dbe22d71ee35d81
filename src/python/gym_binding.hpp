// unstuck._unstuck._ForagerEnvs, the forager's Gymnasium environments' native part
// (gym_binding.cpp).
#pragma once

#include <nanobind/nanobind.h>

namespace unstuck::python {

/// Adds _ForagerEnvs to the module.
void bind_gym(nanobind::module_& m);

}  // namespace unstuck::python
