#include "arena_figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <unordered_set>

namespace unstuck::render {

namespace {

constexpr double kFont = 12.0;
constexpr double kTitleFont = 15.0;
constexpr double kLeft = 64.0, kRight = 24.0, kTop = 44.0;
constexpr double kBelowArena = 48.0;  // x tick labels and axis title
constexpr double kLegend = 84.0;  // legend rows and the field's scale bar, above the caption

double patch_radius(const Scenario& s, double size) {
  return s.food.radius_per_sqrt_size * std::sqrt(size);
}

void draw_title(cairo_t* cr, const ArenaLayout& l, const std::string& title) {
  set_colour(cr, okabe_ito::black);
  draw_text(cr, l.arena.left, 26, title, kTitleFont, HAlign::left, VAlign::baseline, true);
}

void draw_walls_and_barriers(cairo_t* cr, const ArenaLayout& l, const Scenario& s) {
  cairo_save(cr);
  set_colour(cr, kBarrierColour);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_width(cr, 3.0);
  cairo_rectangle(cr, l.arena.left, l.arena.top, l.arena.right - l.arena.left,
                  l.arena.bottom - l.arena.top);
  cairo_stroke(cr);
  for (const Segment& b : s.arena.barriers) {
    const Vec2 a = l.to_figure(b.a), e = l.to_figure(b.b);
    cairo_move_to(cr, a.x, a.y);
    cairo_line_to(cr, e.x, e.y);
  }
  cairo_stroke(cr);
  cairo_restore(cr);
}

void draw_axes_of_arena(cairo_t* cr, const ArenaLayout& l) {
  AxesStyle style;
  style.font = kFont;
  style.grid = false;
  style.max_x_ticks = 10;
  style.max_y_ticks = 10;
  draw_axes(cr, l.arena, style);
}

void patch_label(cairo_t* cr, const ArenaLayout& l, Vec2 centre, double radius_u,
                 const std::string& text) {
  const Vec2 c = l.to_figure(centre);
  const double y = c.y - radius_u * l.scale - 4, w = text_width(cr, text, 11.0);
  // A light backing keeps the label readable over the path.
  set_colour(cr, kWhite, 0.75);
  cairo_rectangle(cr, c.x - w / 2 - 2, y - 13, w + 4, 15);
  cairo_fill(cr);
  set_colour(cr, okabe_ito::black);
  draw_text(cr, c.x, y, text, 11.0, HAlign::centre, VAlign::bottom);
}

// A disc filled with `fill` and outlined in black: the agent's body and the path's end mark.
void fill_outlined_disc(cairo_t* cr, Vec2 centre, double r, Rgb fill) {
  set_colour(cr, fill);
  cairo_arc(cr, centre.x, centre.y, r, 0, 2 * M_PI);
  cairo_fill_preserve(cr);
  set_colour(cr, okabe_ito::black);
  cairo_set_line_width(cr, 1.5);
  cairo_stroke(cr);
}

void draw_agent(cairo_t* cr, const ArenaLayout& l, const ForagerModel& model,
                const ForagerState& s, Rgb fill) {
  const double r = model.scenario().body.radius * l.scale;
  const Vec2 c = l.to_figure(s.position);
  cairo_save(cr);
  fill_outlined_disc(cr, c, r, fill);
  cairo_move_to(cr, c.x, c.y);
  cairo_line_to(cr, c.x + r * std::cos(s.heading), c.y + r * std::sin(s.heading));
  cairo_set_line_width(cr, 2.0);
  cairo_stroke(cr);
  for (const Vec2 p : {model.left_sensor(s), model.right_sensor(s)}) {
    const Vec2 q = l.to_figure(p);
    set_colour(cr, okabe_ito::reddish_purple);
    cairo_arc(cr, q.x, q.y, std::max(2.5, 0.18 * r), 0, 2 * M_PI);
    cairo_fill(cr);
  }
  cairo_restore(cr);
}

// A patch as a filled disc, or a decoy (scent without food) as a thick ring, radius r [px].
void draw_patch_disc(cairo_t* cr, Vec2 c, double r, bool decoy) {
  cairo_save(cr);
  set_colour(cr, kPatchColour);
  cairo_arc(cr, c.x, c.y, decoy ? std::max(r - 1.5, 0.5) : r, 0, 2 * M_PI);
  if (decoy) {
    cairo_set_line_width(cr, 3.0);
    cairo_stroke(cr);
  } else {
    cairo_fill(cr);
  }
  cairo_restore(cr);
}

// A faint log-scale map of Σ p_i / d_i² over the initial patches, as an image under the arena.
void draw_field(cairo_t* cr, const ArenaLayout& l, const ForagerModel& model,
                const std::vector<PatchState>& patches) {
  const Scenario& s = model.scenario();
  const int nx = std::clamp(static_cast<int>(std::ceil(s.arena.width * l.scale / 3)), 8, 400);
  const int ny = std::clamp(static_cast<int>(std::ceil(s.arena.height * l.scale / 3)), 8, 400);
  std::vector<double> logc(static_cast<std::size_t>(nx) * ny);
  double lo = INFINITY, hi = -INFINITY;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const Vec2 p{(i + 0.5) * s.arena.width / nx, (j + 0.5) * s.arena.height / ny};
      const double v = std::log10(std::max(model.concentration(patches, p), 1e-300));
      logc[static_cast<std::size_t>(j) * nx + i] = v;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, nx, ny);
  unsigned char* data = cairo_image_surface_get_data(img);
  const int stride = cairo_image_surface_get_stride(img);
  cairo_surface_flush(img);
  const Rgb tint = okabe_ito::sky_blue;
  for (int j = 0; j < ny; ++j) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(j) * stride);
    for (int i = 0; i < nx; ++i) {
      const double t = hi > lo ? (logc[static_cast<std::size_t>(j) * nx + i] - lo) / (hi - lo) : 0;
      const double a = 0.04 + 0.5 * t;  // premultiplied ARGB
      auto ch = [&](double c) { return static_cast<std::uint32_t>(std::lround(255 * c * a)); };
      row[i] = (static_cast<std::uint32_t>(std::lround(255 * a)) << 24) | (ch(tint.r) << 16) |
               (ch(tint.g) << 8) | ch(tint.b);
    }
  }
  cairo_surface_mark_dirty(img);
  cairo_save(cr);
  cairo_rectangle(cr, l.arena.left, l.arena.top, l.arena.right - l.arena.left,
                  l.arena.bottom - l.arena.top);
  cairo_clip(cr);
  cairo_translate(cr, l.arena.left, l.arena.top);
  cairo_scale(cr, (l.arena.right - l.arena.left) / nx, (l.arena.bottom - l.arena.top) / ny);
  cairo_set_source_surface(cr, img, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_BILINEAR);
  cairo_pattern_set_extend(cairo_get_source(cr), CAIRO_EXTEND_PAD);
  cairo_paint(cr);
  cairo_restore(cr);
  cairo_surface_destroy(img);
}

