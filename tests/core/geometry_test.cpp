// Geometry: closest points, distances, and swept-disc collision (move_disc) — no tunnelling at
// any speed, contact at distance r, sliding along walls, corners and segment ends.
#include "unstuck/geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "unstuck/random.hpp"

namespace unstuck {
namespace {

constexpr double kTol = 1e-9;

double min_distance(const std::vector<Segment>& solids, Vec2 p) {
  double d = std::numeric_limits<double>::infinity();
  for (const Segment& s : solids) d = std::min(d, distance(s, p));
  return d;
}

TEST(Geometry, ClosestPointAndDistance) {
  const Segment s{{0, 0}, {10, 0}};
  EXPECT_EQ(closest_point(s, {3, 4}), (Vec2{3, 0}));
  EXPECT_EQ(closest_point(s, {-3, 4}), (Vec2{0, 0}));
  EXPECT_EQ(closest_point(s, {13, -4}), (Vec2{10, 0}));
  EXPECT_DOUBLE_EQ(distance(s, {3, 4}), 4.0);
  EXPECT_DOUBLE_EQ(distance(s, {-3, 4}), 5.0);
  EXPECT_DOUBLE_EQ(distance(s, {13, -4}), 5.0);
  EXPECT_DOUBLE_EQ(distance(s, {5, 0}), 0.0);
  const Segment point{{1, 1}, {1, 1}};  // degenerate segment is a point
  EXPECT_DOUBLE_EQ(distance(point, {4, 5}), 5.0);
  const Segment diagonal{{0, 0}, {2, 2}};
  EXPECT_NEAR(distance(diagonal, {2, 0}), std::sqrt(2.0), 1e-15);
}

TEST(Geometry, FreeMotionIsUnchanged) {
  const std::vector<Segment> solids{{{0, 10}, {10, 10}}};
  int contacts = -1;
  const Vec2 end = move_disc({5, 0}, {1, 2}, 1.0, solids, &contacts);
  EXPECT_EQ(end, (Vec2{6, 2}));
  EXPECT_EQ(contacts, 0);
  EXPECT_EQ(move_disc({5, 0}, {0, 0}, 1.0, solids), (Vec2{5, 0}));
  EXPECT_EQ(move_disc({5, 0}, {3, -4}, 1.0, {}), (Vec2{8, -4}));
}

TEST(Geometry, HeadOnStopsAtDistanceRAtAnySpeed) {
  // Wall y = 10 from x = -100 to 100; disc of radius 1.5 starts at y = 0 and moves down (+y).
  const std::vector<Segment> wall{{{-100, 10}, {100, 10}}};
  const double r = 1.5;
  for (const double d : {8.5 + 1e-12, 8.5, 8.6, 9.0, 20.0, 1e3, 1e6, 1e12, 1e300}) {
    int contacts = 0;
    const Vec2 end = move_disc({0, 0}, {0, d}, r, wall, &contacts);
    EXPECT_GE(distance(wall[0], end), r - kTol) << "displacement " << d;
    EXPECT_NEAR(end.y, 10.0 - r, 1e-6) << "displacement " << d;
    EXPECT_NEAR(end.x, 0.0, 1e-9) << "displacement " << d;
    EXPECT_LT(end.y, 10.0);
    if (d > 8.5) {
      EXPECT_GE(contacts, 1);
    }
  }
  // Short of the wall: the move is taken whole.
  const Vec2 short_move = move_disc({0, 0}, {0, 8.0}, r, wall);
  EXPECT_EQ(short_move, (Vec2{0, 8.0}));
}

TEST(Geometry, ManyTinyStepsNeverCross) {
  const std::vector<Segment> wall{{{-100, 10}, {100, 10}}};
  const double r = 1.0;
  for (const double step : {1e-3, 0.1, 0.37, 5.0}) {
    Vec2 p{0, 0};
    for (int k = 0; k < 20000; ++k) {
      p = move_disc(p, {0, step}, r, wall);
      ASSERT_GE(distance(wall[0], p), r - kTol) << "step " << step << " k " << k;
    }
    EXPECT_NEAR(p.y, 10.0 - r, 1e-6) << "step " << step;  // pressed against it, not drifting
  }
}

TEST(Geometry, ObliqueMotionSlidesAlongWall) {
  // Wall along y = 10; move at 45 degrees into it: the tangential part survives.
  const std::vector<Segment> wall{{{-100, 10}, {100, 10}}};
  const double r = 1.0;
  int contacts = 0;
  const Vec2 end = move_disc({0, 7}, {6, 6}, r, wall, &contacts);
  EXPECT_EQ(contacts, 1);
  EXPECT_NEAR(end.y, 9.0, 1e-6);
  // Contact after 2 units of y (2 of x); the remaining 4 of x slide along.
  EXPECT_NEAR(end.x, 6.0, 1e-6);
  // Repeated oblique pushes keep sliding without crossing or sticking.
  Vec2 p{0, 0};
  for (int k = 0; k < 1000; ++k) {
    const Vec2 q = move_disc(p, {0.05, 0.3}, r, wall);
    ASSERT_GE(distance(wall[0], q), r - kTol);
    if (k > 100) {
      EXPECT_NEAR(q.x - p.x, 0.05, 1e-6) << "k " << k;
    }
    p = q;
  }
  EXPECT_NEAR(p.y, 9.0, 1e-6);
}

TEST(Geometry, MotionAwayFromWallInContactIsFree) {
  const std::vector<Segment> wall{{{-100, 10}, {100, 10}}};
  const Vec2 touching = move_disc({0, 0}, {0, 100}, 1.0, wall);
  const Vec2 back = move_disc(touching, {0, -3}, 1.0, wall);
  EXPECT_NEAR(back.y, touching.y - 3.0, 1e-12);
  const Vec2 along = move_disc(touching, {2, 0}, 1.0, wall);
  EXPECT_NEAR(along.x, touching.x + 2.0, 1e-12);
  EXPECT_NEAR(along.y, touching.y, 1e-12);
}

TEST(Geometry, DiscStopsAtSegmentEndpoint) {
  // Moving straight at the end of a segment: stops at distance r from the end point.
  const std::vector<Segment> seg{{{0, 0}, {10, 0}}};
  const double r = 2.0;
  const Vec2 end = move_disc({-10, 0}, {100, 0}, r, seg);
  EXPECT_NEAR(distance(seg[0], end), r, 1e-6);
  EXPECT_NEAR(end.x, -r, 1e-6);
  // Grazing the end: passes by (the move misses the capsule) unchanged.
  const Vec2 miss = move_disc({-10, 2.5}, {20, 0}, r, seg);
  EXPECT_EQ(miss, (Vec2{10, 2.5}));
  // Off-centre hit on the rounded end deflects around it without entering.
  const Vec2 p = move_disc({-10, 1.0}, {30, 0}, r, seg);
  EXPECT_GE(distance(seg[0], p), r - kTol);
}

TEST(Geometry, CornerHoldsTheDisc) {
  // An inside corner of two walls: pushed diagonally into it, the disc ends r from both.
  const std::vector<Segment> corner{{{0, 10}, {20, 10}}, {{10, -10}, {10, 10}}};
  const double r = 1.0;
  for (const double speed : {0.01, 0.5, 3.0, 1e4}) {
    Vec2 p{0, 0};
    for (int k = 0; k < 3000; ++k) {
      p = move_disc(p, {speed, speed}, r, corner);
      ASSERT_GE(min_distance(corner, p), r - kTol) << "speed " << speed << " k " << k;
    }
    EXPECT_NEAR(p.x, 9.0, 1e-5) << "speed " << speed;
    EXPECT_NEAR(p.y, 9.0, 1e-5) << "speed " << speed;
  }
}

TEST(Geometry, ClosedBoxContainsTheDiscForEver) {
  const std::vector<Segment> box{
      {{0, 0}, {20, 0}}, {{20, 0}, {20, 20}}, {{20, 20}, {0, 20}}, {{0, 20}, {0, 0}}};
  const double r = 1.0;
  Rng rng(7);
  Vec2 p{10, 10};
  for (int k = 0; k < 20000; ++k) {
    const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const double len = std::pow(10.0, rng.uniform(-4, 4));
    p = move_disc(p, len * Vec2{std::cos(a), std::sin(a)}, r, box);
    ASSERT_GE(min_distance(box, p), r - kTol) << "k " << k;
    ASSERT_GT(p.x, 0.0);
    ASSERT_LT(p.x, 20.0);
    ASSERT_GT(p.y, 0.0);
    ASSERT_LT(p.y, 20.0);
  }
}

TEST(Geometry, PropertyNeverEndsInsideRadiusOfAnySegment) {
  // Thousands of random segment sets and moves: a disc starting at least r from every segment
  // never ends closer than r (minus rounding), and never passes through a segment.
  Rng rng(20240611);
  int blocked = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::vector<Segment> solids;
    const int n = 1 + static_cast<int>(rng.uniform01() * 6);
    for (int i = 0; i < n; ++i) {
      const Vec2 a{rng.uniform(-20, 20), rng.uniform(-20, 20)};
      const Vec2 b = rng.uniform01() < 0.1 ? a : Vec2{rng.uniform(-20, 20), rng.uniform(-20, 20)};
      solids.push_back({a, b});
    }
    const double r = std::pow(10.0, rng.uniform(-2, 0.7));
    Vec2 p;
    do {
      p = {rng.uniform(-25, 25), rng.uniform(-25, 25)};
    } while (min_distance(solids, p) < r);
    // Chains of moves, some tiny, some huge.
    for (int m = 0; m < 8; ++m) {
      const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const double len = std::pow(10.0, rng.uniform(-6, 3));
      const Vec2 d = len * Vec2{std::cos(a), std::sin(a)};
      int contacts = 0;
      const Vec2 q = move_disc(p, d, r, solids, &contacts);
      blocked += contacts > 0;
      ASSERT_GE(min_distance(solids, q), r - kTol)
          << "trial " << trial << " move " << m << " r " << r << " from (" << p.x << ", "
          << p.y << ") by (" << d.x << ", " << d.y << ")";
      // Never moves further than asked.
      ASSERT_LE(norm(q - p), len * (1 + 1e-12) + 1e-8);
      // A move without contact is straight and whole, and its path meets no segment. (After a
      // contact the path bends, so its chord says nothing; the containment tests below cover
      // crossing after contacts.)
      if (contacts == 0) {
        ASSERT_EQ(q, p + d);
      }
      for (const Segment& s : solids) {
        if (contacts > 0) break;
        const Vec2 e = s.b - s.a;
        if (dot(e, e) == 0.0) continue;
        const double side_p = cross(e, p - s.a), side_q = cross(e, q - s.a);
        if (side_p * side_q < 0.0) {
          // Opposite sides of the line: then the path must go around an end, not through.
          const Vec2 f = q - p;
          const double t_seg = cross(p - s.a, f) / cross(e, f);
          ASSERT_FALSE(t_seg >= 0.0 && t_seg <= 1.0)
              << "trial " << trial << " move " << m << " crossed a segment";
        }
      }
      p = q;
    }
  }
  EXPECT_GT(blocked, 1000);  // the property was exercised by many contacts
}

TEST(Geometry, RandomTrianglesContainTheDisc) {
  // A disc inside a closed triangle stays inside under any sequence of moves, with contacts
  // against sides and into acute corners.
  Rng rng(99);
  for (int trial = 0; trial < 300; ++trial) {
    Vec2 v[3];
    double area = 0.0;
    do {
      for (Vec2& p : v) p = {rng.uniform(-30, 30), rng.uniform(-30, 30)};
      area = 0.5 * cross(v[1] - v[0], v[2] - v[0]);
    } while (std::abs(area) < 50.0);
    if (area < 0) std::swap(v[1], v[2]);  // counter-clockwise in the maths sense
    const std::vector<Segment> sides{{v[0], v[1]}, {v[1], v[2]}, {v[2], v[0]}};
    const double perimeter = norm(v[1] - v[0]) + norm(v[2] - v[1]) + norm(v[0] - v[2]);
    const double inradius = 2.0 * std::abs(area) / perimeter;
    const Vec2 incentre = (1.0 / perimeter) * (norm(v[2] - v[1]) * v[0] + norm(v[0] - v[2]) * v[1] +
                                              norm(v[1] - v[0]) * v[2]);
    const double r = inradius * rng.uniform(0.05, 0.9);
    Vec2 p = incentre;
    for (int m = 0; m < 60; ++m) {
      const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const double len = std::pow(10.0, rng.uniform(-3, 4));
      p = move_disc(p, len * Vec2{std::cos(a), std::sin(a)}, r, sides);
      ASSERT_GE(min_distance(sides, p), r - kTol) << "trial " << trial << " move " << m;
      for (const Segment& s : sides)
        ASSERT_GT(cross(s.b - s.a, p - s.a), 0.0) << "left the triangle: trial " << trial;
    }
  }
}

TEST(Geometry, StartingInContactDoesNotSinkIn) {
  // A disc exactly at distance r (as the skin leaves it after contact) pushed inward stays.
  const std::vector<Segment> wall{{{-10, 5}, {10, 5}}};
  const Vec2 p{0, 4};
  const Vec2 q = move_disc(p, {0, 1}, 1.0, wall);
  EXPECT_GE(distance(wall[0], q), 1.0 - kTol);
  EXPECT_LE(q.y, 4.0 + kTol);
}

}  // namespace
}  // namespace unstuck

