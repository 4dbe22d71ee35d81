// report.html: one self-contained page (figures embedded as data: URIs, no scripts, no network)
// showing an experiment's Table 1 beside the paper's, the t-tests, the failures, the figures,
// and the seed and command that made them.
#pragma once

#include <string>
#include <vector>

#include "unstuck/experiment.hpp"

namespace unstuck::render {

struct ReportFigure {
  std::string id;       ///< e.g. "path-stasis+cyclic"; the SVG is linked as figures/<id>.svg
  std::string title;
  std::string caption;  ///< plain text
  std::string png;      ///< PNG bytes, embedded
  double width = 0;     ///< display width [CSS px]
  std::string replay;          ///< the trial's replay page, relative to the report, or ""
  std::string replay_command;  ///< the `unstuck view` that writes it (or would), or ""
};

/// The report's paragraph under a figure that links its trial's replay (or gives the command
/// that writes it), "" if the figure has none.
std::string replay_paragraph(const ReportFigure& f);

struct ReportInputs {
  std::string command;   ///< the command line that produced the run
  std::string scenario;  ///< which scenario ("built-in (paper)" or a file)
  ConditionParams conditions;  ///< the scenario's, for the conditions' descriptions
  std::vector<ReportFigure> figures;
  std::vector<std::string> notes;  ///< plain-text remarks (e.g. figures left out and why)
};

/// Standard base64 (RFC 4648) of bytes.
std::string base64(const std::string& bytes);
/// Text with & < > " ' escaped for HTML.
std::string html_escape(const std::string& text);

std::string report_html(const ExperimentResult& result, const ReportInputs& inputs);

}  // namespace unstuck::render
