// One trial's internal state against time (the paper's narrative of its Figure 5 as a plot):
// stasis and cyclic levels, the gate weight, the sensory integrators LSI and RSI and the taste
// sensor TS, with the steps at which patches were eaten marked.
#pragma once

#include <cairo.h>

#include <string>
#include <vector>

#include "path_record.hpp"
#include "plot.hpp"
#include "unstuck/detectors.hpp"

namespace unstuck::render {

inline constexpr double kTimelineWidth = 900.0;   ///< [pt]
inline constexpr double kTimelineHeight = 790.0;  ///< [pt]

/// The four panels [pt], top to bottom: stasis and cyclic levels [0, 1]; gate weight; LSI and
/// RSI rates; TS rate. x is the step; each y axis spans its series' range.
std::vector<PlotArea> timeline_panels(double width, double height, const PathRecord& record,
                                      const GateParams& gate);

void draw_timeline_figure(cairo_t* cr, double width, double height, const PathRecord& record,
                          const GateParams& gate, double dt, const std::string& title,
                          const std::string& caption);

}  // namespace unstuck::render
