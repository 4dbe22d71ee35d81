#include "benchmark_report.hpp"

#include <array>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "plot.hpp"
#include "times_figure.hpp"

namespace unstuck::render {

namespace {

constexpr double kFont = 13.0;

std::string percent(double rate) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100.0 * rate);
  return text;
}

std::string label(Condition c) {
  return std::string(c.def().label);
}

}  // namespace

FigureSpec benchmark_rates_figure(const BenchmarkOutcome& b) {
  FigureSpec f;
  f.id = "found-all";
  f.title = "Found-all rate by arena family and condition";
  f.caption = "Per family, and over all " + std::to_string(b.arenas.size()) +
              " arenas: the mean over arenas of the fraction of a condition's " +
              std::to_string(b.trials) +
              " trials that found all food (point), with its 95 % percentile bootstrap "
              "interval over arenas (bar; " +
              std::to_string(b.summary.bootstrap_resamples) +
              " resamples of the arenas within each family). Step limit " +
              with_commas(b.max_steps) + ", benchmark seed " + std::to_string(b.seed) + ".";
  f.width = 1100;
  f.height = 520;
  f.draw = [b, caption = f.caption](cairo_t* cr, double width, double height) {
    clear_background(cr, width, height);
    std::vector<std::string> groups;
    std::vector<const std::vector<BenchmarkConditionSummary>*> data;
    for (const BenchmarkFamilySummary& fs : b.summary.families) {
      groups.push_back(std::string(arena_family_name(fs.family)));
      data.push_back(&fs.conditions);
    }
    groups.push_back("all arenas");
    data.push_back(&b.summary.overall);
    const double n = static_cast<double>(groups.size());
    PlotArea area{80,
                  50,
                  width - 30,
                  height - 160,
                  Axis{0.0, n, false, "arena family"},
                  Axis{0.0, 1.0, false, "found-all rate (mean over arenas)"}};
    set_colour(cr, okabe_ito::black);
    draw_text(cr, 80, 28, "Found-all rate by arena family and condition", 16.0, HAlign::left,
              VAlign::baseline, true);
    AxesStyle style;
    style.font = kFont;
    style.x_labels = false;
    style.max_x_ticks = 0;
    draw_axes(cr, area, style);
    const std::size_t k = b.conditions.size();
    for (std::size_t g = 0; g < groups.size(); ++g) {
      set_colour(cr, okabe_ito::black);
      draw_text(cr, area.px(g + 0.5), area.bottom + 18, groups[g], kFont, HAlign::centre,
                VAlign::top, g + 1 == groups.size());
      if (g > 0) {
        set_colour(cr, kLightGrey);
        cairo_set_line_width(cr, 1.0);
        cairo_move_to(cr, area.px(static_cast<double>(g)), area.top);
        cairo_line_to(cr, area.px(static_cast<double>(g)), area.bottom);
        cairo_stroke(cr);
      }
      for (std::size_t c = 0; c < k; ++c) {
        const BenchmarkConditionSummary& s = (*data[g])[c];
        const double x = area.px(g + (c + 1.0) / (k + 1.0));
        const Rgb colour = condition_colour(s.condition);
        set_colour(cr, colour);
        cairo_set_line_width(cr, 2.0);
        cairo_move_to(cr, x, area.py(s.interval.low));
        cairo_line_to(cr, x, area.py(s.interval.high));
        cairo_move_to(cr, x - 4, area.py(s.interval.low));
        cairo_line_to(cr, x + 4, area.py(s.interval.low));
        cairo_move_to(cr, x - 4, area.py(s.interval.high));
        cairo_line_to(cr, x + 4, area.py(s.interval.high));
        cairo_stroke(cr);
        draw_marker(cr, Marker::disc, x, area.py(s.found_all_rate), 8.0, colour);
      }
    }
    std::vector<LegendItem> legend;
    for (Condition c : b.conditions)
      legend.push_back({label(c), condition_colour(c), Marker::disc});
    const double legend_height =
        draw_legend(cr, area.left, area.bottom + 45, area.right - area.left, legend, kFont);
    set_colour(cr, okabe_ito::black);
    draw_wrapped(cr, area.left, area.bottom + 70 + legend_height, area.right - area.left, caption,
                 kFont);
  };
  return f;
}

