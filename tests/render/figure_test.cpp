// figure.cpp: PNG encoding of Cairo images (libpng's simplified writer, straight alpha).
#include "figure.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <string>

namespace unstuck::render {
namespace {

// Reads a PNG back with Cairo (premultiplied ARGB32).
struct Reader {
  const std::string* data;
  std::size_t at = 0;
};
cairo_status_t read_chunk(void* closure, unsigned char* out, unsigned int length) {
  auto* r = static_cast<Reader*>(closure);
  if (r->at + length > r->data->size()) return CAIRO_STATUS_READ_ERROR;
  std::copy_n(r->data->data() + r->at, length, out);
  r->at += length;
  return CAIRO_STATUS_SUCCESS;
}
cairo_surface_t* decode(const std::string& png) {
  Reader r{&png};
  return cairo_image_surface_create_from_png_stream(read_chunk, &r);
}
std::uint32_t pixel(cairo_surface_t* s, int x, int y) {
  cairo_surface_flush(s);
  const unsigned char* row = cairo_image_surface_get_data(s) +
                             static_cast<std::ptrdiff_t>(y) * cairo_image_surface_get_stride(s);
  return reinterpret_cast<const std::uint32_t*>(row)[x];
}
int colour_type(const std::string& png) {
  return static_cast<unsigned char>(png.at(25));
}

// A test card: an opaque background (or none), anti-aliased strokes, text-free.
void card(cairo_t* cr, bool background) {
  if (background) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
  }
  cairo_set_source_rgba(cr, 0.8, 0.3, 0.1, 1.0);
  cairo_set_line_width(cr, 3.3);
  cairo_move_to(cr, 5, 7);
  cairo_curve_to(cr, 40, 80, 60, -10, 95, 60);
  cairo_stroke(cr);
  cairo_set_source_rgba(cr, 0.1, 0.4, 0.9, 0.45);
  cairo_arc(cr, 50, 50, 23.5, 0, 6.283);
  cairo_fill(cr);
}

TEST(EncodePng, OpaqueImageIsRgbAndDecodesToTheSamePixels) {
  cairo_surface_t* img =
      render_image([](cairo_t* cr, double, double) { card(cr, true); }, 100, 90, 1.0);
  const std::string png = encode_png(img);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_EQ(colour_type(png), 2);  // RGB
  cairo_surface_t* back = decode(png);
  ASSERT_EQ(cairo_surface_status(back), CAIRO_STATUS_SUCCESS);
  ASSERT_EQ(cairo_image_surface_get_width(back), 100);
  ASSERT_EQ(cairo_image_surface_get_height(back), 90);
  int differing = 0;
  for (int y = 0; y < 90; ++y)
    for (int x = 0; x < 100; ++x) differing += pixel(img, x, y) != pixel(back, x, y) ? 1 : 0;
  EXPECT_EQ(differing, 0);
  cairo_surface_destroy(back);
  cairo_surface_destroy(img);
}

TEST(EncodePng, TranslucentImageKeepsItsAlphaAndColoursWithinRounding) {
  cairo_surface_t* img =
      render_image([](cairo_t* cr, double, double) { card(cr, false); }, 100, 90, 1.0);
  const std::string png = encode_png(img);
  EXPECT_EQ(colour_type(png), 6);  // RGBA
  cairo_surface_t* back = decode(png);
  ASSERT_EQ(cairo_surface_status(back), CAIRO_STATUS_SUCCESS);
  int transparent = 0, partial = 0, worst = 0;
  for (int y = 0; y < 90; ++y) {
    for (int x = 0; x < 100; ++x) {
      const std::uint32_t a = pixel(img, x, y), b = pixel(back, x, y);
      EXPECT_EQ(a >> 24, b >> 24) << x << "," << y;  // alpha exactly
      transparent += (a >> 24) == 0 ? 1 : 0;
      partial += (a >> 24) > 0 && (a >> 24) < 255 ? 1 : 0;
      for (int shift : {0, 8, 16}) {
        const int d =
            std::abs(static_cast<int>((a >> shift) & 0xFF) - static_cast<int>((b >> shift) & 0xFF));
        worst = std::max(worst, d);
      }
    }
  }
  EXPECT_GT(transparent, 100);
  EXPECT_GT(partial, 100);
  EXPECT_LE(worst, 1);  // premultiplied → straight → premultiplied loses at most one unit
  cairo_surface_destroy(back);
  cairo_surface_destroy(img);
}

TEST(EncodePng, Rgb24ImageIsRgb) {
  cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 30, 20);
  cairo_t* cr = cairo_create(img);
  card(cr, true);
  cairo_destroy(cr);
  const std::string png = encode_png(img);
  EXPECT_EQ(colour_type(png), 2);
  cairo_surface_t* back = decode(png);
  ASSERT_EQ(cairo_surface_status(back), CAIRO_STATUS_SUCCESS);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 30; ++x)
      EXPECT_EQ(pixel(img, x, y) & 0xFFFFFF, pixel(back, x, y) & 0xFFFFFF) << x << "," << y;
  cairo_surface_destroy(back);
  cairo_surface_destroy(img);
}

TEST(EncodePng, RefusesAnImageThatIsNotArgb32) {
  cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_A8, 10, 10);
  EXPECT_THROW(encode_png(img), std::runtime_error);
  cairo_surface_destroy(img);
}

}  // namespace
}  // namespace unstuck::render
