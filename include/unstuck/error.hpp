// The library's recoverable error channel: bad parameters and bad input throw InvalidInput
// with the name of what was wrong. Broken internal invariants are assert()s instead.
#pragma once

#include <stdexcept>
#include <string>

namespace unstuck {

/// Thrown when a definition or input is invalid; the message names the key, flag, file, row
/// or column and what was expected. The CLI maps it to exit status 2.
class InvalidInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws InvalidInput("<name>: expected <expectation>, got <value>") unless ok.
void require(bool ok, const std::string& name, const std::string& expectation, double value);

}  // namespace unstuck
