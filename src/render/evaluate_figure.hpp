// `unstuck evaluate`'s page: the ROC-style figure (miss rate against false-alarm rate, one curve
// per detector over its threshold sweep, its default marked) and evaluate.html around it.
#pragma once

#include <cairo.h>

#include <string>

#include "evaluation.hpp"

namespace unstuck::render {

inline constexpr double kEvaluateWidth = 900.0;   ///< [pt]
inline constexpr double kEvaluateHeight = 640.0;  ///< [pt]

void draw_evaluate_figure(cairo_t* cr, double width, double height, const EvaluationResult& r);

/// The page: the command, the labelling rule's constants, the table at each detector's default
/// threshold and the figure (PNG bytes, embedded). Self-contained: no script, no network.
/// `view_flags` (" --scenario FILE --set K=V") go into the commands that replay its traces.
std::string evaluate_html(const EvaluationResult& r, const std::string& command,
                          const std::string& figure_png, const std::string& view_flags = "");

}  // namespace unstuck::render
