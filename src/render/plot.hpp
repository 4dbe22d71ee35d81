// Drawing helpers shared by the figures: the colour palette, text, axes with ticks and labels,
// and legends. Everything is in Cairo user units (points; 1 pt = 1 CSS px at 100%).
#pragma once

#include <cairo.h>

#include <cstdint>
#include <string>
#include <vector>

#include "number_text.hpp"

namespace unstuck::render {

struct Rgb {
  double r = 0, g = 0, b = 0;
  static constexpr Rgb hex(std::uint32_t v) {
    return {((v >> 16) & 0xff) / 255.0, ((v >> 8) & 0xff) / 255.0, (v & 0xff) / 255.0};
  }
};

/// Okabe & Ito's palette, distinct for the common colour-vision deficiencies.
namespace okabe_ito {
inline constexpr Rgb black = Rgb::hex(0x000000);
inline constexpr Rgb orange = Rgb::hex(0xE69F00);
inline constexpr Rgb sky_blue = Rgb::hex(0x56B4E9);
inline constexpr Rgb bluish_green = Rgb::hex(0x009E73);
inline constexpr Rgb yellow = Rgb::hex(0xF0E442);
inline constexpr Rgb blue = Rgb::hex(0x0072B2);
inline constexpr Rgb vermillion = Rgb::hex(0xD55E00);
inline constexpr Rgb reddish_purple = Rgb::hex(0xCC79A7);
}  // namespace okabe_ito
inline constexpr Rgb kWhite = Rgb::hex(0xFFFFFF);
inline constexpr Rgb kGrey = Rgb::hex(0x777777);
inline constexpr Rgb kLightGrey = Rgb::hex(0xDDDDDD);

void set_colour(cairo_t* cr, Rgb c, double alpha = 1.0);
/// Fills the whole surface with white, so PNGs are not transparent.
void clear_background(cairo_t* cr, double width, double height);

enum class HAlign { left, centre, right };
enum class VAlign { top, middle, baseline, bottom };

/// The figures' font, DejaVu Sans (falls back to any sans-serif face).
void set_font(cairo_t* cr, double size, bool bold = false);
/// Draws text at (x, y) with the current colour; angle [rad] rotates about the anchor.
void draw_text(cairo_t* cr, double x, double y, const std::string& text, double size,
               HAlign h = HAlign::left, VAlign v = VAlign::baseline, bool bold = false,
               double angle = 0.0);
double text_width(cairo_t* cr, const std::string& text, double size, bool bold = false);

/// One axis: a linear or log10 mapping of [lo, hi] to the plot's extent.
struct Axis {
  double lo = 0.0, hi = 1.0;
  bool log = false;
  std::string label;  ///< with units, e.g. "steps"
  bool reversed = false;  ///< hi at the left/top end (the arena's y-down axis is not)
};

/// A rectangle of the figure [pt] with an axis along x and one along y.
struct PlotArea {
  double left = 0, top = 0, right = 1, bottom = 1;
  Axis x, y;
  double px(double v) const;  ///< figure x [pt] of data x
  double py(double v) const;  ///< figure y [pt] of data y (lo at the bottom unless reversed)
};

/// Ticks at "nice" values (1, 2, 5 × 10^k; decades on a log axis) within [lo, hi].
std::vector<double> nice_ticks(const Axis& axis, int max_ticks);
std::string tick_label(const Axis& axis, double value);

struct AxesStyle {
  double font = 12.0;
  int max_x_ticks = 8;
  int max_y_ticks = 6;
  bool grid = true;
  bool x_labels = true;  ///< tick labels and axis title on x (off for stacked panels)
};
/// Frame, light grid, ticks with labels and the axis titles.
void draw_axes(cairo_t* cr, const PlotArea& area, const AxesStyle& style = {});

enum class Marker { line, dashed_line, disc, ring, square, cross, plus, triangle, band };
/// Draws a marker centred at (x, y), about `size` wide.
void draw_marker(cairo_t* cr, Marker m, double x, double y, double size, Rgb colour,
                 double line_width = 1.5);

struct LegendItem {
  std::string label;
  Rgb colour;
  Marker marker = Marker::line;
};
/// A legend of items in rows wrapping at max_width; returns its height [pt].
double draw_legend(cairo_t* cr, double x, double y, double max_width,
                   const std::vector<LegendItem>& items, double font = 12.0);

/// How many lines draw_wrapped needs for text at max_width (measured on a scratch surface).
int wrapped_lines(const std::string& text, double size, double max_width, bool bold = false);

/// Draws text wrapped at max_width starting at baseline y; returns the y after the last line.
double draw_wrapped(cairo_t* cr, double x, double y, double max_width, const std::string& text,
                    double size, bool bold = false);

}  // namespace unstuck::render
