#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>

#include "condition_text.hpp"
#include "plot.hpp"

namespace unstuck::render {

std::string base64(const std::string& in) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                       (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                       (static_cast<unsigned char>(in[i + 1]) << 8);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

std::string steps_text(double v) {
  return std::isfinite(v) ? with_commas(std::llround(v)) : "&ndash;";
}
std::string steps_text(const std::optional<double>& v) {
  return v ? steps_text(*v) : "&ndash;";
}

const char* kStyle = R"(
body { font-family: "DejaVu Sans", Verdana, sans-serif; max-width: 1150px; margin: 2em auto;
       padding: 0 1em; color: #111; line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.95em; }
th, td { border: 1px solid #bbb; padding: 0.3em 0.7em; text-align: right; }
th { background: #f0f0f0; }
td.name, th.name { text-align: left; }
th.group { text-align: center; }
td.sig { color: #0072B2; font-weight: bold; text-align: left; }
td.ns { color: #555; text-align: left; }
code, pre { font-family: "DejaVu Sans Mono", monospace; background: #f5f5f5; }
pre { padding: 0.6em; overflow-x: auto; white-space: pre-wrap; word-break: break-all; }
figure { margin: 1.5em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.95em; margin-top: 0.4em; }
dl.run { display: grid; grid-template-columns: max-content auto; gap: 0.2em 1em; }
dl.run dt { font-weight: bold; }
dl.run dd { margin: 0; }
)";

}  // namespace

std::string replay_paragraph(const ReportFigure& f) {
  if (f.replay.empty() && f.replay_command.empty()) return "";
  std::string o = "<p class=\"replay\">";
  if (!f.replay.empty())
    o += "<a href=\"" + html_escape(f.replay) + "\">Watch this trial</a>: an animated replay " +
         "(written with <code>" + html_escape(f.replay_command) + "</code>).";
  else
    o += "Watch this trial: <code>" + html_escape(f.replay_command) +
         "</code> writes its animated replay.";
  return o + "</p>\n";
}

std::string report_html(const ExperimentResult& r, const ReportInputs& in) {
  std::ostringstream o;
  const auto& cfg = r.config;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>unstuck: reproduction of Table 1 (seed " << cfg.seed << ")</title>\n"
    << "<style>" << kStyle << "</style>\n</head>\n<body>\n"
    << "<h1>Escaping static and cyclic behaviour: the experiment, redrawn</h1>\n"
    << "<p>A forager controlled by a chemotaxis CTRNN must find four food patches in an arena "
       "with a barrier. The conditions differ in how random current reaches its motors:</p>\n"
    << "<ul>\n";
  for (const ConditionResult& c : r.conditions) {
    const ConditionDef& d = c.condition.def();
    o << "<li><strong>" << html_escape(std::string(d.label)) << "</strong>: "
      << html_escape(condition_note(d, in.conditions)) << "</li>\n";
  }
  o << "</ul>\n<p>This page was written by <code>unstuck reproduce</code>; the numbers come from "
       "this run, beside the paper's.</p>\n";

  o << "<h2>Run</h2>\n<dl class=\"run\">\n"
    << "<dt>Command</dt><dd><code>" << html_escape(in.command) << "</code></dd>\n"
    << "<dt>Experiment seed</dt><dd>" << cfg.seed << "</dd>\n"
    << "<dt>Trials</dt><dd>" << cfg.trials << " per condition</dd>\n"
    << "<dt>Step limit</dt><dd>" << with_commas(cfg.max_steps) << " steps per trial</dd>\n"
    << "<dt>Scenario</dt><dd>" << html_escape(in.scenario) << "</dd>\n"
    << "<dt>Steps simulated</dt><dd>" << with_commas(r.total_steps) << " in ";
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.1f", r.wall_seconds);
  o << secs << " s</dd>\n</dl>\n"
    << "<p>Every trial is deterministic from its seed; the seeds of all trials are in "
       "<code>results.json</code> beside this page. Re-run a single trial with <code>unstuck "
       "run --condition NAME --seed "
    << cfg.seed << " --trial K" << (cfg.starts == Starts::shared ? " --starts shared" : "")
    << "</code>.</p>\n";
  if (!r.complete)
    o << "<p><strong>This run was stopped early: unfinished trials are left out.</strong></p>\n";

  o << "<h2>Table 1: foraging time</h2>\n"
    << "<p>Steps to find and eat all four patches, over the trials that did.</p>\n"
    << "<table>\n<tr><th class=\"name\" rowspan=\"2\">condition</th>"
       "<th class=\"group\" colspan=\"3\">this run</th>"
       "<th class=\"group\" colspan=\"3\">paper</th></tr>\n"
    << "<tr><th>found all</th><th>mean</th><th>sd</th><th>found all</th><th>mean</th>"
       "<th>sd</th></tr>\n";
  std::string notes, not_run;
  for (const ConditionResult& c : r.conditions) {
    const ConditionDef& d = c.condition.def();
    const std::string label = html_escape(std::string(d.label));
    o << "<tr><td class=\"name\">" << label << "</td><td>" << c.found_all << " / "
      << c.runs.size() << "</td><td>"
      << (c.found_all > 0 ? steps_text(c.steps.mean) : "&ndash;") << "</td><td>"
      << (c.found_all > 1 ? steps_text(c.steps.sd) : "&ndash;") << "</td>";
    if (const std::optional<PaperRow>& p = d.paper) {
      o << "<td>" << p->found_all << " / " << p->trials << "</td><td>" << steps_text(p->mean)
        << "</td><td>" << steps_text(p->sd) << "</td></tr>\n";
      if (!p->note.empty())
        notes += " The paper's " + label + " row is " + html_escape(std::string(p->note)) + ".";
    } else {
      o << "<td>&ndash;</td><td>&ndash;</td><td>&ndash;</td></tr>\n";
      not_run += (not_run.empty() ? "" : ", ") + label;
    }
  }
  if (!not_run.empty()) notes += " The paper did not run " + not_run + ".";
  o << "</table>\n";
  if (!notes.empty()) o << "<p>" << notes.substr(1) << "</p>\n";

  o << "<h3>Trials that did not find all food</h3>\n<p>Classified from each failed trial's "
       "last steps: <em>stasis</em> if the agent stayed in a small box (stuck in place), "
       "<em>cycle</em> if it stayed in a larger box while turning round and round, "
       "<em>other</em> otherwise.</p>\n<table>\n<tr><th class=\"name\">condition</th>"
       "<th>stasis</th><th>cycle</th><th>other</th><th>numerical</th></tr>\n";
  for (const ConditionResult& c : r.conditions) {
    std::map<Failure, int> n;
    for (const TrialResult& t : c.runs)
      if (t.failure != Failure::none && t.steps > 0) ++n[t.failure];
    o << "<tr><td class=\"name\">" << html_escape(std::string(c.condition.def().label))
      << "</td><td>" << n[Failure::stasis] << "</td><td>" << n[Failure::cycle] << "</td><td>"
      << n[Failure::other] << "</td><td>" << n[Failure::numerical] << "</td></tr>\n";
  }
  o << "</table>\n";

  o << "<h2>Welch's t-tests</h2>\n<p>On the mean steps of the trials that found all food; "
       "two-sided, significant at &alpha; = 0.05. The paper finds every difference significant "
       "except stasis against stasis+cyclic.</p>\n<table>\n<tr><th class=\"name\">a</th>"
       "<th class=\"name\">b</th><th>t</th><th>df</th><th>p</th><th class=\"name\"></th></tr>\n";
  for (const Comparison& c : r.comparisons) {
    o << "<tr><td class=\"name\">" << html_escape(std::string(c.a.def().label))
      << "</td><td class=\"name\">" << html_escape(std::string(c.b.def().label)) << "</td>";
    if (!c.test) {
      o << "<td>&ndash;</td><td>&ndash;</td><td>&ndash;</td><td class=\"ns\">too few trials "
           "found all</td></tr>\n";
      continue;
    }
    char t[32], df[32], p[32];
    std::snprintf(t, sizeof t, "%.3f", c.test->t);
    std::snprintf(df, sizeof df, "%.1f", c.test->df);
    std::snprintf(p, sizeof p, "%.3g", c.test->p);
    const bool sig = c.test->p < 0.05;
    o << "<td>" << t << "</td><td>" << df << "</td><td>" << p << "</td><td class=\""
      << (sig ? "sig\">significant" : "ns\">not significant") << "</td></tr>\n";
  }
  o << "</table>\n";

  o << "<h2>Figures</h2>\n";
  for (const std::string& note : in.notes) o << "<p>" << html_escape(note) << "</p>\n";
  for (const ReportFigure& f : in.figures) {
    o << "<figure id=\"" << html_escape(f.id) << "\">\n<img alt=\"" << html_escape(f.title)
      << "\" width=\"" << std::lround(f.width) << "\" src=\"data:image/png;base64,"
      << base64(f.png) << "\">\n<figcaption><strong>" << html_escape(f.title)
      << ".</strong> " << html_escape(f.caption) << " (Vector version: <code>figures/"
      << html_escape(f.id) << ".svg</code>.)</figcaption>\n"
      << replay_paragraph(f) << "</figure>\n";
  }
  o << "<h2>Regenerate</h2>\n<pre>" << html_escape(in.command) << "</pre>\n"
    << "<p>See <code>docs/figures.md</code> in the unstuck repository for what each figure "
       "shows.</p>\n</body>\n</html>\n";
  return o.str();
}

}  // namespace unstuck::render
