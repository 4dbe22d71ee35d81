#include "evaluate_figure.hpp"

#include <algorithm>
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

std::string seconds_text(double s) {
  if (std::isnan(s)) return "-";
  if (std::isinf(s)) return "undetected";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}

std::string percent(double v) {
  if (std::isnan(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100.0 * v);
  return b;
}

std::string percent_number(double v) {
  if (std::isnan(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 100.0 * v);
  return b;
}

std::string seconds_number(double s) {
  if (std::isnan(s)) return "-";
  if (std::isinf(s)) return "undetected";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", s);
  return b;
}

// "54.5 % (52.1 – 57.0)"
std::string rate_with_interval(const Estimate& e) {
  if (std::isnan(e.value)) return "-";
  return percent(e.value) + " (" + percent_number(e.low) + " – " + percent_number(e.high) + ")";
}

// "12.3 s (10.1 – 15.0)", an infinite bound "undetected"
std::string latency_with_interval(const Estimate& e) {
  if (std::isnan(e.value)) return "-";
  if (std::isinf(e.value) && std::isinf(e.low)) return "undetected";
  return seconds_text(e.value) + " (" + seconds_number(e.low) + " – " + seconds_number(e.high) +
         ")";
}

std::string kind_text(const KindScore& k) {
  if (k.episodes == 0) return "-";
  return percent(static_cast<double>(k.undetected) / static_cast<double>(k.episodes)) + ", " +
         seconds_text(k.median_latency);
}

std::string flags_where(const DetectorDef& def) {
  char th[64];
  std::snprintf(th, sizeof th, "%s > %g%s", def.seconds ? "time" : "level", def.default_threshold,
                def.seconds ? " s" : "");
  return th;
}

std::size_t default_index(const DetectorDef& def) {
  for (std::size_t i = 0; i < def.thresholds.size(); ++i)
    if (def.thresholds[i] == def.default_threshold) return i;
  return 0;
}

}  // namespace

void draw_evaluate_figure(cairo_t* cr, double width, double height, const EvaluationResult& r) {
  clear_background(cr, width, height);
  set_colour(cr, okabe_ito::black);
  draw_text(cr, 20, 30,
            "How fast and how falsely each detector fires, at each outcome horizon H", 16,
            HAlign::left, VAlign::baseline, true);
  const std::size_t panels = std::max<std::size_t>(r.horizons.size(), 1);
  const double legend_w = 230.0, gap = 30.0;
  const double panel_w = (width - legend_w - 80.0 - gap * static_cast<double>(panels - 1)) /
                         static_cast<double>(panels);
  std::vector<LegendItem> legend;
  for (std::size_t h = 0; h < r.horizons.size(); ++h) {
    const HorizonResult& hr = r.horizons[h];
    PlotArea area;
    area.left = 70 + static_cast<double>(h) * (panel_w + gap);
    area.top = 70;
    area.right = area.left + panel_w;
    area.bottom = height - 70;
    area.x = {0.0, 1.0, false, h == 0 ? "false-alarm rate (productive steps flagged)" : ""};
    area.y = {0.0, 1.0, false, h == 0 ? "miss rate (hopeless episodes never flagged)" : ""};
    draw_axes(cr, area);
    set_colour(cr, okabe_ito::black);
    char title[96];
    std::snprintf(title, sizeof title, "H = %g s: %lld episodes", hr.horizon, hr.episodes);
    draw_text(cr, (area.left + area.right) / 2, area.top - 10, title, 12, HAlign::centre);
    for (std::size_t d = 0; d < r.detectors.size(); ++d) {
      const Style st = style_of(d);
      set_colour(cr, st.colour);
      cairo_set_line_width(cr, 2.0);
      if (st.dashed) {
        const double dash[] = {6.0, 4.0};
        cairo_set_dash(cr, dash, 2, 0.0);
      }
      bool first = true;
      for (const ThresholdScore& t : hr.scores[d]) {
        if (std::isnan(t.all.false_alarm_rate.value) || std::isnan(t.all.miss_rate.value))
          continue;
        const double x = area.px(t.all.false_alarm_rate.value), y = area.py(t.all.miss_rate.value);
        if (first)
          cairo_move_to(cr, x, y);
        else
          cairo_line_to(cr, x, y);
        first = false;
      }
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0.0);
      const ThresholdScore& t = hr.scores[d][default_index(r.detectors[d])];
      if (!std::isnan(t.all.false_alarm_rate.value) && !std::isnan(t.all.miss_rate.value))
        draw_marker(cr, Marker::disc, area.px(t.all.false_alarm_rate.value),
                    area.py(t.all.miss_rate.value), 9, st.colour);
      if (h == 0)
        legend.push_back(
            {r.detectors[d].name, st.colour, st.dashed ? Marker::dashed_line : Marker::line});
    }
  }
  set_colour(cr, okabe_ito::black);
  draw_legend(cr, width - legend_w, 80, 150, legend, 12);  // narrow: one item a row
  set_colour(cr, kGrey);
  draw_text(cr, width - legend_w, 80 + 24.0 * static_cast<double>(legend.size()) + 20,
            "disc: the default threshold", 11);
}

