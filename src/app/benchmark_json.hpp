// DIR/benchmark.json of `unstuck benchmark`: the settings, the arenas drawn, one row per
// (arena, condition), the summaries and the tests (docs/benchmark.md describes every key).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "unstuck/benchmark.hpp"

namespace unstuck {

/// The name an arena's scenario file has in DIR/arenas: "FAMILY-SEED.toml" ("paper.toml").
std::string benchmark_arena_file(const BenchmarkArena& arena);

/// The command that runs exactly the trials of one row: `unstuck reproduce --scenario FILE
/// --seed S --trials T --max-steps M --conditions C`, FILE as given.
std::string benchmark_row_command(const BenchmarkOutcome& b, std::size_t condition,
                                  const std::string& scenario_path);

/// "%016x" of a hash, as the journals write it.
std::string hex_hash(std::uint64_t value);

/// The benchmark.json document. `command` is the command line that produced it.
nlohmann::ordered_json benchmark_to_json(const BenchmarkOutcome& b, const std::string& command);

}  // namespace unstuck
