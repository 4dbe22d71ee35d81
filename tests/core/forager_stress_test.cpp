// Stress: thousands of random arenas (walls, crossing and degenerate barriers, patches), random
// bodies and speeds up to many body radii per step, random start poses, short random-walk
// trials. At every step the body must not overlap any wall or barrier and no state may be
// non-finite.
#include <gtest/gtest.h>

#include <cmath>

#include "condition_names.hpp"
#include "robust_scenarios.hpp"
#include "unstuck/error.hpp"
#include "unstuck/random.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {
namespace {

#if defined(__SANITIZE_ADDRESS__) || !defined(NDEBUG)
constexpr int kArenas = 600;
#else
constexpr int kArenas = 3000;
#endif
constexpr int kSteps = 300;

Scenario random_scenario(Rng& rng) {
  Scenario s = testing::robust_scenario();
  ArenaDef& a = s.arena;
  a.width = rng.uniform(20, 200);
  a.height = rng.uniform(20, 200);
  s.body.radius = rng.uniform(0.3, 4.0);
  // Up to k_v * dt = 40 u per step: many body radii, so collision must be continuous.
  s.body.k_v = rng.uniform(1, 400);
  s.body.k_theta = rng.uniform(0.5, 30);
  s.conditions.random_weight = rng.uniform(1, 10);
  auto point = [&] { return Vec2{rng.uniform(0, a.width), rng.uniform(0, a.height)}; };
  const int n_barriers = static_cast<int>(rng.uniform(0, 9));
  for (int i = 0; i < n_barriers; ++i) {
    const double kind = rng.uniform01();
    Segment seg{point(), point()};
    if (kind < 0.1) seg.b = seg.a;                                   // a point
    if (kind >= 0.1 && kind < 0.2) seg.b = {seg.a.x, rng.uniform(0, a.height)};  // vertical
    if (kind >= 0.2 && kind < 0.3 && !a.barriers.empty()) seg = a.barriers.back();  // duplicate
    a.barriers.push_back(seg);
  }
  a.patches.clear();
  for (int tries = 0; tries < 20 && a.patches.size() < 3; ++tries) {
    const PatchDef p{point(), rng.uniform(0.1, 2)};
    const double r = s.food.radius_per_sqrt_size * std::sqrt(p.size);
    bool ok = p.center.x >= r && p.center.x <= a.width - r && p.center.y >= r &&
              p.center.y <= a.height - r;
    for (const Segment& b : a.barriers) ok = ok && distance(b, p.center) >= r;
    if (ok) a.patches.push_back(p);
  }
  a.start_region = {0, 0, a.width, a.height};
  return s;
}

TEST(ForagerStress, BodyNeverOverlapsASolidAndStateStaysFinite) {
  Rng rng(20261212);
  int arenas = 0, rejected = 0;
  long long steps = 0, touching = 0, overlaps = 0, non_finite = 0;
  while (arenas < kArenas) {
    const Scenario s = random_scenario(rng);
    std::optional<ForagerModel> model;
    try {
      model.emplace(s);
    } catch (const InvalidInput&) {
      ++rejected;  // no patch fitted, or no free start: draw another arena
      continue;
    }
    ++arenas;
    const double r = s.body.radius;
    const double tolerance = 1e-9 * (1.0 + r);
    const Condition c =
        testing::condition(arenas % 2 == 0 ? "random" : "stasis+noise");
    ForagerState state = model->make_state(rng.next_u64());
    run_trial(*model, c, state, kSteps, [&](const ForagerState& st) {
      ++steps;
      bool finite = std::isfinite(st.position.x) && std::isfinite(st.position.y) &&
                    std::isfinite(st.heading) && std::isfinite(st.gate) &&
                    std::isfinite(st.stasis.level()) && std::isfinite(st.cycle.level());
      for (double v : st.network.v) finite = finite && std::isfinite(v);
      if (!finite || st.fault_step >= 0) {
        if (++non_finite <= 5) ADD_FAILURE() << "non-finite state, arena " << arenas;
        return;
      }
      double nearest = INFINITY;
      for (const Segment& seg : model->solids()) nearest = std::min(nearest, distance(seg, st.position));
      if (nearest < r - tolerance) {
        if (++overlaps <= 5)
          ADD_FAILURE() << "arena " << arenas << " step " << st.step << ": centre "
                        << nearest << " from a solid, body radius " << r;
      }
      if (nearest < r + 1e-6) ++touching;
    });
  }
  EXPECT_EQ(overlaps, 0);
  EXPECT_EQ(non_finite, 0);
  // The test means something only if bodies did run into walls and barriers, often.
  EXPECT_GT(touching, steps / 20) << touching << " of " << steps << " steps in contact";
  RecordProperty("arenas", arenas);
  RecordProperty("rejected", rejected);
  RecordProperty("steps", static_cast<int>(steps));
  RecordProperty("touching", static_cast<int>(touching));
}

}  // namespace
}  // namespace unstuck
