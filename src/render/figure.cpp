#include "figure.hpp"

#include <cairo-svg.h>

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace unstuck::render {

namespace {

cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void paint(cairo_surface_t* surface, const DrawFn& draw, double width, double height,
           double scale) {
  cairo_t* cr = cairo_create(surface);
  cairo_scale(cr, scale, scale);
  draw(cr, width, height);
  const cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  check_cairo(status, "figure");
}

}  // namespace

void check_cairo(cairo_status_t status, const std::string& what) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("cairo: " + what + ": " + cairo_status_to_string(status));
}

std::optional<Format> format_for_path(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".svg") return Format::svg;
  if (ext == ".png") return Format::png;
  return std::nullopt;
}

std::string render_svg(const DrawFn& draw, double width, double height) {
  std::string out;
  cairo_surface_t* surface =
      cairo_svg_surface_create_for_stream(append_to_string, &out, width, height);
  try {
    paint(surface, draw, width, height, 1.0);
  } catch (...) {
    cairo_surface_destroy(surface);
    throw;
  }
  cairo_surface_finish(surface);
  const cairo_status_t status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  check_cairo(status, "SVG surface");
  return out;
}

cairo_surface_t* render_image(const DrawFn& draw, double width, double height, double scale) {
  const int w = std::max(1, static_cast<int>(width * scale + 0.5));
  const int h = std::max(1, static_cast<int>(height * scale + 0.5));
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  check_cairo(cairo_surface_status(surface), "image surface");
  try {
    paint(surface, draw, width, height, scale);
  } catch (...) {
    cairo_surface_destroy(surface);
    throw;
  }
  cairo_surface_flush(surface);
  return surface;
}

std::string encode_png(cairo_surface_t* image) {
  std::string out;
  check_cairo(cairo_surface_write_to_png_stream(image, append_to_string, &out), "PNG encoding");
  return out;
}

std::string render_png(const DrawFn& draw, double width, double height, double scale) {
  cairo_surface_t* surface = render_image(draw, width, height, scale);
  std::string out;
  try {
    out = encode_png(surface);
  } catch (...) {
    cairo_surface_destroy(surface);
    throw;
  }
  cairo_surface_destroy(surface);
  return out;
}

std::string render(Format format, const DrawFn& draw, double width, double height,
                   double png_scale) {
  return format == Format::svg ? render_svg(draw, width, height)
                               : render_png(draw, width, height, png_scale);
}

}  // namespace unstuck::render

#if defined(__SANITIZE_ADDRESS__)
// Fontconfig, which Cairo's text uses, keeps process-lifetime caches that LeakSanitizer reports
// at exit; they are not leaks of this program. (Linked into every binary that draws.)
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\n"; }
#endif
