// The timeline shows each signal where its value is: a hand-made record whose stasis level and
// gate step up halfway has its curves at the right height on the right side, and nothing there
// on the other.
#include "timeline_figure.hpp"

#include <gtest/gtest.h>

#include "figure.hpp"
#include "render_fixtures.hpp"

namespace unstuck::render {
namespace {

using testing::colour_distance;
using testing::pixel;

constexpr double kScale = 2.0;

TEST(TimelineFigure, CurvesSitAtTheirValuesAndEachSideOfAStep) {
  GateParams gate;
  gate.w_max = 4.0;
  gate.tau_sigma = 0.5;
  PathRecord rec;
  for (int k = 0; k <= 1000; ++k) {
    PathSample s;
    const bool late = k > 500;
    s.stasis = late ? 0.8f : 0.1f;
    s.cyclic = late ? 0.0f : 0.3f;
    s.gate = late ? 2.0f : 0.0f;
    s.lsi = s.rsi = 0.2f;
    s.patches_left = 1;
    rec.samples.push_back(s);
  }
  const auto areas = timeline_panels(kTimelineWidth, kTimelineHeight, rec, gate);
  ASSERT_EQ(areas.size(), 4u);
  for (std::size_t i = 1; i < areas.size(); ++i) EXPECT_GT(areas[i].top, areas[i - 1].bottom);
  cairo_surface_t* img = render_image(
      [&](cairo_t* cr, double w, double h) {
        draw_timeline_figure(cr, w, h, rec, gate, 0.1, "t", "c");
      },
      kTimelineWidth, kTimelineHeight, kScale);
  auto at = [&](const PlotArea& p, double step, double value) {
    return pixel(img, static_cast<int>(p.px(step) * kScale), static_cast<int>(p.py(value) * kScale));
  };
  const PlotArea& levels = areas[0];
  const PlotArea& weight = areas[1];
  // Stasis (blue): 0.1 early, 0.8 late; cyclic (vermillion): 0.3 early, 0 late.
  EXPECT_LT(colour_distance(at(levels, 250, 0.1), okabe_ito::blue), 0.15);
  EXPECT_LT(colour_distance(at(levels, 750, 0.8), okabe_ito::blue), 0.15);
  EXPECT_LT(colour_distance(at(levels, 250, 0.3), okabe_ito::vermillion), 0.15);
  EXPECT_GT(colour_distance(at(levels, 250, 0.8), okabe_ito::blue), 0.3);  // not there early
  EXPECT_GT(colour_distance(at(levels, 750, 0.3), okabe_ito::vermillion), 0.3);
  // Gate (black): 0 early, 2 late; nothing at 2 early.
  EXPECT_LT(colour_distance(at(weight, 750, 2.0), okabe_ito::black), 0.15);
  EXPECT_GT(colour_distance(at(weight, 250, 2.0), okabe_ito::black), 0.3);
  cairo_surface_destroy(img);
}

}  // namespace
}  // namespace unstuck::render
