// One trial's internal state against time (the paper's narrative of its Figure 5 as a plot):
// stasis and cyclic levels, the gate weight, the sensory integrators LSI and RSI and the taste
// sensor TS, with the steps at which patches were eaten marked.
#pragma once

#include <cairo.h>

#include <string>

#include "path_record.hpp"
#include "unstuck/detectors.hpp"

namespace unstuck::render {

inline constexpr double kTimelineWidth = 900.0;   ///< [pt]
inline constexpr double kTimelineHeight = 790.0;  ///< [pt]

void draw_timeline_figure(cairo_t* cr, double width, double height, const PathRecord& record,
                          const GateParams& gate, double dt, const std::string& title,
                          const std::string& caption);

}  // namespace unstuck::render