FigureSpec benchmark_survival_figure(const BenchmarkOutcome& b, ArenaFamily family) {
  const std::string name(arena_family_name(family));
  int arenas = 0;
  for (const BenchmarkArena& a : b.arenas) arenas += a.family == family ? 1 : 0;
  FigureSpec f;
  f.id = "survival-" + name;
  f.title = "Fraction still searching: " + name;
  f.caption =
      "Kaplan-Meier estimate of the fraction of trials still searching for food against "
      "steps, each condition's " +
      std::to_string(b.trials) + " trials in each of the " + std::to_string(arenas) + " " + name +
      (arenas == 1 ? " arena" : " arenas") +
      " pooled; a trial that did not find all food is censored at the step limit (" +
      with_commas(b.max_steps) + ").";
  f.width = 760;
  f.height = 480;
  f.draw = [b, family, name, caption = f.caption](cairo_t* cr, double width, double height) {
    clear_background(cr, width, height);
    double lo = static_cast<double>(b.max_steps);
    for (const auto& rows : b.rows) {
      if (rows.front().arena.family != family) continue;
      for (const BenchmarkRow& r : rows)
        for (const SurvivalObservation& o : r.times) lo = std::min(lo, std::max(1.0, o.time));
    }
    lo = std::pow(10.0, std::floor(std::log10(lo)));
    const double hi = std::max(lo * 10.0, static_cast<double>(b.max_steps));
    PlotArea area{80,
                  50,
                  width - 50,
                  height - 170,
                  Axis{lo, hi, true, "steps (log scale)"},
                  Axis{0.0, 1.0, false, "fraction of trials still searching"}};
    set_colour(cr, okabe_ito::black);
    draw_text(cr, 80, 28, "Fraction still searching: " + name, 16.0, HAlign::left, VAlign::baseline,
              true);
    AxesStyle style;
    style.font = kFont;
    draw_axes(cr, area, style);
    std::vector<LegendItem> legend;
    for (std::size_t c = 0; c < b.conditions.size(); ++c) {
      std::vector<SurvivalObservation> pooled;
      for (const auto& rows : b.rows) {
        if (rows.front().arena.family == family)
          pooled.insert(pooled.end(), rows[c].times.begin(), rows[c].times.end());
      }
      const Rgb colour = condition_colour(b.conditions[c]);
      const bool dashed = condition_dashed(b.conditions[c]);
      cairo_save(cr);
      cairo_rectangle(cr, area.left, area.top - 3, area.right - area.left,
                      area.bottom - area.top + 6);
      cairo_clip(cr);
      set_colour(cr, colour);
      cairo_set_line_width(cr, 2.2);
      double s = 1.0;
      cairo_move_to(cr, area.left, area.py(1.0));
      for (const SurvivalStep& d : kaplan_meier(pooled)) {
        cairo_line_to(cr, area.px(d.time), area.py(s));
        cairo_line_to(cr, area.px(d.time), area.py(d.survival));
        s = d.survival;
      }
      double end = lo;
      for (const SurvivalObservation& o : pooled) end = std::max(end, o.time);
      cairo_line_to(cr, area.px(end), area.py(s));
      if (dashed) {
        const double dash[] = {7.0, 4.0};
        cairo_set_dash(cr, dash, 2, 0);
      }
      cairo_stroke(cr);
      cairo_restore(cr);
      legend.push_back(
          {label(b.conditions[c]), colour, dashed ? Marker::dashed_line : Marker::line});
    }
    const double legend_height =
        draw_legend(cr, area.left, area.bottom + 50, area.right - area.left, legend, kFont);
    set_colour(cr, okabe_ito::black);
    draw_wrapped(cr, area.left, area.bottom + 75 + legend_height, area.right - area.left, caption,
                 kFont);
  };
  return f;
}

