// The arena (the paper's Figure 2) and a trial's path over it (its Figures 3 to 5), drawn to
// scale: 1 length unit is the same number of points along x and y.
#pragma once

#include <cairo.h>

#include <optional>
#include <string>
#include <vector>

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
/// The part of arena_layout that does not depend on the caption (everything but legend_top
/// and height, which are 0): where the arena goes. Measures no text, so it touches no Cairo
/// state and may be called on any thread.
ArenaLayout arena_frame(const Scenario& scenario, double width = 720.0);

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

/// What draw_path_figure takes from a record: the path as chronological runs of one Driver,
/// snapped to a 0.5 pt grid with segments already drawn in the same colour dropped (so a trial
/// that loops for 10^6 steps costs no more than the pixels it covers), its first and last
/// samples, and the patches. Preparing it draws nothing and touches no Cairo state, so it can
/// run on any thread, once for both the SVG and the PNG of a figure; the samples can then go.
struct PathDrawing {
  struct Run {
    Driver driver;
    std::vector<Vec2> points;  ///< [pt], in the figure
  };
  PlotArea arena;  ///< the layout's arena it was prepared for
  std::vector<Run> runs;
  std::optional<PathSample> first, last;
  std::vector<EatenEvent> eaten;
  std::vector<PatchState> final_patches;
};
/// `layout`: arena_frame or arena_layout of the figure (only where the arena goes matters).
PathDrawing prepare_path_drawing(const ArenaLayout& layout, const Scenario& scenario,
                                 const PathRecord& record);
/// draw_path_figure of a prepared path; the same drawing as from its record. Throws
/// std::logic_error if `layout` puts the arena elsewhere than the layout it was prepared for.
void draw_path_figure(cairo_t* cr, const ArenaLayout& layout, const ForagerModel& model,
                      const PathDrawing& path, const std::string& title,
                      const std::string& caption);

}  // namespace unstuck::render
