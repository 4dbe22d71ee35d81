#include "plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace unstuck::render {

void set_colour(cairo_t* cr, Rgb c, double alpha) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

void clear_background(cairo_t* cr, double width, double height) {
  cairo_save(cr);
  set_colour(cr, kWhite);
  cairo_rectangle(cr, 0, 0, width, height);
  cairo_fill(cr);
  cairo_restore(cr);
}

void set_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

double text_width(cairo_t* cr, const std::string& text, double size, bool bold) {
  set_font(cr, size, bold);
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  return e.x_advance;
}

void draw_text(cairo_t* cr, double x, double y, const std::string& text, double size, HAlign h,
               VAlign v, bool bold, double angle) {
  set_font(cr, size, bold);
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  cairo_font_extents_t f;
  cairo_font_extents(cr, &f);
  double dx = 0.0;
  if (h == HAlign::centre) dx = -e.x_advance / 2;
  if (h == HAlign::right) dx = -e.x_advance;
  double dy = 0.0;  // from the anchor to the baseline
  if (v == VAlign::top) dy = f.ascent * 0.8;
  if (v == VAlign::middle) dy = f.ascent * 0.35;
  if (v == VAlign::bottom) dy = -f.descent;
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  cairo_move_to(cr, dx, dy);
  cairo_show_text(cr, text.c_str());
  cairo_restore(cr);
  cairo_new_path(cr);  // show_text leaves a current point a later arc would join
}

namespace {

double axis_fraction(const Axis& a, double v) {
  double f;
  if (a.log) {
    const double lo = std::log10(a.lo), hi = std::log10(a.hi);
    f = (std::log10(std::max(v, 1e-300)) - lo) / (hi - lo);
  } else {
    f = (v - a.lo) / (a.hi - a.lo);
  }
  return a.reversed ? 1.0 - f : f;
}

}  // namespace

double PlotArea::px(double v) const { return left + axis_fraction(x, v) * (right - left); }
double PlotArea::py(double v) const { return bottom - axis_fraction(y, v) * (bottom - top); }

std::vector<double> nice_ticks(const Axis& a, int max_ticks) {
  std::vector<double> ticks;
  const double lo = std::min(a.lo, a.hi), hi = std::max(a.lo, a.hi);
  if (a.log) {
    for (int k = static_cast<int>(std::floor(std::log10(lo)));
         k <= static_cast<int>(std::ceil(std::log10(hi))); ++k) {
      const double v = std::pow(10.0, k);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
    }
    return ticks;
  }
  const double span = hi - lo;
  if (!(span > 0)) return {lo};
  const double raw = span / std::max(1, max_ticks);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (span / step <= max_ticks) break;
  }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return ticks;
}

std::string tick_label(const Axis& a, double v) {
  if (a.log) {
    const int k = static_cast<int>(std::lround(std::log10(v)));
    if (k >= 0 && k <= 6) return with_commas(std::llround(v));
    return "1e" + std::to_string(k);
  }
  if (std::abs(v - std::round(v)) < 1e-9 && std::abs(v) >= 1) return with_commas(std::llround(v));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void draw_axes(cairo_t* cr, const PlotArea& p, const AxesStyle& s) {
  cairo_save(cr);
  const auto xt = nice_ticks(p.x, s.max_x_ticks);
  const auto yt = nice_ticks(p.y, s.max_y_ticks);
  if (s.grid) {
    set_colour(cr, kLightGrey);
    cairo_set_line_width(cr, 0.6);
    for (double v : xt) {
      cairo_move_to(cr, p.px(v), p.top);
      cairo_line_to(cr, p.px(v), p.bottom);
    }
    for (double v : yt) {
      cairo_move_to(cr, p.left, p.py(v));
      cairo_line_to(cr, p.right, p.py(v));
    }
    cairo_stroke(cr);
  }
  set_colour(cr, okabe_ito::black);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, p.left, p.top, p.right - p.left, p.bottom - p.top);
  cairo_stroke(cr);
  const double tick = 4.0;
  for (double v : xt) {
    cairo_move_to(cr, p.px(v), p.bottom);
    cairo_line_to(cr, p.px(v), p.bottom + tick);
  }
  for (double v : yt) {
    cairo_move_to(cr, p.left, p.py(v));
    cairo_line_to(cr, p.left - tick, p.py(v));
  }
  cairo_stroke(cr);
  if (s.x_labels) {
    for (double v : xt)
      draw_text(cr, p.px(v), p.bottom + tick + 2, tick_label(p.x, v), s.font, HAlign::centre,
                VAlign::top);
    if (!p.x.label.empty())
      draw_text(cr, (p.left + p.right) / 2, p.bottom + tick + 6 + 1.9 * s.font, p.x.label,
                s.font, HAlign::centre, VAlign::top);
  }
  double widest = 0;
  for (double v : yt) {
    const std::string label = tick_label(p.y, v);
    widest = std::max(widest, text_width(cr, label, s.font));
    draw_text(cr, p.left - tick - 3, p.py(v), label, s.font, HAlign::right, VAlign::middle);
  }
  if (!p.y.label.empty())
    draw_text(cr, p.left - tick - 8 - widest - 0.4 * s.font, (p.top + p.bottom) / 2, p.y.label,
              s.font, HAlign::centre, VAlign::bottom, false, -M_PI / 2);
  cairo_restore(cr);
}

