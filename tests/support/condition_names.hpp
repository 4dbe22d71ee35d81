// Conditions by name, for tests (src/ names no condition in code: they are rows of the table).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include "unstuck/conditions.hpp"

namespace unstuck::testing {

/// The condition table's row called `name`; throws if there is none.
inline Condition condition(std::string_view name) {
  if (const std::optional<Condition> c = parse_condition(name)) return *c;
  throw std::invalid_argument("no condition named '" + std::string(name) + "'");
}

}  // namespace unstuck::testing
