// The arena (the paper's Figure 2) and a trial's path over it (its Figures 3 to 5), drawn to
// scale: 1 length unit is the same number of points along x and y.
#pragma once

#include <cairo.h>

#include <optional>
#include <string>

#include "path_record.hpp"
#include "plot.hpp"
#include "unstuck/forager.hpp"

namespace unstuck::render {

/// Colours of the arena figures (Okabe–Ito).
inline constexpr Rgb kPatchColour = okabe_ito::bluish_green;
inline constexpr Rgb kBarrierColour = okabe_ito::black;
inline constexpr Rgb kChemotaxisColour = okabe_ito::blue;
inline constexpr Rgb kWeakInjectionColour = okabe_ito::orange;
inline constexpr Rgb kStrongInjectionColour = okabe_ito::vermillion;
inline constexpr Rgb kEndColour = okabe_ito::yellow;
Rgb driver_colour(Driver d);

/// Where things go in an arena figure of a scenario [pt].
struct ArenaLayout {
  double width = 0, height = 0;  ///< whole figure
  PlotArea arena;                ///< x: [0, arena width], y: [0, arena height], y down
  double scale = 1;              ///< points per length unit
  double legend_top = 0;         ///< below the arena's axis labels
  Vec2 to_figure(Vec2 world) const { return {arena.px(world.x), arena.py(world.y)}; }
};
/// The layout of an arena figure `width` points wide; its height follows the arena's aspect
/// and leaves room for the caption.
ArenaLayout arena_layout(const Scenario& scenario, const std::string& caption = "",
                         double width = 720.0);

/// Figure 2: walls, barriers, patches at their initial size, the start region, a faint log-scale
/// map of the chemical field, and (if given) the agent with its heading and chemosensors.
void draw_arena_figure(cairo_t* cr, const ArenaLayout& layout, const ForagerModel& model,
                       const std::optional<ForagerState>& agent, const std::string& title,
                       const std::string& caption);

/// Figures 3 to 5: the path of one trial, coloured by what drove the motors (Driver), start and
/// end marked, patches shown eaten (dashed outline, with the step) or left (filled).
void draw_path_figure(cairo_t* cr, const ArenaLayout& layout, const ForagerModel& model,
                      const PathRecord& record, const std::string& title,
                      const std::string& caption);

}  // namespace unstuck::render