void draw_marker(cairo_t* cr, Marker m, double x, double y, double size, Rgb c, double lw) {
  cairo_save(cr);
  cairo_new_path(cr);
  cairo_set_line_width(cr, lw);
  const double h = size / 2;
  switch (m) {
    case Marker::line:
    case Marker::dashed_line:
      if (m == Marker::dashed_line) {
        const double dash[] = {4.0, 2.5};
        cairo_set_dash(cr, dash, 2, 0);
      }
      set_colour(cr, c);
      cairo_set_line_width(cr, std::max(lw, 2.0));
      cairo_move_to(cr, x - h, y);
      cairo_line_to(cr, x + h, y);
      cairo_stroke(cr);
      break;
    case Marker::band:
      set_colour(cr, c, 0.35);
      cairo_rectangle(cr, x - h, y - h / 2, size, h);
      cairo_fill(cr);
      break;
    case Marker::disc:
      set_colour(cr, c);
      cairo_arc(cr, x, y, h * 0.7, 0, 2 * M_PI);
      cairo_fill(cr);
      break;
    case Marker::ring:
      set_colour(cr, c);
      cairo_arc(cr, x, y, h * 0.6, 0, 2 * M_PI);
      cairo_stroke(cr);
      break;
    case Marker::square:
      set_colour(cr, c);
      cairo_rectangle(cr, x - h * 0.6, y - h * 0.6, h * 1.2, h * 1.2);
      cairo_fill(cr);
      break;
    case Marker::cross:
      set_colour(cr, c);
      cairo_move_to(cr, x - h * 0.6, y - h * 0.6);
      cairo_line_to(cr, x + h * 0.6, y + h * 0.6);
      cairo_move_to(cr, x + h * 0.6, y - h * 0.6);
      cairo_line_to(cr, x - h * 0.6, y + h * 0.6);
      cairo_stroke(cr);
      break;
    case Marker::plus:
      set_colour(cr, c);
      cairo_move_to(cr, x - h * 0.7, y);
      cairo_line_to(cr, x + h * 0.7, y);
      cairo_move_to(cr, x, y - h * 0.7);
      cairo_line_to(cr, x, y + h * 0.7);
      cairo_stroke(cr);
      break;
    case Marker::triangle:
      set_colour(cr, c);
      cairo_move_to(cr, x, y - h * 0.7);
      cairo_line_to(cr, x + h * 0.7, y + h * 0.55);
      cairo_line_to(cr, x - h * 0.7, y + h * 0.55);
      cairo_close_path(cr);
      cairo_stroke(cr);
      break;
  }
  cairo_restore(cr);
}

double draw_legend(cairo_t* cr, double x, double y, double max_width,
                   const std::vector<LegendItem>& items, double font) {
  const double swatch = 1.8 * font, gap = 0.5 * font, spacing = 1.4 * font,
               row = 1.5 * font;
  double cx = x, cy = y + row / 2;
  for (const LegendItem& item : items) {
    const double w = swatch + gap + text_width(cr, item.label, font);
    if (cx > x && cx + w > x + max_width) {
      cx = x;
      cy += row;
    }
    draw_marker(cr, item.marker, cx + swatch / 2, cy, item.marker == Marker::line ||
                                                              item.marker == Marker::dashed_line ||
                                                              item.marker == Marker::band
                                                          ? swatch
                                                          : font,
                item.colour);
    set_colour(cr, okabe_ito::black);
    draw_text(cr, cx + swatch + gap, cy, item.label, font, HAlign::left, VAlign::middle);
    cx += w + spacing;
  }
  return cy + row / 2 - y;
}

int wrapped_lines(const std::string& text, double size, double max_width, bool bold) {
  cairo_surface_t* scratch = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
  cairo_t* cr = cairo_create(scratch);
  std::istringstream words(text);
  std::string word, line;
  int lines = 0;
  while (words >> word) {
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_width(cr, candidate, size, bold) > max_width) {
      ++lines;
      line = word;
    } else {
      line = candidate;
    }
  }
  if (!line.empty()) ++lines;
  cairo_destroy(cr);
  cairo_surface_destroy(scratch);
  return lines;
}

double draw_wrapped(cairo_t* cr, double x, double y, double max_width, const std::string& text,
                    double size, bool bold) {
  std::istringstream words(text);
  std::string word, line;
  auto flush = [&] {
    draw_text(cr, x, y, line, size, HAlign::left, VAlign::baseline, bold);
    y += 1.35 * size;
    line.clear();
  };
  while (words >> word) {
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_width(cr, candidate, size, bold) > max_width) {
      flush();
      line = word;
    } else {
      line = candidate;
    }
  }
  if (!line.empty()) flush();
  return y;
}

}  // namespace unstuck::render