std::string benchmark_html(const BenchmarkOutcome& b, const std::string& command,
                           const std::vector<ReportFigure>& figures) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>unstuck benchmark (seed " << b.seed << ")</title>\n<style>\n"
    << "body { font-family: \"DejaVu Sans\", Verdana, sans-serif; max-width: 1150px; "
       "margin: 2em auto; padding: 0 1em; color: #111; line-height: 1.45; }\n"
    << "h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ccc; }\n"
    << "table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.95em; }\n"
    << "th, td { border: 1px solid #bbb; padding: 0.3em 0.7em; text-align: right; }\n"
    << "th { background: #f0f0f0; } td.name, th.name { text-align: left; }\n"
    << "code, pre { font-family: \"DejaVu Sans Mono\", monospace; background: #f5f5f5; }\n"
    << "pre { padding: 0.6em; white-space: pre-wrap; word-break: break-all; }\n"
    << "figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }\n"
    << "</style>\n</head>\n<body>\n<h1>unstuck benchmark</h1>\n"
    << "<p>Every condition on arenas drawn from families; one row per arena and condition, each "
       "exactly the trials of <code>unstuck reproduce --scenario arenas/FILE --seed "
    << b.seed << " --trials " << b.trials << " --max-steps " << b.max_steps
    << " --conditions NAME</code>" << (b.starts == Starts::shared ? " <code>--starts shared</code>" : "")
    << ", with the condition's own <code>--set KEY=VALUE</code> where it has settings of its "
       "own (the arena files are beside this page; <code>benchmark.json</code> has every row "
       "and its command).</p>\n";
  std::string families;
  for (ArenaFamily f : b.families)
    families += (families.empty() ? "" : ", ") + std::string(arena_family_name(f));
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.1f", b.wall_seconds);
  o << "<h2>Run</h2>\n<table>\n"
    << "<tr><td class=\"name\">command</td><td class=\"name\"><code>" << html_escape(command)
    << "</code></td></tr>\n<tr><td class=\"name\">benchmark seed</td><td class=\"name\">" << b.seed
    << "</td></tr>\n<tr><td class=\"name\">families</td><td class=\"name\">"
    << html_escape(families) << " (" << b.arenas_per_family
    << " arenas each; the paper family's one arena has no seed)</td></tr>\n"
    << "<tr><td class=\"name\">arenas</td><td class=\"name\">" << b.arenas.size() << "</td></tr>\n"
    << "<tr><td class=\"name\">trials</td><td class=\"name\">" << b.trials
    << " per arena and condition</td></tr>\n<tr><td class=\"name\">step limit</td><td "
       "class=\"name\">"
    << with_commas(b.max_steps)
    << "</td></tr>\n<tr><td class=\"name\">steps</td><td class=\"name\">"
    << with_commas(b.total_steps) << " (the last session took " << secs
    << " s)</td></tr>\n<tr><td class=\"name\">starts</td><td class=\"name\">"
    << (b.starts == Starts::shared
            ? "shared (paired: trial k of every condition in an arena starts from the same pose)"
            : "independent (each condition draws its own starts)")
    << "</td></tr>\n</table>\n";
  bool any_settings = false;
  for (const auto& own : b.condition_settings) any_settings = any_settings || !own.empty();
  if (any_settings) {
    o << "<h2>Conditions' own settings</h2>\n<p>On top of each arena's file, as its rows' "
         "commands give them (<code>--set</code>); the other conditions run at their "
         "defaults.</p>\n<table>\n<tr><th class=\"name\">condition</th><th "
         "class=\"name\">settings</th></tr>\n";
    for (std::size_t c = 0; c < b.conditions.size() && c < b.condition_settings.size(); ++c) {
      if (b.condition_settings[c].empty()) continue;
      std::string text;
      for (const std::string& setting : b.condition_settings[c])
        text += (text.empty() ? "" : "<br>") + html_escape(setting);
      o << "<tr><td class=\"name\">" << html_escape(label(b.conditions[c]))
        << "</td><td class=\"name\"><code>" << text << "</code></td></tr>\n";
    }
    o << "</table>\n";
  }

  auto summary_table = [&](const std::vector<BenchmarkConditionSummary>& rows) {
    o << "<table>\n<tr><th class=\"name\">condition</th><th>arenas</th><th>found all</th>"
         "<th>95 % interval</th><th>mean rank</th></tr>\n";
    for (const BenchmarkConditionSummary& s : rows) {
      char rank[32];
      std::snprintf(rank, sizeof rank, "%.2f", s.mean_rank);
      o << "<tr><td class=\"name\">" << html_escape(label(s.condition)) << "</td><td>" << s.arenas
        << "</td><td>" << percent(s.found_all_rate) << "</td><td>" << percent(s.interval.low)
        << " &ndash; " << percent(s.interval.high) << "</td><td>" << rank << "</td></tr>\n";
    }
    o << "</table>\n";
  };
  o << "<h2>Summary</h2>\n<p>Found all: the mean over arenas of the fraction of a condition's "
       "trials that found all food; the 95 % percentile bootstrap interval resamples arenas "
       "within each family ("
    << b.summary.bootstrap_resamples
    << " resamples); mean rank: per arena the conditions are ranked by found-all rate, 1 the "
       "highest, ties sharing their mean rank.</p>\n<h3>All arenas</h3>\n";
  summary_table(b.summary.overall);
  for (const BenchmarkFamilySummary& f : b.summary.families) {
    o << "<h3>" << arena_family_name(f.family) << "</h3>\n";
    summary_table(f.conditions);
  }

  o << "<h2>Tests</h2>\n";
  if (b.summary.friedman) {
    const FriedmanResult& f = *b.summary.friedman;
    char text[160];
    std::snprintf(text, sizeof text, "&chi;&sup2; = %.3f, df = %.0f, p = %.3g", f.statistic, f.df,
                  f.p);
    o << "<p>Friedman test over " << f.blocks << " arenas (blocks) and " << f.treatments
      << " conditions (treatments), on the found-all rates, corrected for ties: " << text
      << ".</p>\n";
  } else {
    o << "<p>No Friedman test: it needs at least two arenas and two conditions.</p>\n";
  }
  if (!b.summary.pairs.empty()) {
    o << "<p>Wilcoxon signed-rank tests of each pair of conditions over the arenas (two-sided; "
         "zero differences dropped; exact p without ties up to 50 arenas, else the normal "
         "approximation), Holm-adjusted over the "
      << b.summary.pairs.size()
      << " pairs.</p>\n<table>\n<tr><th class=\"name\">a</th><th "
         "class=\"name\">b</th><th>n</th><th>W+</th><th>W&minus;</th><th>p</th><th>p "
         "(Holm)</th></tr>\n";
    for (const BenchmarkPairTest& t : b.summary.pairs) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "<td>%d</td><td>%.1f</td><td>%.1f</td><td>%.3g%s</td><td>%.3g</td>", t.test.n,
                    t.test.w_plus, t.test.w_minus, t.test.p, t.test.exact ? "" : " (z)", t.p_holm);
      o << "<tr><td class=\"name\">" << html_escape(label(t.a)) << "</td><td class=\"name\">"
        << html_escape(label(t.b)) << "</td>" << text << "</tr>\n";
    }
    o << "</table>\n";
  }
  if (!b.summary.speed.empty()) {
    o << "<h3 id=\"speed\">Speed by pair</h3>\n<p>Per arena, the ratio of the two conditions' "
         "Kaplan&ndash;Meier medians of the steps to find all food, a's over b's (below 1: a "
         "finds all food sooner), over the arenas where both medians are defined; the median of "
         "those ratios with its 95 % percentile bootstrap interval ("
      << b.summary.bootstrap_resamples
      << " resamples of those arenas within each family). The log-rank test is stratified by "
         "arena over every trial (not finding all food censored at the steps run; z &gt; 0: a's "
         "events come sooner), Holm-adjusted over the "
      << b.summary.speed.size()
      << " pairs.</p>\n<table>\n<tr><th class=\"name\">a</th><th class=\"name\">b</th>"
         "<th>arenas with both medians</th><th>median ratio</th><th>95 % interval</th>"
         "<th>log-rank z</th><th>p</th><th>p (Holm)</th></tr>\n";
    for (const BenchmarkSpeedPair& t : b.summary.speed) {
      char ratio[64] = "&ndash;", interval[96] = "&ndash;", rest[160];
      if (t.ratio) std::snprintf(ratio, sizeof ratio, "%.3f", *t.ratio);
      if (t.interval)
        std::snprintf(interval, sizeof interval, "%.3f &ndash; %.3f", t.interval->low,
                      t.interval->high);
      std::snprintf(rest, sizeof rest, "<td>%.2f</td><td>%.3g</td><td>%.3g</td>", t.log_rank.z,
                    t.log_rank.p, t.p_holm);
      o << "<tr><td class=\"name\">" << html_escape(label(t.a)) << "</td><td class=\"name\">"
        << html_escape(label(t.b)) << "</td><td>" << t.arenas << "</td><td>" << ratio
        << "</td><td>" << interval << "</td>" << rest << "</tr>\n";
    }
    o << "</table>\n";
  }
  // progress-recovery's rungs, per condition of that strategy over every arena.
  bool any_rungs = false;
  for (std::size_t c = 0; c < b.conditions.size(); ++c) {
    long long trials = 0, failed = 0, gave_up = 0;
    std::array<long long, 4> rungs{};
    bool has = false;
    for (const auto& arena_rows : b.rows) {
      if (c >= arena_rows.size() || !arena_rows[c].has_rungs) continue;
      const BenchmarkRow& r = arena_rows[c];
      has = true;
      trials += r.trials;
      for (std::size_t i = 0; i < 4; ++i) rungs[i] += r.rungs[i];
      failed += r.rung_failures;
      gave_up += r.gave_up;
    }
    if (!has) continue;
    if (!any_rungs) {
      o << "<h3 id=\"rungs\">Recovery rungs</h3>\n<p>The rungs the recovery started over "
           "every arena's trials (a trial's count, then the mean a trial in brackets): clear, "
           "spin, wait, back up; the rungs that failed (a blocked back-up) and the times the "
           "retries ran out (gave up).</p>\n<table>\n<tr><th class=\"name\">condition</th>"
           "<th>trials</th><th>clear</th><th>spin</th><th>wait</th><th>back up</th>"
           "<th>failed</th><th>gave up</th></tr>\n";
      any_rungs = true;
    }
    const double n = trials > 0 ? static_cast<double>(trials) : 1.0;
    auto cell = [&](long long count) {
      char text[96];
      std::snprintf(text, sizeof text, "<td>%s (%.2f)</td>", with_commas(count).c_str(),
                    count / n);
      return std::string(text);
    };
    o << "<tr><td class=\"name\">" << html_escape(label(b.conditions[c])) << "</td><td>"
      << with_commas(trials) << "</td>" << cell(rungs[0]) << cell(rungs[1]) << cell(rungs[2])
      << cell(rungs[3]) << cell(failed) << cell(gave_up) << "</tr>\n";
  }
  if (any_rungs) o << "</table>\n";

  o << "<h2>Figures</h2>\n";
  for (const ReportFigure& f : figures) {
    o << "<figure id=\"" << html_escape(f.id) << "\">\n<img alt=\"" << html_escape(f.title)
      << "\" width=\"" << std::lround(f.width) << "\" src=\"data:image/png;base64," << base64(f.png)
      << "\">\n<figcaption><strong>" << html_escape(f.title) << ".</strong> "
      << html_escape(f.caption) << " (Vector version: <code>figures/" << html_escape(f.id)
      << ".svg</code>.)</figcaption>\n"
      << replay_paragraph(f) << "</figure>\n";
  }

  o << "<h2>Rows</h2>\n<table>\n<tr><th class=\"name\">family</th><th>arena seed</th><th "
       "class=\"name\">condition</th><th>found all</th><th>mean steps</th><th>median steps "
       "(KM)</th><th>patches eaten</th><th>numerical faults</th></tr>\n";
  for (const auto& rows : b.rows) {
    for (const BenchmarkRow& r : rows) {
      char eaten[32];
      std::snprintf(eaten, sizeof eaten, "%.2f", r.patches_eaten_mean);
      o << "<tr><td class=\"name\">" << arena_family_name(r.arena.family) << "</td><td>"
        << (r.arena.family == ArenaFamily::paper ? std::string("&ndash;")
                                                 : std::to_string(r.arena.seed))
        << "</td><td class=\"name\">" << html_escape(label(r.condition)) << "</td><td>"
        << r.found_all << " / " << r.trials << "</td><td>"
        << (r.mean_steps ? with_commas(std::llround(*r.mean_steps)) : "&ndash;") << "</td><td>"
        << (r.median_steps ? with_commas(std::llround(*r.median_steps)) : "&ndash;") << "</td><td>"
        << eaten << "</td><td>" << r.numerical << "</td></tr>\n";
    }
  }
  o << "</table>\n<h2>Regenerate</h2>\n<pre>" << html_escape(command)
    << "</pre>\n<p>See <code>docs/benchmark.md</code> in the unstuck repository.</p>\n"
       "</body>\n</html>\n";
  return o.str();
}

}  // namespace unstuck::render