std::string evaluate_table(const EvaluationResult& r) {
  std::ostringstream o;
  for (const HorizonResult& h : r.horizons) {
    o << "H = " << h.horizon << " s: " << h.productive_steps << " productive, "
      << h.hopeless_steps << " hopeless, " << h.censored_steps << " censored steps; "
      << h.episodes << " hopeless episodes (" << h.stasis_episodes << " stasis, "
      << h.cycle_episodes << " cycle, " << h.other_episodes << " other)\n\n"
      << "| detector | flags where | false-alarm rate | miss rate | median latency | "
         "90th percentile | stasis: missed, median | cycle | other |\n"
      << "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (std::size_t d = 0; d < r.detectors.size(); ++d) {
      const DetectorDef& def = r.detectors[d];
      const ThresholdScore& t = h.scores[d][default_index(def)];
      o << "| " << def.name << " | " << flags_where(def) << " | "
        << rate_with_interval(t.all.false_alarm_rate) << " | "
        << rate_with_interval(t.all.miss_rate) << " | "
        << latency_with_interval(t.all.median_latency) << " | "
        << latency_with_interval(t.all.p90_latency) << " | " << kind_text(t.stasis) << " | "
        << kind_text(t.cycle) << " | " << kind_text(t.other) << " |\n";
    }
    o << "\n";
  }
  return o.str();
}

