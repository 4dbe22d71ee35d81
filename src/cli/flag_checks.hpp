// Checks of command-line values that CLI11's built-in validators do not make.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdint>
#include <string>

#include "unstuck/limits.hpp"

namespace unstuck::cli {

/// An experiment seed: a decimal integer in [0, 2^64 − 1]. CLI11 alone would wrap "-1" to
/// 2^64 − 1 and saturate an overflowing number; both are refused here instead.
inline CLI::Validator seed_validator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        if (text.empty() || ec != std::errc() || ptr != end)
          return "expected a seed: a whole number from 0 to 18446744073709551615, got '" + text +
                 "'";
        return {};
      },
      "SEED in [0, 2^64-1]");
}

/// A whole number in [low, high]: "2e3" and "abc" are named as not whole numbers, where CLI11's
/// Range would call them out of range.
inline CLI::Validator whole_range(long long low, long long high) {
  return CLI::Validator(
      [low, high](std::string& text) -> std::string {
        long long value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        const std::string range = "[" + std::to_string(low) + ", " + std::to_string(high) + "]";
        if (text.empty() || (ec != std::errc() && ec != std::errc::result_out_of_range) ||
            ptr != end)
          return "expected a whole number in " + range + ", got '" + text + "'";
        if (ec == std::errc::result_out_of_range || value < low || value > high)
          return "expected a value in " + range + ", got " + text;
        return {};
      },
      "INT in [" + std::to_string(low) + ", " + std::to_string(high) + "]");
}

}  // namespace unstuck::cli