void draw_field_scale(cairo_t* cr, double x, double y) {
  const double w = 130, h = 11;
  cairo_pattern_t* g = cairo_pattern_create_linear(x, 0, x + w, 0);
  const Rgb t = okabe_ito::sky_blue;
  cairo_pattern_add_color_stop_rgba(g, 0, t.r, t.g, t.b, 0.04);
  cairo_pattern_add_color_stop_rgba(g, 1, t.r, t.g, t.b, 0.54);
  cairo_save(cr);
  cairo_rectangle(cr, x, y, w, h);
  cairo_set_source(cr, g);
  cairo_fill_preserve(cr);
  cairo_pattern_destroy(g);
  set_colour(cr, kGrey);
  cairo_set_line_width(cr, 0.8);
  cairo_stroke(cr);
  set_colour(cr, okabe_ito::black);
  draw_text(cr, x - 5, y + h / 2, "low", kFont, HAlign::right, VAlign::middle);
  draw_text(cr, x + w + 5, y + h / 2, "high chemical concentration \u03a3 p/d\u00b2 (log scale)",
            kFont, HAlign::left, VAlign::middle);
  cairo_restore(cr);
}

void draw_caption(cairo_t* cr, const ArenaLayout& l, double y, const std::string& caption) {
  set_colour(cr, okabe_ito::black);
  draw_wrapped(cr, l.arena.left, y, l.width - l.arena.left - kRight, caption, kFont);
}

}  // namespace