std::string evaluate_html(const EvaluationResult& r, const std::string& command,
                          const std::string& figure_png, const std::string& view_flags,
                          const std::string& scenario_file) {
  const EvaluateConfig& c = r.config;
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>unstuck evaluate: detector latency and false alarms</title>\n"
    << "<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}"
       "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;"
       "text-align:right}td.name{text-align:left}img{max-width:100%}</style>\n"
    << "</head>\n<body>\n<h1>Detector latency and false alarms</h1>\n"
    << "<p>Command: <code>" << html_escape(command) << "</code></p>\n"
    << "<p>" << r.traces << " traces: " << c.trials << " of each of";
  bool closed_loop = false;
  for (std::size_t i = 0; i < c.agents.size(); ++i) {
    o << (i ? ", " : " ") << html_escape(c.agents[i].name);
    closed_loop = closed_loop || !c.agents[i].observer();
  }
  o << " on each of " << c.arenas.size() << " arenas, at most " << c.max_steps
    << " steps each. Each step is labelled by its outcome on its trace: <em>productive</em> if "
       "the agent eats within H after it, <em>hopeless</em> if it does not, <em>censored</em> "
       "(not scored) if the trace ends first; an episode is a maximal hopeless run, its kind "
       "(stasis, cycle, other) the failure classifier's verdict on its last "
    << r.config.arenas.front().model->scenario().classify.window_steps
    << " steps (docs/detectors.md). "
    << (closed_loop ? "Some of these agents act on their own alarms: their traces are paths "
                      "the alarms changed, so what follows an alarm is not what would have "
                      "happened without it."
                    : "No agent acts on an alarm: each trace shows what happens without one.")
    << " Intervals: 95 % percentile bootstrap over traces, " << c.bootstrap << " resamples.</p>\n";
  for (const HorizonResult& h : r.horizons) {
    o << "<h2>H = " << h.horizon << " s</h2>\n<p>" << h.productive_steps << " productive, "
      << h.hopeless_steps << " hopeless, " << h.censored_steps << " censored steps; "
      << h.episodes << " hopeless episodes (" << h.stasis_episodes << " stasis, "
      << h.cycle_episodes << " cycle, " << h.other_episodes << " other).</p>\n"
      << "<table>\n<tr><th>detector</th><th>flags where</th><th>false-alarm rate</th>"
         "<th>miss rate</th><th>median latency</th><th>90th percentile</th>"
         "<th>stasis: missed, median</th><th>cycle</th><th>other</th></tr>\n";
    for (std::size_t d = 0; d < r.detectors.size(); ++d) {
      const DetectorDef& def = r.detectors[d];
      const ThresholdScore& t = h.scores[d][default_index(def)];
      o << "<tr><td class=\"name\">" << html_escape(def.name) << "</td><td>"
        << html_escape(flags_where(def)) << "</td><td>"
        << html_escape(rate_with_interval(t.all.false_alarm_rate)) << "</td><td>"
        << html_escape(rate_with_interval(t.all.miss_rate)) << "</td><td>"
        << html_escape(latency_with_interval(t.all.median_latency)) << "</td><td>"
        << html_escape(latency_with_interval(t.all.p90_latency)) << "</td><td>"
        << html_escape(kind_text(t.stasis)) << "</td><td>" << html_escape(kind_text(t.cycle))
        << "</td><td>" << html_escape(kind_text(t.other)) << "</td></tr>\n";
    }
    o << "</table>\n";
  }
  o << "<h2>Miss rate against false-alarm rate</h2>\n"
    << "<figure><img alt=\"miss rate against false-alarm rate, one curve per detector, a panel "
       "per horizon\" src=\"data:image/png;base64,"
    << base64(figure_png) << "\" width=\"" << kEvaluateWidth << "\">\n"
    << "<figcaption>Each curve sweeps one detector's threshold (detectors.json lists every "
       "point with its intervals); a disc marks its default. Lower left is better: few episodes "
       "missed, little productive time flagged. Detectors that flag the same steps draw one "
       "curve on another (nav2-progress and move_base-oscillation, whose rules differ only at "
       "exactly the radius).</figcaption></figure>\n";
  // The traces of a table row are its trials with shared starts, as `unstuck view` runs them.
  o << "<h2>Watch a trace</h2>\n<p>Trace K (K from 0 to " << c.trials - 1
    << ") of a condition of the table on an arena is its trial K with shared starts and the "
       "arena's trace seed; write the arena's scenario, then its replay (docs/viewer.md). "
       "reactive+noise is no row of the table and has no replay command.</p>\n<table>\n"
       "<tr><th class=\"name\">arena</th><th class=\"name\">replay of trace K</th></tr>\n";
  for (std::size_t a = 0; a < c.arenas.size(); ++a) {
    const EvaluationArena& arena = c.arenas[a];
    const std::string family(arena_family_name(arena.family));
    std::string file, write;
    if (arena.family == ArenaFamily::paper) {
      file = scenario_file;
    } else {
      file = family + "-" + std::to_string(arena.seed) + ".toml";
      write = "unstuck arena --family " + family + " --seed " + std::to_string(arena.seed) +
              " --write " + file + " && ";
    }
    for (const EvaluatedAgent& agent : c.agents) {
      if (!agent.row) continue;
      const std::string flags = (file.empty() ? "" : " --scenario " + shell_word(file)) + view_flags;
      std::string cmd = view_command(*agent.row, evaluation_trace_seed(c.seed, arena),
                                     0, Starts::shared, c.max_steps, flags,
                                     agent.name + "-" + family + "-K.html");
      cmd.replace(cmd.find(" --trial 0"), 10, " --trial K");
      o << "<tr><td class=\"name\">" << html_escape(family)
        << (arena.family == ArenaFamily::paper ? "" : " " + std::to_string(arena.seed))
        << "</td><td class=\"name\"><code>" << html_escape(write + cmd) << "</code></td></tr>\n";
    }
  }
  o << "</table>\n</body>\n</html>\n";
  return o.str();
}

}  // namespace unstuck::render
