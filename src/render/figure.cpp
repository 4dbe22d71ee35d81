#include "figure.hpp"

#include <cairo-svg.h>
#include <png.h>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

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
  // libpng's simplified writer with its fast setting rather than Cairo's PNG writer: half the
  // time on a path figure (42 against 87 ms for path-random.png), and a quarter smaller since
  // an image with no transparent pixel is written as RGB. Cairo's pixels are premultiplied ARGB
  // in native-endian words; PNG wants straight alpha, so the colours are divided back (as
  // Cairo's writer does).
  cairo_surface_flush(image);
  check_cairo(cairo_surface_status(image), "PNG encoding");
  const cairo_format_t format = cairo_image_surface_get_format(image);
  if (format != CAIRO_FORMAT_ARGB32 && format != CAIRO_FORMAT_RGB24)
    throw std::runtime_error("PNG encoding: expected an ARGB32 or RGB24 image");
  const int w = cairo_image_surface_get_width(image);
  const int h = cairo_image_surface_get_height(image);
  const int stride = cairo_image_surface_get_stride(image);
  const unsigned char* data = cairo_image_surface_get_data(image);
  bool opaque = true;  // RGB24's top byte is unused, and the image opaque
  for (int y = 0; y < h && opaque && format == CAIRO_FORMAT_ARGB32; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    for (int x = 0; x < w; ++x) opaque = opaque && (row[x] >> 24) == 0xFF;
  }
  const int channels = opaque ? 3 : 4;
  std::vector<unsigned char> pixels(static_cast<std::size_t>(w) * h * channels);
  unsigned char* out_px = pixels.data();
  for (int y = 0; y < h; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    for (int x = 0; x < w; ++x) {
      const std::uint32_t p = row[x];
      const unsigned a = p >> 24, r = (p >> 16) & 0xFF, g = (p >> 8) & 0xFF, b = p & 0xFF;
      // Straight alpha: c · 255 / a, rounded (Cairo's unpremultiply); 0 for a = 0.
      const auto straight = [a](unsigned c) -> unsigned char {
        return a == 0 ? 0 : static_cast<unsigned char>((c * 255 + a / 2) / a);
      };
      *out_px++ = opaque ? static_cast<unsigned char>(r) : straight(r);
      *out_px++ = opaque ? static_cast<unsigned char>(g) : straight(g);
      *out_px++ = opaque ? static_cast<unsigned char>(b) : straight(b);
      if (!opaque) *out_px++ = static_cast<unsigned char>(a);
    }
  }
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(w);
  png.height = static_cast<png_uint_32>(h);
  png.format = opaque ? PNG_FORMAT_RGB : PNG_FORMAT_RGBA;
  png.flags = PNG_IMAGE_FLAG_FAST;
  png_alloc_size_t size = 0;
  const png_int_32 row_stride = w * channels;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, pixels.data(), row_stride, nullptr))
    throw std::runtime_error(std::string("PNG encoding: ") + png.message);
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&png, out.data(), &size, 0, pixels.data(), row_stride, nullptr))
    throw std::runtime_error(std::string("PNG encoding: ") + png.message);
  out.resize(size);
  png_image_free(&png);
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
