#include "evaluate_figure.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "plot.hpp"
#include "replay.hpp"
#include "report.hpp"

namespace unstuck::render {

namespace {

// One colour and marker per detector, in evaluated_detectors' order (Okabe–Ito, dashed for the
// baselines so that curves differ by more than colour).
struct Style {
  Rgb colour;
  bool dashed;
};
Style style_of(std::size_t d) {
  static const Style styles[] = {{okabe_ito::sky_blue, false},      {okabe_ito::vermillion, false},
                                 {okabe_ito::blue, false},          {okabe_ito::orange, false},
                                 {okabe_ito::bluish_green, false},  {okabe_ito::black, true},
                                 {okabe_ito::reddish_purple, true}, {kGrey, true}};
  return styles[d % (sizeof styles / sizeof styles[0])];
}

double miss_rate(const ThresholdResult& t) {
  const std::size_t n = t.stuck_latency.size() + t.looping_latency.size();
  if (n == 0) return 0.0;
  std::size_t missed = 0;
  for (const double l : t.stuck_latency) missed += std::isinf(l);
  for (const double l : t.looping_latency) missed += std::isinf(l);
  return static_cast<double>(missed) / static_cast<double>(n);
}

double false_alarms(const EvaluationResult& r, const ThresholdResult& t) {
  return r.productive_steps > 0
             ? static_cast<double>(t.flagged_productive) / static_cast<double>(r.productive_steps)
             : 0.0;
}

std::string seconds_text(double s) {
  if (std::isnan(s)) return "-";
  if (std::isinf(s)) return "undetected";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}

std::string percent(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f %%", 100.0 * v);
  return b;
}

}  // namespace

void draw_evaluate_figure(cairo_t* cr, double width, double height, const EvaluationResult& r) {
  clear_background(cr, width, height);
  set_colour(cr, okabe_ito::black);
  draw_text(cr, 20, 30, "How fast and how falsely each detector fires", 16, HAlign::left,
            VAlign::baseline, true);
  PlotArea area;
  area.left = 80;
  area.top = 60;
  area.right = width - 260;
  area.bottom = height - 70;
  area.x = {0.0, 1.0, false, "false-alarm rate (share of productive time flagged)"};
  area.y = {0.0, 1.0, false, "miss rate (share of episodes never detected)"};
  draw_axes(cr, area);
  std::vector<LegendItem> legend;
  for (std::size_t d = 0; d < r.detectors.size(); ++d) {
    const Style st = style_of(d);
    set_colour(cr, st.colour);
    cairo_set_line_width(cr, 2.0);
    if (st.dashed) {
      const double dash[] = {6.0, 4.0};
      cairo_set_dash(cr, dash, 2, 0.0);
    }
    bool first = true;
    for (const ThresholdResult& t : r.results[d]) {
      const double x = area.px(false_alarms(r, t)), y = area.py(miss_rate(t));
      if (first)
        cairo_move_to(cr, x, y);
      else
        cairo_line_to(cr, x, y);
      first = false;
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    for (const ThresholdResult& t : r.results[d]) {
      if (t.threshold != r.detectors[d].default_threshold) continue;
      draw_marker(cr, Marker::disc, area.px(false_alarms(r, t)), area.py(miss_rate(t)), 9,
                  st.colour);
    }
    legend.push_back(
        {r.detectors[d].name, st.colour, st.dashed ? Marker::dashed_line : Marker::line});
  }
  set_colour(cr, okabe_ito::black);
  draw_legend(cr, width - 240, 70, 230, legend, 12);
  set_colour(cr, kGrey);
  draw_text(cr, width - 240, 70 + 24.0 * static_cast<double>(legend.size()) + 20,
            "disc: the default threshold", 11);
}

std::string evaluate_html(const EvaluationResult& r, const std::string& command,
                          const std::string& figure_png, const std::string& view_flags) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>unstuck evaluate: detector latency and false alarms</title>\n"
    << "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 1em}"
       "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;"
       "text-align:right}td.name{text-align:left}img{max-width:100%}</style>\n"
    << "</head>\n<body>\n<h1>Detector latency and false alarms</h1>\n"
    << "<p>Command: <code>" << html_escape(command) << "</code></p>\n"
    << "<p>" << r.traces << " traces (" << r.config.trials << " trials of each of";
  for (std::size_t i = 0; i < r.config.conditions.size(); ++i)
    o << (i ? ", " : " ") << html_escape(std::string(r.config.conditions[i].name()));
  o << "; at most " << r.config.max_steps << " steps each). Labels from the body's path alone, "
    << "windows of " << r.config.labels.window << " steps: stuck within a box "
    << r.config.labels.stuck_extent << " u wide, looping within " << r.config.labels.loop_extent
    << " u while turning " << r.config.labels.loop_turns
    << " times, no meal in either (docs/detectors.md). Steps: " << r.productive_steps
    << " productive, " << r.stuck_steps << " stuck, " << r.looping_steps
    << " looping; episodes: " << r.stuck_episodes << " stuck, " << r.looping_episodes
    << " looping.</p>\n";
  o << "<h2>At each detector's default threshold</h2>\n<table>\n<tr><th>detector</th>"
       "<th>flags where</th><th>false-alarm rate</th><th>miss rate</th><th>median latency</th>"
       "<th>90th percentile</th></tr>\n";
  for (std::size_t d = 0; d < r.detectors.size(); ++d) {
    const DetectorDef& def = r.detectors[d];
    for (const ThresholdResult& t : r.results[d]) {
      if (t.threshold != def.default_threshold) continue;
      std::vector<double> all = t.stuck_latency;
      all.insert(all.end(), t.looping_latency.begin(), t.looping_latency.end());
      char th[64];
      std::snprintf(th, sizeof th, "%s &gt; %g%s", def.seconds ? "time" : "level", t.threshold,
                    def.seconds ? " s" : "");
      o << "<tr><td class=\"name\">" << html_escape(def.name) << "</td><td>" << th << "</td><td>"
        << percent(false_alarms(r, t)) << "</td><td>" << percent(miss_rate(t)) << "</td><td>"
        << seconds_text(latency_quantile(all, 0.5)) << "</td><td>"
        << seconds_text(latency_quantile(all, 0.9)) << "</td></tr>\n";
    }
  }
  o << "</table>\n<h2>Miss rate against false-alarm rate</h2>\n"
    << "<figure><img alt=\"miss rate against false-alarm rate, one curve per detector\" "
       "src=\"data:image/png;base64,"
    << base64(figure_png) << "\" width=\"" << kEvaluateWidth << "\">\n"
    << "<figcaption>Each curve sweeps one detector's threshold (detectors.json lists every "
       "point); a disc marks its default. Lower left is better: few episodes missed, little "
       "productive time flagged. Detectors that flag the same steps draw one curve on another "
       "(nav2-progress and move_base-oscillation, whose rules differ only at exactly the "
       "radius).</figcaption></figure>\n";
  // The traces are trials of each condition, as `unstuck run` runs them: each can be watched.
  o << "<h2>Watch a trace</h2>\n<p>Trace K of a condition (K from 0 to " << r.config.trials - 1
    << ") is its trial K; its episodes, the detectors' levels and the gate can be watched in an "
       "animated replay (writing all "
    << r.traces
    << " would take tens of megabytes, so the page gives the command; "
       "docs/viewer.md):</p>\n<table>\n<tr><th>condition</th><th class=\"name\">replay of "
       "trace K</th></tr>\n";
  for (const Condition c : r.config.conditions) {
    const std::string name(c.name());
    std::string cmd = view_command(c, r.config.seed, 0, Starts::independent, r.config.max_steps,
                                   view_flags, name + "-K.html");
    cmd.replace(cmd.find(" --trial 0"), 10, " --trial K");
    o << "<tr><td class=\"name\">" << html_escape(name) << "</td><td class=\"name\"><code>"
      << html_escape(cmd) << "</code></td></tr>\n";
  }
  o << "</table>\n</body>\n</html>\n";
  return o.str();
}

}  // namespace unstuck::render