Rgb driver_colour(Driver d) {
  switch (d) {
    case Driver::chemotaxis: return kChemotaxisColour;
    case Driver::weak_injection: return kWeakInjectionColour;
    case Driver::strong_injection: return kStrongInjectionColour;
  }
  return kChemotaxisColour;
}

ArenaLayout arena_frame(const Scenario& s, double width) {
  ArenaLayout l;
  l.width = width;
  l.scale = (width - kLeft - kRight) / s.arena.width;
  l.arena.left = kLeft;
  l.arena.top = kTop;
  l.arena.right = kLeft + s.arena.width * l.scale;
  l.arena.bottom = kTop + s.arena.height * l.scale;
  l.arena.x = Axis{0.0, s.arena.width, false, "x [length units]"};
  l.arena.y = Axis{0.0, s.arena.height, false, "y [length units]", true};
  return l;
}

ArenaLayout arena_layout(const Scenario& s, const std::string& caption, double width) {
  ArenaLayout l = arena_frame(s, width);
  l.legend_top = l.arena.bottom + kBelowArena;
  const int lines = wrapped_lines(caption, kFont, width - kLeft - kRight);
  l.height = std::ceil(l.legend_top + kLegend + 1.35 * kFont * lines + 12);
  return l;
}

void draw_arena_figure(cairo_t* cr, const ArenaLayout& l, const ForagerModel& model,
                       const std::optional<ForagerState>& agent, const std::string& title,
                       const std::string& caption) {
  const Scenario& s = model.scenario();
  clear_background(cr, l.width, l.height);
  std::vector<PatchState> patches;
  for (const PatchDef& d : s.arena.patches)
    patches.push_back({d.center, d.size, patch_radius(s, d.size), false, false});
  draw_field(cr, l, model, patches);

  cairo_save(cr);
  const Rect& r = s.arena.start_region;
  const Vec2 a = l.to_figure({r.x0, r.y0}), b = l.to_figure({r.x1, r.y1});
  const double dash[] = {6.0, 4.0};
  cairo_set_dash(cr, dash, 2, 0);
  set_colour(cr, okabe_ito::black, 0.7);
  cairo_set_line_width(cr, 1.2);
  cairo_rectangle(cr, std::min(a.x, b.x), std::min(a.y, b.y), std::abs(b.x - a.x),
                  std::abs(b.y - a.y));
  cairo_stroke(cr);
  cairo_restore(cr);
  set_colour(cr, okabe_ito::black);
  draw_text(cr, std::min(a.x, b.x) + 4, std::min(a.y, b.y) + 4, "start region", 11.0,
            HAlign::left, VAlign::top);

  for (std::size_t i = 0; i < patches.size(); ++i) {
    const Vec2 c = l.to_figure(patches[i].center);
    const bool decoy = s.arena.patches[i].decoy;
    draw_patch_disc(cr, c, patches[i].radius * l.scale, decoy);
    char size[32];
    std::snprintf(size, sizeof size, "%g", patches[i].size);
    patch_label(cr, l, patches[i].center, patches[i].radius,
                std::string(decoy ? "decoy " : "patch ") + std::to_string(i + 1) + " (p = " +
                    size + ")");
  }
  draw_walls_and_barriers(cr, l, s);
  if (agent) draw_agent(cr, l, model, *agent, kWhite);
  draw_axes_of_arena(cr, l);
  draw_title(cr, l, title);

  std::vector<LegendItem> items = {{"wall / barrier (blocks motion, not chemicals)",
                                    kBarrierColour, Marker::line},
                                   {"food patch (radius \u221d \u221ap)", kPatchColour, Marker::disc},
                                   {"start region", okabe_ito::black, Marker::dashed_line}};
  if (agent) items.push_back({"chemosensor LCS / RCS", okabe_ito::reddish_purple, Marker::disc});
  const double h = draw_legend(cr, l.arena.left, l.legend_top, l.width - l.arena.left - kRight,
                               items, kFont);
  draw_field_scale(cr, l.arena.left + 30, l.legend_top + h + 8);
  draw_caption(cr, l, l.legend_top + h + 48, caption);
}

