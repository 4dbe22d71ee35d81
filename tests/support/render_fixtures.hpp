// Shared helpers of the figure tests: a tiny hand-made world, PNG/SVG checks, running the CLI.
#pragma once

#include <cairo.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "plot.hpp"
#include "unstuck/forager.hpp"

namespace unstuck::render::testing {

/// A 40 × 30 arena with one vertical barrier at x = 30 (y 5 to 25) and two patches:
/// patch 0 at (10, 10), patch 1 at (20, 12). Body radius 1, patch radius 2 for size 1.
inline Scenario tiny_scenario() {
  Scenario s = paper_scenario();
  s.arena.width = 40;
  s.arena.height = 30;
  s.arena.barriers = {{{30, 5}, {30, 25}}};
  s.arena.patches = {{{10, 10}, 1.0}, {{20, 12}, 1.0}};
  s.arena.start_region = {3, 20, 27, 28};
  s.food.radius_per_sqrt_size = 2.0;
  s.body.radius = 1.0;
  return s;
}

inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Width and height from a PNG's IHDR; fails the test unless the signature and IHDR are there.
inline std::pair<unsigned, unsigned> png_size(const std::string& png) {
  static const char sig[] = "\x89PNG\r\n\x1a\n";
  EXPECT_GE(png.size(), 24u);
  if (png.size() < 24) return {0, 0};
  EXPECT_EQ(png.substr(0, 8), std::string(sig, 8)) << "not a PNG signature";
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  auto be32 = [&](std::size_t at) {
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(png[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

/// ARGB of an image surface's pixel (x, y) as an Rgb (0..1), or nothing outside.
inline Rgb pixel(cairo_surface_t* img, int x, int y) {
  const unsigned char* data = cairo_image_surface_get_data(img);
  const int stride = cairo_image_surface_get_stride(img);
  const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
  const std::uint32_t v = row[x];
  const double a = ((v >> 24) & 0xff) / 255.0;
  auto ch = [&](int shift) { return a > 0 ? ((v >> shift) & 0xff) / 255.0 / a : 1.0; };
  return {ch(16), ch(8), ch(0)};
}

inline double colour_distance(Rgb a, Rgb b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

/// Fraction of pixels of a PNG that are not white, and how many distinct colours it has.
struct Ink {
  double non_white = 0;
  std::size_t colours = 0;
};
inline Ink ink_of_png(const std::filesystem::path& path) {
  cairo_surface_t* img = cairo_image_surface_create_from_png(path.c_str());
  Ink ink;
  if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) {
    ADD_FAILURE() << path << ": cairo cannot read it as PNG";
    cairo_surface_destroy(img);
    return ink;
  }
  const int w = cairo_image_surface_get_width(img), h = cairo_image_surface_get_height(img);
  std::size_t inked = 0;
  std::vector<std::uint32_t> seen;
  for (int y = 0; y < h; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(
        cairo_image_surface_get_data(img) + static_cast<std::ptrdiff_t>(y) * cairo_image_surface_get_stride(img));
    for (int x = 0; x < w; ++x) {
      if ((row[x] & 0xffffff) != 0xffffff) ++inked;
      if (seen.size() < 64 && std::find(seen.begin(), seen.end(), row[x]) == seen.end())
        seen.push_back(row[x]);
    }
  }
  cairo_surface_destroy(img);
  ink.non_white = static_cast<double>(inked) / (static_cast<double>(w) * h);
  ink.colours = seen.size();
  return ink;
}

/// Whether xmllint accepts the file as well-formed XML; fails the test with its complaint.
inline bool well_formed_xml(const std::filesystem::path& path) {
  const std::string cmd = "xmllint --noout --nonet '" + path.string() + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 512> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!ok) ADD_FAILURE() << path << " is not well-formed XML (xmllint): " << out.substr(0, 2000);
  return ok;
}

/// Asserts a figure file pair is valid and drawn on.
inline void expect_valid_figure_files(const std::filesystem::path& svg,
                                      const std::filesystem::path& png) {
  ASSERT_TRUE(std::filesystem::exists(svg)) << svg;
  ASSERT_TRUE(std::filesystem::exists(png)) << png;
  const std::string s = read_bytes(svg);
  EXPECT_NE(s.find("<svg"), std::string::npos) << svg;
  EXPECT_TRUE(well_formed_xml(svg));
  const auto [w, h] = png_size(read_bytes(png));
  EXPECT_GE(w, 200u) << png;
  EXPECT_GE(h, 200u) << png;
  const Ink ink = ink_of_png(png);
  EXPECT_GT(ink.non_white, 0.01) << png << " is (almost) blank";
  EXPECT_GE(ink.colours, 4u) << png << " has too few colours to be a figure";
}

struct CliResult {
  int status = -1;
  std::string output;  ///< stdout and stderr together
};
/// Runs the unstuck CLI with arguments (already shell-quoted) and captures its output.
inline CliResult run_cli(const std::string& args) {
  const std::string cmd = std::string("'") + UNSTUCK_BIN + "' " + args + " 2>&1";
  CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = p ? pclose(p) : -1;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// A fresh empty directory under the system temporary directory, removed at scope exit.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "unstuck-render-XXXXXX").string();
    path_ = mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace unstuck::render::testing
