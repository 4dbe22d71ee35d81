// `unstuck evaluate`'s page: the ROC-style figure (miss rate against false-alarm rate, one curve
// per detector over its threshold sweep, its default marked, a panel per outcome horizon),
// evaluate.html around it and the table the command prints.
#pragma once

#include <cairo.h>

#include <string>

#include "unstuck/evaluation.hpp"

namespace unstuck::render {

inline constexpr double kEvaluateWidth = 1200.0;   ///< [pt]
inline constexpr double kEvaluateHeight = 520.0;  ///< [pt]

void draw_evaluate_figure(cairo_t* cr, double width, double height, const EvaluationResult& r);

/// The table at each detector's default threshold, one per horizon, as Markdown: what
/// `unstuck evaluate` prints and docs/detectors.md shows.
std::string evaluate_table(const EvaluationResult& r);

/// The page: the command, the labelling rule, the table at each detector's default threshold
/// per horizon and the figure (PNG bytes, embedded). Self-contained: no script, no network.
/// `view_flags` (" --set K=V") go into the commands that replay its traces, `scenario_file`
/// (empty: the built-in) is the paper family's arena.
std::string evaluate_html(const EvaluationResult& r, const std::string& command,
                          const std::string& figure_png, const std::string& view_flags = "",
                          const std::string& scenario_file = "");

}  // namespace unstuck::render