namespace unstuck {
namespace {

// The broad phase's grid changes no result: a PreparedSolids with a grid moves the disc to the
// same bits, with the same contacts, as the free move_disc over every segment, for segment sets
// of up to 200 segments (several words of a cell's set), moves within the grid's reach and
// beyond it, from inside the grid, on its cells' edges and outside it.
TEST(Geometry, GridBroadPhaseGivesTheBitsOfEverySegment) {
  Rng rng(20261222);
  int contacts_seen = 0, on_edges = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Segment> solids;
    const int n = 9 + static_cast<int>(rng.uniform01() * 200);  // a grid from 9 segments
    const double extent = std::pow(10.0, rng.uniform(0.5, 3));
    for (int i = 0; i < n; ++i) {
      const Vec2 a{rng.uniform(-extent, extent), rng.uniform(-extent, extent)};
      const double len = extent * std::pow(10.0, rng.uniform(-3, 0));
      const double t = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const Vec2 b = rng.uniform01() < 0.05 ? a : a + len * Vec2{std::cos(t), std::sin(t)};
      solids.push_back({a, b});
    }
    const double r = extent * std::pow(10.0, rng.uniform(-3, -0.5));
    const double reach = (1.0 + rng.uniform01()) * r * 1.5;
    const PreparedSolids grid(solids, reach), plain(solids);
    ASSERT_GT(grid.cell_words(), 0u);
    for (int m = 0; m < 200; ++m) {
      Vec2 p{rng.uniform(-1.2 * extent, 1.2 * extent), rng.uniform(-1.2 * extent, 1.2 * extent)};
      if (m % 4 == 0) {  // on a segment's end's cell edge: a multiple of the cell side from it
        const Segment& s = solids[static_cast<std::size_t>(rng.uniform01() * n) % solids.size()];
        p = s.a + Vec2{reach * std::floor(rng.uniform(-3, 3)),
                       reach * std::floor(rng.uniform(-3, 3))};
        ++on_edges;
      }
      if (m % 4 == 1) {  // just beside a segment
        const Segment& s = solids[static_cast<std::size_t>(rng.uniform01() * n) % solids.size()];
        p = s.a + rng.uniform01() * (s.b - s.a) +
            Vec2{rng.uniform(-2 * r, 2 * r), rng.uniform(-2 * r, 2 * r)};
      }
      const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const double len = r * std::pow(10.0, rng.uniform(-4, 1.5));  // within reach and beyond
      const Vec2 d = len * Vec2{std::cos(a), std::sin(a)};
      int c_free = 0, c_grid = 0, c_plain = 0;
      const Vec2 q_free = move_disc(p, d, r, solids, &c_free);
      const Vec2 q_grid = grid.move_disc(p, d, r, &c_grid);
      const Vec2 q_plain = plain.move_disc(p, d, r, &c_plain);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(q_grid.x), std::bit_cast<std::uint64_t>(q_free.x))
          << "trial " << trial << " move " << m;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(q_grid.y), std::bit_cast<std::uint64_t>(q_free.y))
          << "trial " << trial << " move " << m;
      ASSERT_EQ(c_grid, c_free);
      ASSERT_EQ(q_plain, q_free);
      ASSERT_EQ(c_plain, c_free);
      contacts_seen += c_free > 0;
    }
  }
  EXPECT_GT(contacts_seen, 2000);  // the moves meet segments, so a missed one would show
  EXPECT_GT(on_edges, 10000);
}

