// Test helper: the message of the InvalidInput an action throws.
#pragma once

#include <string>

#include "unstuck/error.hpp"

namespace unstuck::testing {

/// The message of the InvalidInput thrown by f, or "" if none was thrown.
template <class F>
std::string invalid_message(F&& f) {
  try {
    f();
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

}  // namespace unstuck::testing
