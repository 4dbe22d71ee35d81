#include "times_figure.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace unstuck::render {

namespace {

constexpr double kFont = 12.0;

double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(sorted.size() - 1, i + 1);
  return sorted[i] + (pos - static_cast<double>(i)) * (sorted[j] - sorted[i]);
}

// A deterministic jitter in [−0.5, 0.5) per trial: the golden-ratio sequence spreads points.
double jitter(int trial) {
  const double v = std::fmod(0.5 + trial * 0.6180339887498949, 1.0);
  return v - 0.5;
}

void stroke_dashed(cairo_t* cr, bool dashed) {
  if (dashed) {
    const double dash[] = {7.0, 3.5};
    cairo_set_dash(cr, dash, 2, 0);
  }
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
}

}  // namespace

Rgb condition_colour(Condition c) {
  return Rgb::hex(c.def().colour);
}

bool condition_dashed(Condition c) {
  return c.def().dashed;
}

SurvivalCurve survival_curve(const std::vector<TrialResult>& runs) {
  std::vector<std::pair<long long, bool>> t;  // (steps, found all)
  for (const TrialResult& r : runs)
    if (r.steps > 0) t.emplace_back(r.steps, r.found_all);
  // At equal steps events come before censorings, the usual Kaplan–Meier convention.
  std::sort(t.begin(), t.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : a.second > b.second;
  });
  SurvivalCurve curve;
  double s = 1.0;
  std::size_t at_risk = t.size();
  for (std::size_t i = 0; i < t.size();) {
    std::size_t j = i, events = 0, censored = 0;
    while (j < t.size() && t[j].first == t[i].first) (t[j].second ? events : censored)++, ++j;
    if (events > 0) {
      s *= 1.0 - static_cast<double>(events) / static_cast<double>(at_risk);
      curve.drops.push_back({static_cast<double>(t[i].first), s});
    }
    if (censored > 0) curve.censored.push_back({static_cast<double>(t[i].first), s});
    at_risk -= events + censored;
    i = j;
  }
  return curve;
}

