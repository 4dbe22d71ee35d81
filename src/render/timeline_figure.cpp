#include "timeline_figure.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "plot.hpp"

namespace unstuck::render {

namespace {

constexpr double kFont = 12.0;

struct Series {
  std::function<float(const PathSample&)> value;
  Rgb colour;
};

// Draws each series as its min-max envelope per half-point column, so 10^6 steps look like the
// line they are when zoomed out, without drawing 10^6 segments.
void draw_series(cairo_t* cr, const PlotArea& p, const PathRecord& rec, const Series& s) {
  const int columns = std::max(1, static_cast<int>((p.right - p.left) * 2));
  const double first = static_cast<double>(rec.first_step);
  const double span = std::max(1.0, static_cast<double>(rec.last_step()) - first);
  std::vector<float> lo(columns, INFINITY), hi(columns, -INFINITY);
  for (std::size_t k = 0; k < rec.samples.size(); ++k) {
    const int c = std::min(columns - 1, static_cast<int>(k / span * columns));
    const float v = s.value(rec.samples[k]);
    lo[c] = std::min(lo[c], v);
    hi[c] = std::max(hi[c], v);
  }
  // Empty columns (fewer samples than columns) take their left neighbour's last value.
  for (int c = 1; c < columns; ++c) {
    if (lo[c] > hi[c]) lo[c] = hi[c] = hi[c - 1];
  }
  if (lo[0] > hi[0]) return;
  auto x = [&](int c) { return p.left + (c + 0.5) * (p.right - p.left) / columns; };
  cairo_save(cr);
  cairo_rectangle(cr, p.left, p.top - 1, p.right - p.left, p.bottom - p.top + 2);
  cairo_clip(cr);
  cairo_move_to(cr, x(0), p.py(hi[0]));
  for (int c = 1; c < columns; ++c) cairo_line_to(cr, x(c), p.py(hi[c]));
  for (int c = columns - 1; c >= 0; --c) cairo_line_to(cr, x(c), p.py(lo[c]));
  cairo_close_path(cr);
  set_colour(cr, s.colour);
  cairo_set_line_width(cr, 1.3);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_fill_preserve(cr);
  cairo_stroke(cr);
  cairo_restore(cr);
}

}  // namespace

namespace {
constexpr double kLegendH = 22, kGap = 14, kTop = 64, kLeft = 80, kXAxis = 44;
}  // namespace

std::vector<PlotArea> timeline_panels(double width, double height, const PathRecord& rec,
                                      const GateParams& gate) {
  float max_gate = static_cast<float>(gate.w_max), max_si = 0.05f, max_ts = 1.0f;
  for (const PathSample& s : rec.samples) {
    max_gate = std::max(max_gate, s.gate);
    max_si = std::max({max_si, s.lsi, s.rsi});
    max_ts = std::max(max_ts, s.ts);
  }
  const double right = width - 24;
  const double caption_space = 120;
  const double panel_h = (height - kTop - caption_space - kXAxis - 4 * (kLegendH + kGap)) / 4;
  const Axis steps{static_cast<double>(rec.first_step),
                   static_cast<double>(std::max(rec.last_step(), rec.first_step + 1)), false,
                   "time [steps]"};
  const Axis ys[] = {Axis{0, 1, false, "level"}, Axis{0, max_gate * 1.05, false, "weight"},
                     Axis{0, max_si * 1.1, false, "firing rate"},
                     Axis{0, max_ts * 1.1, false, "firing rate"}};
  std::vector<PlotArea> areas;
  double y = kTop;
  for (const Axis& a : ys) {
    y += kLegendH;
    areas.push_back(PlotArea{kLeft, y, right, y + panel_h, steps, a});
    y += panel_h + kGap;
  }
  return areas;
}

void draw_timeline_figure(cairo_t* cr, double width, double height, const PathRecord& rec,
                          const GateParams& gate, double dt, const std::string& title,
                          const std::string& caption) {
  clear_background(cr, width, height);
  set_colour(cr, okabe_ito::black);
  draw_text(cr, kLeft, 26, title, 15.0, HAlign::left, VAlign::baseline, true);
  const std::vector<PlotArea> areas = timeline_panels(width, height, rec, gate);
  const double left = areas.front().left, right = areas.front().right;
  struct Panel {
    std::vector<Series> series;
    std::vector<LegendItem> legend;
  };
  std::vector<Panel> panels = {
      {{{[](const PathSample& s) { return s.stasis; }, okabe_ito::blue},
        {[](const PathSample& s) { return s.cyclic; }, okabe_ito::vermillion}},
       {{"stasis level \u03c3", okabe_ito::blue, Marker::line},
        {"cyclic level c", okabe_ito::vermillion, Marker::line},
        {"\u03c4\u03c3: stasis opens the gate", kGrey, Marker::dashed_line}}},
      {{{[](const PathSample& s) { return s.gate; }, okabe_ito::black}},
       {{"gate: weight of LMI\u2192LM and RMI\u2192RM", okabe_ito::black, Marker::line}}},
      {{{[](const PathSample& s) { return s.lsi; }, okabe_ito::bluish_green},
        {[](const PathSample& s) { return s.rsi; }, okabe_ito::reddish_purple}},
       {{"LSI (left sensory integrator)", okabe_ito::bluish_green, Marker::line},
        {"RSI (right sensory integrator)", okabe_ito::reddish_purple, Marker::line}}},
      {{{[](const PathSample& s) { return s.ts; }, okabe_ito::orange}},
       {{"TS (taste sensor: feeding)", okabe_ito::orange, Marker::line},
        {"patch eaten up", kGrey, Marker::dashed_line}}},
  };
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const PlotArea& p = areas[i];
    draw_legend(cr, left, p.top - kLegendH, right - left, panels[i].legend, kFont);
    AxesStyle style;
    style.font = kFont;
    style.max_y_ticks = 4;
    style.x_labels = i + 1 == panels.size();
    draw_axes(cr, p, style);
    if (i == 0) {
      cairo_save(cr);
      const double dash[] = {5.0, 3.0};
      cairo_set_dash(cr, dash, 2, 0);
      set_colour(cr, kGrey);
      cairo_set_line_width(cr, 1.2);
      cairo_move_to(cr, p.left, p.py(gate.tau_sigma));
      cairo_line_to(cr, p.right, p.py(gate.tau_sigma));
      cairo_stroke(cr);
      cairo_restore(cr);
    }
    for (const Series& s : panels[i].series) draw_series(cr, p, rec, s);
  }
  const double last_bottom = areas.back().bottom;
  // Patch-eaten marks through all panels, numbered as in the path figures.
  cairo_save(cr);
  const double dash[] = {4.0, 3.0};
  for (const EatenEvent& e : rec.eaten) {
    const double x = areas.front().px(static_cast<double>(e.step));
    cairo_set_dash(cr, dash, 2, 0);
    set_colour(cr, kGrey);
    cairo_set_line_width(cr, 1.0);
    for (const PlotArea& p : areas) {
      cairo_move_to(cr, x, p.top);
      cairo_line_to(cr, x, p.bottom);
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    set_colour(cr, okabe_ito::black);
    draw_text(cr, x + 2, areas.front().top + 2, std::to_string(e.patch + 1), 11.0, HAlign::left,
              VAlign::top, true);
  }
  cairo_restore(cr);
  // A second time axis in seconds under the steps.
  set_colour(cr, okabe_ito::black);
  char seconds[96];
  std::snprintf(seconds, sizeof seconds, "(1 step = %g s of simulated time)", dt);
  draw_text(cr, right, last_bottom + kXAxis + 6, seconds, 11.0, HAlign::right, VAlign::top);
  draw_wrapped(cr, left, last_bottom + kXAxis + 34, right - left, caption, kFont);
}

}  // namespace unstuck::render