PathDrawing prepare_path_drawing(const ArenaLayout& l, const Scenario& s,
                                 const PathRecord& rec) {
  const double w_max = s.detectors.gate.w_max;
  PathDrawing path;
  path.arena = l.arena;
  path.eaten = rec.eaten;
  path.final_patches = rec.final_patches;
  if (rec.samples.empty()) return path;
  path.first = rec.samples.front();
  path.last = rec.samples.back();
  // The path, in chronological runs of one driver. Segments are snapped to a 0.5 pt grid and a
  // segment already drawn in the same colour is skipped, so a trial that loops for 10^6 steps
  // costs no more to draw (or store as SVG) than the pixels it covers.
  std::vector<PathDrawing::Run>& runs = path.runs;
  std::unordered_set<std::uint64_t> drawn;
  const double q = 0.5;
  auto cell = [&](const PathSample& p) {
    const Vec2 f = l.to_figure({p.x, p.y});
    return std::pair<std::int64_t, std::int64_t>{std::clamp<std::int64_t>(std::llround(f.x / q), 0, 8191),
                                                 std::clamp<std::int64_t>(std::llround(f.y / q), 0, 8191)};
  };
  auto prev = cell(rec.samples.front());
  bool open = false;
  for (std::size_t k = 1; k < rec.samples.size(); ++k) {
    const auto cur = cell(rec.samples[k]);
    const Driver d = driver_of(rec.samples[k].gate, w_max);
    if (cur == prev) continue;
    const std::uint64_t key = (static_cast<std::uint64_t>(prev.first) << 41) |
                              (static_cast<std::uint64_t>(prev.second) << 28) |
                              (static_cast<std::uint64_t>(cur.first) << 15) |
                              (static_cast<std::uint64_t>(cur.second) << 2) |
                              static_cast<std::uint64_t>(d);
    if (!drawn.insert(key).second) {
      open = false;
    } else {
      if (!open || runs.back().driver != d) {
        runs.push_back({d, {{prev.first * q, prev.second * q}}});
        open = true;
      }
      runs.back().points.push_back({cur.first * q, cur.second * q});
    }
    prev = cur;
  }
  return path;
}

void draw_path_figure(cairo_t* cr, const ArenaLayout& l, const ForagerModel& model,
                      const PathRecord& rec, const std::string& title,
                      const std::string& caption) {
  draw_path_figure(cr, l, model, prepare_path_drawing(l, model.scenario(), rec), title, caption);
}

