// unstuck._unstuck.fit_detectors, FitReport and FitWarning (fit_binding.cpp).
#pragma once

#include <nanobind/nanobind.h>

namespace unstuck::python {

/// Adds fit_detectors, FitReport and FitWarning to the module.
void bind_fit(nanobind::module_& m);

}  // namespace unstuck::python
