// One scale between the field's robots and the forager: lengths the field states in metres (Nav2's
// required_movement_radius, move_base's oscillation_distance, a back-up's length) become arena
// units by the body's radius against a small robot's, 2 u to 0.2 m. Times are seconds in both.
#pragma once

namespace unstuck {

/// Arena units per metre: the forager's body radius (2 u) over a small robot's (0.2 m).
inline constexpr double units_per_metre = 10.0;

/// A length stated in metres, in arena units.
constexpr double metres(double m) { return m * units_per_metre; }

}  // namespace unstuck
