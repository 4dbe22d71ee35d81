#include "scenario_checks.hpp"

#include "scenario_toml.hpp"
#include "unstuck/reachability.hpp"

namespace unstuck {

int warn_unreachable_patches(const Scenario& s, const std::string& source, std::ostream& out) {
  const Reachability reach = patch_reachability(s);
  int unreachable = 0;
  for (std::size_t i = 0; i < reach.reachable.size(); ++i) {
    if (reach.reachable[i]) continue;
    ++unreachable;
    const PatchDef& p = s.arena.patches[i];
    out << "unstuck: warning: " << source << ": arena.patches[" << i << "] at ("
        << format_double(p.center.x) << ", " << format_double(p.center.y)
        << ") cannot be reached from arena.start_region by a body of radius "
        << format_double(s.body.radius) << " (walls and barriers close it off; flood fill on a "
        << format_double(reach.cell) << " u grid): no trial can find all food\n";
  }
  return unreachable;
}

}  // namespace unstuck
