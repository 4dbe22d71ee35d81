// Table 1 as a picture: per condition, the steps each trial took to find all food (box plot
// with every trial as a point, trials cut off at the step limit drawn apart as censored), and
// Kaplan–Meier survival curves: the fraction of trials still searching against steps.
#pragma once

#include <cairo.h>

#include <string>
#include <vector>

#include "plot.hpp"
#include "unstuck/experiment.hpp"

namespace unstuck::render {

inline constexpr double kTimesWidth = 1200.0;  ///< [pt]
inline constexpr double kTimesHeight = 600.0;  ///< [pt]

/// Colour of a condition in every multi-condition figure (Okabe–Ito), and whether its survival
/// curve is dashed, so curves differ by more than colour.
Rgb condition_colour(Condition c);
bool condition_dashed(Condition c);

/// One step of a survival curve: after `step`, `fraction` of the trials are still searching.
struct SurvivalPoint {
  double step = 0;
  double fraction = 1;
};
struct SurvivalCurve {
  std::vector<SurvivalPoint> drops;  ///< at each step where a trial found all food
  std::vector<SurvivalPoint> censored;  ///< trials cut off (at the step limit) unfinished
};
/// Kaplan–Meier estimate from the runs: a trial that found all food is an event at its steps;
/// one that did not is censored at its steps. Unfinished runs (steps 0) are left out.
SurvivalCurve survival_curve(const std::vector<TrialResult>& runs);

void draw_times_figure(cairo_t* cr, double width, double height, const ExperimentResult& result,
                       const std::string& title, const std::string& caption);

}  // namespace unstuck::render
