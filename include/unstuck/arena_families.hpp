// Families of arenas (docs/arenas.md): the paper's built-in arena and four families drawn at random
// from a seed, each posing the trap of gradient following in another shape: U-shaped box
// canyons, a maze, clutter, and rooms joined by doorways. A generated arena is the paper's
// scenario (body, network, detectors, conditions, food rules, patch sizes) with another arena.
// Pure: no files, no terminal. docs/arenas.md describes the families and how they are drawn.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "unstuck/forager.hpp"

namespace unstuck {

/// The trap families (paper to rooms: the paper's food in other arenas) and the task families
/// (sparse, regrowth, decoys: other food, where "no reward lately" and "stuck or looping"
/// part ways; docs/arenas.md). New families go at the end: a family's place seeds its arenas.
enum class ArenaFamily { paper, box_canyon, maze, clutter, rooms, sparse, regrowth, decoys };
inline constexpr std::array<ArenaFamily, 8> kAllArenaFamilies = {
    ArenaFamily::paper,  ArenaFamily::box_canyon, ArenaFamily::maze,     ArenaFamily::clutter,
    ArenaFamily::rooms,  ArenaFamily::sparse,     ArenaFamily::regrowth, ArenaFamily::decoys};
/// The regrowth family's food.regrow_rate [size/s]: a patch of the paper's size 1 grows back
/// from nothing in 50 s, and is there again to be eaten (size 0.05) 2.5 s after it is gone.
inline constexpr double kRegrowthFamilyRate = 0.02;
/// The task families alone.
inline constexpr std::array<ArenaFamily, 3> kTaskArenaFamilies = {
    ArenaFamily::sparse, ArenaFamily::regrowth, ArenaFamily::decoys};

/// "paper", "box-canyon", "maze", "clutter", "rooms", "sparse", "regrowth", "decoys".
std::string_view arena_family_name(ArenaFamily family);
std::optional<ArenaFamily> parse_arena_family(std::string_view name);
/// "paper, box-canyon, ..., decoys": the names, for messages that list them.
std::string arena_family_choices();

/// A generated arena failed its own check (arena_problems()): a bug in the generator, not bad
/// input. The message names the family and the seed.
class ArenaCheckFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The cell side and the body radius arena_problems() floods at: a fifth of the body radius,
/// and the body radius plus √2 cells. At that radius every passage the fill finds open is at
/// least the body's diameter wide (reachability.hpp: a gap the fill crosses is at least
/// 2 (radius − √2 cell) wide), so a patch it reaches can be reached by the body itself; and
/// every passage wider than the diameter plus 2√2 cells (1.13 body radii) is found open.
struct ArenaCheckFill {
  double cell = 0.0;
  double radius = 0.0;
};
ArenaCheckFill arena_check_fill(const Scenario& scenario);

/// Why `scenario`'s arena is unfit for trials, one line per problem (empty: none):
/// - it fails ForagerModel's validation (the message says which key);
/// - a barrier leaves the walled rectangle [0, width] × [0, height] (the walls themselves are
///   the rectangle's sides, which ForagerModel always adds, so the arena is closed);
/// - a patch's rim comes within one body radius of a wall or barrier;
/// - less than a quarter of a 16 × 16 grid of points in the start region are free starts
///   (ForagerModel::is_free with the start's margin, as draw_start asks);
/// - from one of the free grid points nearest the region's four corners and its centre (which
///   stand for every start), some patch cannot be reached by the flood fill of
///   reachable_targets() at arena_check_fill()'s radius; with no free grid point, the fill
///   starts from the whole region.
std::vector<std::string> arena_problems(const Scenario& scenario);

/// The paper's scenario with the arena of `family` drawn from `seed` (ignored for the paper
/// family, which is paper_scenario() itself). The task families change the food as well:
/// sparse a 200 × 200 u arena with three half-size patches far apart, regrowth food that grows
/// back (food.regrow_rate), decoys three scented patches without food beside the four. The same (family, seed) gives the same scenario,
/// bit for bit, on every machine: the draws come from one Rng stream and the geometry uses only
/// correctly rounded arithmetic and portable_sin_cos; coordinates are rounded to 0.1 u.
/// Placement rejects candidates that break a family's spacing rules and draws again from the
/// same stream (docs/arenas.md says how often at most); the finished arena is then checked with
/// arena_problems() and never redrawn: a problem throws ArenaCheckFailed naming the family and
/// the seed.
Scenario generate_arena(ArenaFamily family, std::uint64_t seed);

/// generate_arena() from another base scenario instead of the paper's: everything but the arena
/// is the base's, the patches keep the base's count and sizes, and the spacing rules are in the
/// base's body radii; the layouts' other sizes are drawn for the paper's 100 × 100 u arena. A
/// base whose body does not fit the families' layouts gives ArenaCheckFailed.
Scenario generate_arena(ArenaFamily family, std::uint64_t seed, const Scenario& base);

}  // namespace unstuck