void draw_times_figure(cairo_t* cr, double width, double height, const ExperimentResult& result,
                       const std::string& title, const std::string& caption) {
  clear_background(cr, width, height);
  set_colour(cr, okabe_ito::black);
  draw_text(cr, 80, 26, title, 15.0, HAlign::left, VAlign::baseline, true);

  const double limit = static_cast<double>(result.config.max_steps);
  double lo = limit;
  for (const ConditionResult& cr_ : result.conditions)
    for (const TrialResult& r : cr_.runs)
      if (r.steps > 0) lo = std::min(lo, static_cast<double>(r.steps));
  lo = std::pow(10.0, std::floor(std::log10(std::max(1.0, lo))));
  const double hi = limit * 1.8;
  const double top = 64, bottom = height - 175;
  const double mid = width * 0.5;

  // Left: steps to find all food per condition.
  const std::size_t n = result.conditions.size();
  PlotArea box{90, top, mid - 20, bottom,
               Axis{0.0, static_cast<double>(std::max<std::size_t>(n, 1)), false, ""},
               Axis{lo, hi, true, "steps to find all food (log scale)"}};
  AxesStyle bs;
  bs.font = kFont;
  bs.x_labels = false;
  draw_axes(cr, box, bs);
  cairo_save(cr);
  const double dash[] = {5.0, 3.0};
  cairo_set_dash(cr, dash, 2, 0);
  set_colour(cr, kGrey);
  cairo_set_line_width(cr, 1.0);
  cairo_move_to(cr, box.left, box.py(limit));
  cairo_line_to(cr, box.right, box.py(limit));
  cairo_stroke(cr);
  cairo_restore(cr);
  set_colour(cr, kGrey);
  draw_text(cr, box.right - 4, box.py(limit) - 3, "step limit", 11.0, HAlign::right,
            VAlign::bottom);
  const double slot = (box.right - box.left) / std::max<std::size_t>(n, 1);
  for (std::size_t i = 0; i < n; ++i) {
    const ConditionResult& c = result.conditions[i];
    const Rgb colour = condition_colour(c.condition);
    const double cx = box.px(i + 0.5), half = slot * 0.28;
    std::vector<double> found;
    int censored = 0;
    for (const TrialResult& r : c.runs) {
      if (r.found_all) found.push_back(static_cast<double>(r.steps));
      else if (r.steps > 0) ++censored;
    }
    std::sort(found.begin(), found.end());
    cairo_save(cr);
    if (found.size() >= 2) {
      const double q1 = quantile(found, 0.25), q2 = quantile(found, 0.5),
                   q3 = quantile(found, 0.75), iqr = q3 - q1;
      const double wlo = *std::lower_bound(found.begin(), found.end(), q1 - 1.5 * iqr);
      const double whi = *(std::upper_bound(found.begin(), found.end(), q3 + 1.5 * iqr) - 1);
      set_colour(cr, colour, 0.18);
      cairo_rectangle(cr, cx - half, box.py(q3), 2 * half, box.py(q1) - box.py(q3));
      cairo_fill_preserve(cr);
      set_colour(cr, okabe_ito::black);
      cairo_set_line_width(cr, 1.2);
      cairo_stroke(cr);
      cairo_set_line_width(cr, 2.4);
      cairo_move_to(cr, cx - half, box.py(q2));
      cairo_line_to(cr, cx + half, box.py(q2));
      cairo_stroke(cr);
      cairo_set_line_width(cr, 1.2);
      cairo_move_to(cr, cx, box.py(q3));
      cairo_line_to(cr, cx, box.py(whi));
      cairo_move_to(cr, cx - half / 2, box.py(whi));
      cairo_line_to(cr, cx + half / 2, box.py(whi));
      cairo_move_to(cr, cx, box.py(q1));
      cairo_line_to(cr, cx, box.py(wlo));
      cairo_move_to(cr, cx - half / 2, box.py(wlo));
      cairo_line_to(cr, cx + half / 2, box.py(wlo));
      cairo_stroke(cr);
    }
    for (const TrialResult& r : c.runs) {
      if (r.steps <= 0) continue;
      const int trial = static_cast<int>(&r - c.runs.data());
      const double x = cx + jitter(trial) * 2 * half * 0.9;
      if (r.found_all) {
        set_colour(cr, colour, 0.65);
        cairo_arc(cr, x, box.py(static_cast<double>(r.steps)), 2.4, 0, 2 * M_PI);
        cairo_fill(cr);
      } else {
        draw_marker(cr, Marker::triangle, x, box.py(limit) - 8, 8.0, colour, 1.0);
      }
    }
    if (!found.empty()) {  // this run's mean and the paper's
      draw_marker(cr, Marker::square, cx + half + 9, box.py(c.steps.mean), 9.0,
                  okabe_ito::black);
    }
    const std::optional<PaperRow>& p = c.condition.def().paper;
    if (p && p->mean) {
      set_colour(cr, okabe_ito::black);
      cairo_set_line_width(cr, 1.5);
      draw_marker(cr, Marker::cross, cx - half - 8, box.py(*p->mean), 9.0, okabe_ito::black, 1.6);
    }
    cairo_restore(cr);
    set_colour(cr, okabe_ito::black);
    draw_text(cr, cx, box.bottom + 8, std::string(c.condition.def().label), kFont,
              HAlign::centre, VAlign::top);
    draw_text(cr, cx, box.bottom + 24,
              std::to_string(found.size()) + "/" + std::to_string(c.runs.size()) + " found all",
              10.0, HAlign::centre, VAlign::top);
    if (censored > 0)
      draw_text(cr, cx, box.bottom + 38, std::to_string(censored) + " cut off", 10.0,
                HAlign::centre, VAlign::top);
  }
  draw_legend(cr, box.left, bottom + 60, box.right - box.left,
              {{"a trial (found all food)", kGrey, Marker::disc},
               {"a trial cut off at the step limit", kGrey, Marker::triangle},
               {"mean of this run", okabe_ito::black, Marker::square},
               {"paper's mean (Table 1)", okabe_ito::black, Marker::cross},
               {"box: quartiles, median; whiskers: 1.5 IQR", kGrey, Marker::band}},
              kFont);

  // Right: the fraction still searching.
  PlotArea sv{mid + 70, top, width - 28, bottom, Axis{lo, hi, true, "steps (log scale)"},
              Axis{0.0, 1.0, false, "fraction of trials still searching"}};
  AxesStyle ss;
  ss.font = kFont;
  draw_axes(cr, sv, ss);
  cairo_save(cr);
  cairo_set_dash(cr, dash, 2, 0);
  set_colour(cr, kGrey);
  cairo_set_line_width(cr, 1.0);
  cairo_move_to(cr, sv.px(limit), sv.top);
  cairo_line_to(cr, sv.px(limit), sv.bottom);
  cairo_stroke(cr);
  cairo_restore(cr);
  set_colour(cr, kGrey);
  draw_text(cr, sv.px(limit) - 4, sv.top + 4, "step limit", 11.0, HAlign::right, VAlign::top, false,
            0.0);
  std::vector<LegendItem> legend;
  for (const ConditionResult& c : result.conditions) {
    const SurvivalCurve curve = survival_curve(c.runs);
    const Rgb colour = condition_colour(c.condition);
    const bool dashed = condition_dashed(c.condition);
    cairo_save(cr);
    cairo_rectangle(cr, sv.left, sv.top - 3, sv.right - sv.left, sv.bottom - sv.top + 6);
    cairo_clip(cr);
    set_colour(cr, colour);
    cairo_set_line_width(cr, 2.2);
    double s = 1.0;
    cairo_move_to(cr, sv.left, sv.py(1.0));
    for (const SurvivalPoint& d : curve.drops) {
      cairo_line_to(cr, sv.px(d.step), sv.py(s));
      cairo_line_to(cr, sv.px(d.step), sv.py(d.fraction));
      s = d.fraction;
    }
    double end = 0;
    for (const TrialResult& r : c.runs) end = std::max(end, static_cast<double>(r.steps));
    if (end > 0) cairo_line_to(cr, sv.px(end), sv.py(s));
    stroke_dashed(cr, dashed);
    for (const SurvivalPoint& p : curve.censored) {  // "+" marks the censored trials
      const double x = sv.px(p.step), y = sv.py(p.fraction);
      cairo_set_line_width(cr, 2.0);
      cairo_move_to(cr, x - 6, y);
      cairo_line_to(cr, x + 6, y);
      cairo_move_to(cr, x, y - 6);
      cairo_line_to(cr, x, y + 6);
      cairo_stroke(cr);
    }
    cairo_restore(cr);
    legend.push_back({std::string(c.condition.def().label), colour,
                      dashed ? Marker::dashed_line : Marker::line});
  }
  legend.push_back({"censored: cut off at the step limit", okabe_ito::black, Marker::plus});
  draw_legend(cr, sv.left, bottom + 50, sv.right - sv.left, legend, kFont);
  set_colour(cr, okabe_ito::black);
  draw_wrapped(cr, 80, height - 40, width - 110, caption, kFont);
}

}  // namespace unstuck::render
