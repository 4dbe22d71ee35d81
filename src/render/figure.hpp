// Figures drawn once with Cairo and encoded as SVG or PNG, so both formats show the same
// drawing. A figure is a function that paints on a cairo_t of a given size [points = CSS px].
#pragma once

#include <cairo.h>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace unstuck::render {

/// Paints a whole figure of width × height [pt] onto cr, origin top left.
using DrawFn = std::function<void(cairo_t* cr, double width, double height)>;

enum class Format { svg, png };

/// The format named by a file's extension (.svg or .png, any case); nullopt otherwise.
std::optional<Format> format_for_path(const std::filesystem::path& path);

/// The drawing as an SVG document (text becomes glyph outlines, so it renders identically).
std::string render_svg(const DrawFn& draw, double width, double height);

/// The drawing as a PNG file, `scale` pixels per point (2 for sharp figures on HiDPI screens).
std::string render_png(const DrawFn& draw, double width, double height, double scale = 1.0);

/// The drawing in `format`, PNG at `png_scale` pixels per point.
std::string render(Format format, const DrawFn& draw, double width, double height,
                   double png_scale = 2.0);

/// Draws into an ARGB32 image surface, `scale` pixels per point, for inspection (tests). The
/// caller owns the returned surface (cairo_surface_destroy).
cairo_surface_t* render_image(const DrawFn& draw, double width, double height,
                              double scale = 1.0);

/// An image surface (render_image) encoded as a PNG file. Creates no Cairo surface and uses no
/// font, so it may run on another thread than the drawing (each surface on one thread at a time).
std::string encode_png(cairo_surface_t* image);

/// Throws std::runtime_error if a Cairo object is in an error state, naming what was drawn.
void check_cairo(cairo_status_t status, const std::string& what);

}  // namespace unstuck::render
