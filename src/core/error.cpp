#include "unstuck/error.hpp"

#include <charconv>

namespace unstuck {

void require(bool ok, const std::string& name, const std::string& expectation, double value) {
  if (ok) return;
  // Shortest text that reads back as the same double: "got 0.3", not "got 0.29999999999999999".
  char number[64];
  const auto end = std::to_chars(number, number + sizeof number, value).ptr;
  throw InvalidInput(name + ": expected " + expectation + ", got " + std::string(number, end));
}

}  // namespace unstuck
