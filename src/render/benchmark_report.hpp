// The figures of `unstuck benchmark` and its benchmark.html: one self-contained page (figures
// embedded as data: URIs, no scripts, no network) with the summary tables, the tests, the
// found-all rates by family and condition, survival curves per family and a path per family.
#pragma once

#include <string>
#include <vector>

#include "benchmark_json.hpp"
#include "figure_set.hpp"
#include "report.hpp"

namespace unstuck::render {

/// Found-all rate by family (and over all arenas) and condition, with the bootstrap intervals:
/// id "found-all".
FigureSpec benchmark_rates_figure(const BenchmarkOutcome& b);

/// Kaplan–Meier curves of the steps to find all food per condition, each pooling the trials of
/// `family`'s arenas: id "survival-FAMILY".
FigureSpec benchmark_survival_figure(const BenchmarkOutcome& b, ArenaFamily family);

/// The page. `figures` in the order they are shown (their SVGs are in figures/ beside it).
std::string benchmark_html(const BenchmarkOutcome& b, const std::string& command,
                           const std::vector<ReportFigure>& figures);

}  // namespace unstuck::render
