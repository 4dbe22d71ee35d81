// DIR/benchmark.json of `unstuck benchmark`: the settings, the arenas drawn, one row per
// (arena, condition), the summaries and the tests (docs/benchmark.md describes every key).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "unstuck/benchmark.hpp"

namespace unstuck {

/// A finished benchmark, as its outputs record it.
struct BenchmarkOutcome {
  std::uint64_t seed = 1;
  std::vector<ArenaFamily> families;
  int arenas_per_family = 0;
  int trials = 0;
  long long max_steps = 0;
  std::vector<Condition> conditions;
  std::vector<BenchmarkArena> arenas;
  std::vector<std::string> arena_files;         ///< per arena, relative to the output directory
  std::vector<std::uint64_t> scenario_hashes;   ///< per arena, scenario_hash of its scenario
  std::vector<std::vector<BenchmarkRow>> rows;  ///< [arena][condition]
  BenchmarkSummary summary;
  long long total_steps = 0;
  double wall_seconds = 0.0;  ///< of the session that finished the benchmark
};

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
