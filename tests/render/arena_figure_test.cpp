// The arena and path figures mean what they show: on a tiny hand-made world and path, the
// pixels where the path, a patch and the barrier must be have their colours, and places that
// must stay empty are background.
#include "arena_figure.hpp"

#include <gtest/gtest.h>

#include "figure.hpp"
#include "render_fixtures.hpp"

namespace unstuck::render {
namespace {

using testing::colour_distance;
using testing::pixel;
using testing::tiny_scenario;

constexpr double kScale = 2.0;  // pixels per point, as the CLI writes PNGs

// A straight path along y = 25 from x = 4 to x = 26: chemotaxis up to x = 15, then strong
// injection. Patch 1 was eaten at step 30; patch 0 is left.
PathRecord hand_made_path(const Scenario& s) {
  PathRecord r;
  for (int k = 0; k <= 220; ++k) {
    PathSample p;
    p.x = static_cast<float>(4.0 + 0.1 * k);
    p.y = 25.0f;
    p.heading = 0.0f;
    p.gate = p.x < 15.0f ? 0.0f : static_cast<float>(s.detectors.gate.w_max);
    p.patches_left = k < 30 ? 2 : 1;
    r.samples.push_back(p);
  }
  r.eaten.push_back({30, 1});
  for (const PatchDef& d : s.arena.patches)
    r.final_patches.push_back({d.center, d.size, 2.0 * std::sqrt(d.size), false});
  r.final_patches[1].eaten = true;
  return r;
}

class ArenaFigureTest : public ::testing::Test {
 protected:
  ArenaFigureTest() : model_(tiny_scenario()), layout_(arena_layout(model_.scenario())) {}
  ~ArenaFigureTest() override {
    if (img_) cairo_surface_destroy(img_);
  }
  Rgb at(Vec2 world) const {
    const Vec2 f = layout_.to_figure(world);
    return pixel(img_, static_cast<int>(f.x * kScale), static_cast<int>(f.y * kScale));
  }
  ForagerModel model_;
  ArenaLayout layout_;
  cairo_surface_t* img_ = nullptr;
};

TEST_F(ArenaFigureTest, PathFigurePixelsShowPathPatchesAndBarrier) {
  const PathRecord rec = hand_made_path(model_.scenario());
  img_ = render_image(
      [&](cairo_t* cr, double, double) {
        draw_path_figure(cr, layout_, model_, rec, "test", "caption");
      },
      layout_.width, layout_.height, kScale);
  // The path: blue where chemotaxis drove it, vermillion where the gate was wide open.
  EXPECT_LT(colour_distance(at({10, 25}), kChemotaxisColour), 0.1);
  EXPECT_LT(colour_distance(at({20, 25}), kStrongInjectionColour), 0.1);
  // The patch left is a filled disc; the eaten one only an outline, empty inside.
  EXPECT_LT(colour_distance(at({10, 10}), kPatchColour), 0.1);
  EXPECT_LT(colour_distance(at({20, 12}), kWhite), 0.02);
  // The barrier is black along its length.
  EXPECT_LT(colour_distance(at({30, 15}), kBarrierColour), 0.1);
  // Nothing was drawn where the agent never went.
  EXPECT_LT(colour_distance(at({36, 4}), kWhite), 0.02);
  EXPECT_LT(colour_distance(at({5, 18}), kWhite), 0.02);
}

TEST_F(ArenaFigureTest, PathColourFollowsGateNotPosition) {
  PathRecord rec = hand_made_path(model_.scenario());
  for (PathSample& p : rec.samples)
    p.gate = static_cast<float>(0.2 * model_.scenario().detectors.gate.w_max);
  img_ = render_image(
      [&](cairo_t* cr, double, double) { draw_path_figure(cr, layout_, model_, rec, "t", "c"); },
      layout_.width, layout_.height, kScale);
  EXPECT_LT(colour_distance(at({10, 25}), kWeakInjectionColour), 0.1);
  EXPECT_LT(colour_distance(at({20, 25}), kWeakInjectionColour), 0.1);
}

TEST_F(ArenaFigureTest, ArenaFigureShowsPatchesBarrierAndFieldFallingWithDistance) {
  img_ = render_image(
      [&](cairo_t* cr, double, double) {
        draw_arena_figure(cr, layout_, model_, std::nullopt, "arena", "caption");
      },
      layout_.width, layout_.height, kScale);
  EXPECT_LT(colour_distance(at({10, 10}), kPatchColour), 0.1);
  EXPECT_LT(colour_distance(at({20, 12}), kPatchColour), 0.1);  // at its initial size
  EXPECT_LT(colour_distance(at({30, 15}), kBarrierColour), 0.1);
  // The field's tint is stronger near a patch than far from both (it is never pure white).
  auto tint = [](Rgb c) { return 1.0 - c.r; };  // sky blue lowers red the most
  const double near = tint(at({13.5, 10})), far = tint(at({38, 28}));
  EXPECT_GT(near, far + 0.05);
  EXPECT_GT(far, 0.0);
}

TEST_F(ArenaFigureTest, LayoutIsToScaleAndFitsTheFigure) {
  EXPECT_NEAR(layout_.arena.px(40) - layout_.arena.px(0), 40 * layout_.scale, 1e-9);
  EXPECT_NEAR(layout_.arena.py(30) - layout_.arena.py(0), 30 * layout_.scale, 1e-9);  // y down
  EXPECT_LE(layout_.arena.right, layout_.width);
  EXPECT_LT(layout_.legend_top, layout_.height);
}

TEST(DriverOf, BinsTheGateByItsShareOfTheLargestWeight) {
  EXPECT_EQ(driver_of(0.0, 4.0), Driver::chemotaxis);
  EXPECT_EQ(driver_of(0.19, 4.0), Driver::chemotaxis);
  EXPECT_EQ(driver_of(0.2, 4.0), Driver::weak_injection);
  EXPECT_EQ(driver_of(1.99, 4.0), Driver::weak_injection);
  EXPECT_EQ(driver_of(2.0, 4.0), Driver::strong_injection);
  EXPECT_EQ(driver_of(9.0, 4.0), Driver::strong_injection);  // `random` may exceed w_max
  EXPECT_EQ(driver_of(0.5, 0.0), Driver::strong_injection);
  EXPECT_EQ(driver_of(0.0, 0.0), Driver::chemotaxis);
}

}  // namespace
}  // namespace unstuck::render