void draw_path_figure(cairo_t* cr, const ArenaLayout& l, const ForagerModel& model,
                      const PathDrawing& path, const std::string& title,
                      const std::string& caption) {
  if (path.arena.left != l.arena.left || path.arena.top != l.arena.top ||
      path.arena.right != l.arena.right || path.arena.bottom != l.arena.bottom)
    throw std::logic_error("draw_path_figure: the path was prepared for another layout");
  const Scenario& s = model.scenario();
  const double w_max = s.detectors.gate.w_max;
  clear_background(cr, l.width, l.height);

  // Patches: left ones filled at their final size, eaten ones as a dashed outline.
  for (std::size_t i = 0; i < s.arena.patches.size(); ++i) {
    const PatchDef& d = s.arena.patches[i];
    const double r0 = patch_radius(s, d.size) * l.scale;
    const Vec2 c = l.to_figure(d.center);
    const bool eaten = i < path.final_patches.size() && path.final_patches[i].eaten;
    if (d.decoy) {
      draw_patch_disc(cr, c, r0, true);
      patch_label(cr, l, d.center, patch_radius(s, d.size), "decoy " + std::to_string(i + 1));
      continue;
    }
    cairo_save(cr);
    if (eaten) {
      const double dash[] = {4.0, 3.0};
      cairo_set_dash(cr, dash, 2, 0);
      set_colour(cr, kPatchColour);
      cairo_set_line_width(cr, 1.5);
      cairo_arc(cr, c.x, c.y, r0, 0, 2 * M_PI);
      cairo_stroke(cr);
    } else {
      const double r = i < path.final_patches.size() ? path.final_patches[i].radius * l.scale : r0;
      set_colour(cr, kPatchColour);
      cairo_arc(cr, c.x, c.y, r, 0, 2 * M_PI);
      cairo_fill(cr);
    }
    cairo_restore(cr);
    std::string label = "patch " + std::to_string(i + 1);
    bool eaten_once = false;
    for (const EatenEvent& e : path.eaten) {
      if (e.patch == static_cast<int>(i)) {
        label += ": eaten at step " + with_commas(e.step);
        eaten_once = true;
      }
    }
    if (!eaten) label += eaten_once ? ", grown back" : ": left";  // food.regrow_rate
    patch_label(cr, l, d.center, patch_radius(s, d.size), label);
  }
  draw_walls_and_barriers(cr, l, s);

  cairo_save(cr);
  cairo_set_line_width(cr, 1.4);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (const PathDrawing::Run& run : path.runs) {
    set_colour(cr, driver_colour(run.driver));
    cairo_move_to(cr, run.points.front().x, run.points.front().y);
    for (std::size_t i = 1; i < run.points.size(); ++i)
      cairo_line_to(cr, run.points[i].x, run.points[i].y);
    cairo_stroke(cr);
  }
  cairo_restore(cr);

  // Start: the body with its heading; end: a yellow disc with a cross.
  if (path.first && path.last) {
    ForagerState start;
    start.position = {path.first->x, path.first->y};
    start.heading = path.first->heading;
    draw_agent(cr, l, model, start, kWhite);
    const Vec2 e = l.to_figure({path.last->x, path.last->y});
    const double r = s.body.radius * l.scale;
    cairo_save(cr);
    fill_outlined_disc(cr, e, r, kEndColour);
    const double c = r * 0.55;
    cairo_move_to(cr, e.x - c, e.y - c);
    cairo_line_to(cr, e.x + c, e.y + c);
    cairo_move_to(cr, e.x + c, e.y - c);
    cairo_line_to(cr, e.x - c, e.y + c);
    cairo_stroke(cr);
    cairo_restore(cr);
  }
  draw_axes_of_arena(cr, l);
  draw_title(cr, l, title);

  char weak[64], strong[64];
  std::snprintf(weak, sizeof weak, "gated injection, gate %g\u2013%g", kWeakInjectionFrom * w_max,
                kStrongInjectionFrom * w_max);
  std::snprintf(strong, sizeof strong, "gated injection, gate \u2265 %g", kStrongInjectionFrom * w_max);
  char chem[64];
  std::snprintf(chem, sizeof chem, "chemotaxis alone (gate < %g)", kWeakInjectionFrom * w_max);
  const std::vector<LegendItem> items = {
      {chem, kChemotaxisColour, Marker::line},
      {weak, kWeakInjectionColour, Marker::line},
      {strong, kStrongInjectionColour, Marker::line},
      {"start (body, heading)", okabe_ito::black, Marker::ring},
      {"end", kEndColour, Marker::disc},
      {"patch left", kPatchColour, Marker::disc},
      {"patch eaten", kPatchColour, Marker::dashed_line},
      {"wall / barrier", kBarrierColour, Marker::line}};
  const double h = draw_legend(cr, l.arena.left, l.legend_top, l.width - l.arena.left - kRight,
                               items, kFont);
  draw_caption(cr, l, l.legend_top + h + 30, caption);
}

}  // namespace unstuck::render
