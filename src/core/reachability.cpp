#include "unstuck/reachability.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "unstuck/error.hpp"

namespace unstuck {

namespace {

constexpr double kMaxDefaultCells = 4e6;
constexpr double kMaxCells = 16777216.0;  // 2^24: 16 MB of grid, whatever cell is asked for

}  // namespace

double default_reach_cell(const ReachArena& a) {
  double cell = a.body_radius / 10.0;
  if ((a.width / cell) * (a.height / cell) > kMaxDefaultCells)
    cell = std::sqrt(a.width * a.height / kMaxDefaultCells);
  return cell;
}

Reachability reachable_targets(const ReachArena& a, std::span<const Disc> targets, double cell) {
  require(std::isfinite(a.width) && a.width > 0, "width", "a finite value > 0", a.width);
  require(std::isfinite(a.height) && a.height > 0, "height", "a finite value > 0", a.height);
  require(std::isfinite(a.body_radius) && a.body_radius > 0, "body radius", "a finite value > 0",
          a.body_radius);
  if (cell == 0.0) cell = default_reach_cell(a);
  require(std::isfinite(cell) && cell > 0, "cell", "a finite value > 0", cell);
  const double nx = std::max(1.0, std::ceil(a.width / cell));
  const double ny = std::max(1.0, std::ceil(a.height / cell));
  require(nx * ny <= kMaxCells, "cell", "a cell giving at most 2^24 grid cells", cell);

  Reachability out;
  out.cell = cell;
  out.columns = static_cast<std::size_t>(nx);
  out.rows = static_cast<std::size_t>(ny);
  const std::size_t cols = out.columns, rows = out.rows;
  const double r = a.body_radius;
  const double slack = cell * std::sqrt(0.5);  // farthest a point of a cell is from its centre
  const double clear = r - slack - 1e-6 * (1.0 + r);
  auto centre = [cell](std::size_t i, std::size_t j) {
    return Vec2{(static_cast<double>(i) + 0.5) * cell, (static_cast<double>(j) + 0.5) * cell};
  };
  // Index range of the cells whose centres lie in [lo, hi] along one axis.
  auto centres_in = [cell](double lo, double hi, std::size_t n, std::size_t& first,
                           std::size_t& last) {
    const double f = std::max(0.0, std::ceil(lo / cell - 0.5));
    const double l = std::min(static_cast<double>(n) - 1.0, std::floor(hi / cell - 0.5));
    if (!(f <= l)) return false;
    first = static_cast<std::size_t>(f);
    last = static_cast<std::size_t>(l);
    return true;
  };

  // 0: open, 1: blocked, 2: reached.
  std::vector<std::uint8_t> grid(cols * rows, 0);
  std::vector<Segment> solids = {{{0, 0}, {a.width, 0}},
                                 {{a.width, 0}, {a.width, a.height}},
                                 {{a.width, a.height}, {0, a.height}},
                                 {{0, a.height}, {0, 0}}};
  for (std::size_t k = 0; k < a.barriers.size(); ++k) {
    const Segment& s = a.barriers[k];
    for (double v : {s.a.x, s.a.y, s.b.x, s.b.y})
      require(std::isfinite(v), "barriers[" + std::to_string(k) + "]", "finite coordinates", v);
    solids.push_back(s);
  }
  if (clear > 0) {
    for (const Segment& s : solids) {
      std::size_t i0, i1, j0, j1;
      if (!centres_in(std::min(s.a.x, s.b.x) - clear, std::max(s.a.x, s.b.x) + clear, cols, i0,
                      i1) ||
          !centres_in(std::min(s.a.y, s.b.y) - clear, std::max(s.a.y, s.b.y) + clear, rows, j0, j1))
        continue;
      for (std::size_t j = j0; j <= j1; ++j) {
        for (std::size_t i = i0; i <= i1; ++i) {
          std::uint8_t& g = grid[j * cols + i];
          if (g == 0 && distance(s, centre(i, j)) < clear) g = 1;
        }
      }
    }
  }

  // The cells that meet the start region (every point of the region lies in one of them).
  const Rect& sr = a.start_region;
  auto index_of = [cell](double v, std::size_t n) {
    const double k = std::floor(v / cell);
    return static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(n) - 1.0));
  };
  std::vector<std::size_t> frontier;
  if (std::isfinite(sr.x0) && std::isfinite(sr.x1) && std::isfinite(sr.y0) &&
      std::isfinite(sr.y1) && sr.x0 <= sr.x1 && sr.y0 <= sr.y1) {
    for (std::size_t j = index_of(sr.y0, rows); j <= index_of(sr.y1, rows); ++j) {
      for (std::size_t i = index_of(sr.x0, cols); i <= index_of(sr.x1, cols); ++i) {
        std::uint8_t& g = grid[j * cols + i];
        if (g == 0) {
          g = 2;
          frontier.push_back(j * cols + i);
        }
      }
    }
  }
  out.start_free = !frontier.empty();
  // Fill over the eight neighbours (depth-first: the order does not change what is reached).
  while (!frontier.empty()) {
    const std::size_t at = frontier.back();
    frontier.pop_back();
    const std::size_t i = at % cols, j = at / cols;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if ((di < 0 && i == 0) || (di > 0 && i + 1 == cols) || (dj < 0 && j == 0) ||
            (dj > 0 && j + 1 == rows))
          continue;
        const std::size_t n = (dj < 0 ? j - 1 : j + static_cast<std::size_t>(dj)) * cols +
                              (di < 0 ? i - 1 : i + static_cast<std::size_t>(di));
        if (grid[n] == 0) {
          grid[n] = 2;
          frontier.push_back(n);
        }
      }
    }
  }

  out.reachable.assign(targets.size(), false);
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const Disc& d = targets[t];
    const double reach = r + d.radius + slack + 1e-6 * (1.0 + r);
    std::size_t i0, i1, j0, j1;
    if (!(std::isfinite(d.center.x) && std::isfinite(d.center.y) && std::isfinite(reach)) ||
        !centres_in(d.center.x - reach, d.center.x + reach, cols, i0, i1) ||
        !centres_in(d.center.y - reach, d.center.y + reach, rows, j0, j1))
      continue;
    for (std::size_t j = j0; j <= j1 && !out.reachable[t]; ++j) {
      for (std::size_t i = i0; i <= i1; ++i) {
        if (grid[j * cols + i] == 2 && norm(centre(i, j) - d.center) <= reach) {
          out.reachable[t] = true;
          break;
        }
      }
    }
  }
  return out;
}

Reachability patch_reachability(const Scenario& s, double cell) {
  std::vector<Disc> patches;
  for (const PatchDef& p : s.arena.patches)
    patches.push_back({p.center, s.food.radius_per_sqrt_size * std::sqrt(p.size)});
  const ReachArena arena{s.arena.width, s.arena.height, s.arena.barriers, s.arena.start_region,
                         s.body.radius};
  return reachable_targets(arena, patches, cell);
}

}  // namespace unstuck
