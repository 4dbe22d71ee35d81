// Whole numbers as the terminal, the figures and the pages show them: digits grouped in
// thousands with commas (1,000,000). One definition for the CLI (src/cli) and the renderer
// (src/render); header-only, so that the Python extension's drawing code needs no library.
#pragma once

#include <cmath>
#include <string>

namespace unstuck {

/// "1,234,567", "-1,000", "0".
inline std::string with_commas(long long value) {
  // The magnitude as unsigned, so that the most negative value has one too.
  const unsigned long long magnitude = value < 0 ? 0ULL - static_cast<unsigned long long>(value)
                                                 : static_cast<unsigned long long>(value);
  const std::string digits = std::to_string(magnitude);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return (value < 0 ? "-" : "") + out;
}

/// `value` rounded to the nearest whole number, with_commas; `missing` if it is not finite.
inline std::string with_commas(double value, const std::string& missing) {
  return std::isfinite(value) ? with_commas(std::llround(value)) : missing;
}

}  // namespace unstuck
