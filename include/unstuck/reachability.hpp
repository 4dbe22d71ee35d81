// Which food patches a disc-shaped body can reach from its start region, moving among the walls
// and barriers: a flood fill over a grid of the arena at the body's radius. Pure (no I/O, no
// state); used to warn about scenarios whose barriers seal food away, and meant for checking
// generated arenas.
//
// The grid over-approximates the free space, so the answer errs one way only: a patch said to be
// unreachable cannot be reached by any path (see reachable_targets()); a passage narrower than
// the body by less than about two cells may be taken as passable.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "unstuck/forager.hpp"
#include "unstuck/geometry.hpp"

namespace unstuck {

/// A disc to reach: the body reaches it when their rims touch.
struct Disc {
  Vec2 center;
  double radius = 0.0;
};

/// The walled arena [0, width] × [0, height] with its barriers, the body's radius and where the
/// body may start.
struct ReachArena {
  double width = 0.0, height = 0.0;
  std::span<const Segment> barriers;
  Rect start_region;
  double body_radius = 0.0;
};

struct Reachability {
  double cell = 0.0;  ///< side of the grid's square cells [u]
  std::size_t columns = 0, rows = 0;
  bool start_free = false;      ///< some cell of the start region may hold the body
  std::vector<bool> reachable;  ///< per target: may be touched (false: certainly cannot be)
};

/// The cell side used when none is given: a tenth of the body radius, coarsened if need be so
/// that the grid has at most 4 million cells (2,000 × 2,000 for a square arena).
double default_reach_cell(const ReachArena& arena);

/// Flood fill from the start region over square cells of side `cell` (0: default_reach_cell()).
///
/// A cell is open when its centre is at least body_radius − cell/√2 (less 10⁻⁶ (1 + radius)
/// for rounding and the contact skin of the collision) from every wall and barrier. Every
/// point of a cell lies within cell/√2 of its centre, and the distance to a segment changes
/// no faster than the point moves, so every cell holding a point where the body fits (at
/// least body_radius from every solid) is open. Open cells are joined to their eight
/// neighbours, so the cells a continuous path of the body passes through are connected; the
/// fill starts from the open cells that meet the start region, and a target counts as reachable
/// when a reached cell's centre lies within body_radius + target radius + cell/√2 of the
/// target's centre. Hence a target found unreachable cannot be reached by any path.
///
/// The converse holds up to the slack: two neighbouring open centres are at most √2·cell apart,
/// so where the fill crosses a gap, some point of the gap lies at least
/// body_radius − √2·cell from its sides. A gap narrower than 2·body_radius − 2√2·cell (the
/// body's diameter less 0.28 radius at the default cell) is therefore always found closed;
/// one between that and the diameter may be taken as open.
///
/// Cost: columns × rows bytes, and time for the fill in proportion, plus, per wall and
/// barrier, a distance for each cell of its bounding box widened by the body radius.
Reachability reachable_targets(const ReachArena& arena, std::span<const Disc> targets,
                               double cell = 0.0);

/// reachable_targets() for a scenario's patches (their starting radii), body and start region.
Reachability patch_reachability(const Scenario& scenario, double cell = 0.0);

}  // namespace unstuck
