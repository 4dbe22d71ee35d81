#include "unstuck/error.hpp"

#include <sstream>

namespace unstuck {

void require(bool ok, const std::string& name, const std::string& expectation, double value) {
  if (ok) return;
  std::ostringstream message;
  message.precision(17);
  message << name << ": expected " << expectation << ", got " << value;
  throw InvalidInput(message.str());
}

}  // namespace unstuck