// A cell's set holds every segment a move it serves can meet, and cell() refuses what it cannot
// serve: a longer reach, a point outside the grid, not a number. Eight segments or fewer get no
// grid (a scan of their boxes is cheaper).
TEST(Geometry, GridCellsServeOnlyMovesWithinTheirReach) {
  std::vector<Segment> solids{{{0, 0}, {100, 0}}, {{0, 0}, {0, 100}}, {{50, 50}, {60, 50}}};
  for (int i = 0; i < 5; ++i) solids.push_back({{90.0 + i, 90}, {90.5 + i, 90}});  // far away
  EXPECT_EQ(PreparedSolids(solids, 5.0).cell_words(), 0u);  // 8 segments
  solids.push_back({{90, 95}, {91, 95}});
  const PreparedSolids grid(solids, 5.0);
  EXPECT_EQ(grid.cell_words(), 1u);
  const std::uint64_t* near_origin = grid.cell(1.0, 1.0, 5.0);
  ASSERT_NE(near_origin, nullptr);
  EXPECT_EQ(*near_origin, 0b011u);
  const std::uint64_t* middle = grid.cell(55.0, 52.0, 5.0);
  ASSERT_NE(middle, nullptr);
  EXPECT_EQ(*middle, 0b100u);
  EXPECT_EQ(grid.cell(1.0, 1.0, 5.1), nullptr);
  EXPECT_EQ(grid.cell(-10.0, 1.0, 1.0), nullptr);
  EXPECT_EQ(grid.cell(std::nan(""), 1.0, 1.0), nullptr);
  EXPECT_EQ(PreparedSolids(solids).cell(1.0, 1.0, 1.0), nullptr);  // no grid
  EXPECT_EQ(PreparedSolids(solids).cell_words(), 0u);
}

}  // namespace
}  // namespace unstuck
