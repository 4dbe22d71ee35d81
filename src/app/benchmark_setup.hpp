// A benchmark from its settings, for every front end (`unstuck benchmark`'s flags and
// unstuck.benchmark()'s keywords): the checks, the arenas drawn and written as scenario files,
// and the models their trials run on; and the settings as the benchmark's journal header,
// DIR/journal/benchmark.json, records them. The run itself is the core's
// (run_benchmark_arenas, include/unstuck/benchmark.hpp); benchmark.json is benchmark_json.hpp's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "unstuck/benchmark.hpp"

namespace unstuck {

/// A benchmark's settings, names as a user gives them.
struct BenchmarkSettings {
  std::vector<std::string> families = {"paper", "box-canyon", "maze", "clutter", "rooms"};
  int arenas = 20;  ///< per family (the paper family, whose seed is ignored, gives one)
  int trials = 100;
  long long max_steps = 1'000'000;
  std::uint64_t seed = 1;
  std::vector<std::string> conditions;  ///< empty: every condition of the table
  std::vector<std::string> settings;    ///< KEY=VALUE on the paper scenario, the arenas' base
  int lanes = 0;
  /// "shared" (paired: trial k of every condition in an arena starts from the same pose) or
  /// "independent" (each condition's trial k draws its own), as reproduce --starts.
  std::string starts = "shared";
};

/// One arena, ready to run.
struct PreparedArena {
  BenchmarkArena arena;
  std::string file;  ///< its scenario file's name in DIR/arenas (benchmark_arena_file)
  std::string toml;  ///< the file's text: what `unstuck arena` writes, with a comment line
  /// The model of the file as read back, as `reproduce --scenario FILE` reads it.
  std::unique_ptr<const ForagerModel> model;
  std::uint64_t hash = 0;  ///< scenario_hash of that scenario
};

struct PreparedBenchmark {
  std::vector<ArenaFamily> families;
  ExperimentConfig config;  ///< trials, seed, step limit, lanes, conditions (all if none given)
  std::vector<PreparedArena> arenas;
  /// The arenas as run_benchmark_arenas takes them, files as "arenas/FILE".
  std::vector<BenchmarkRunArena> run_arenas() const;
};

/// Checks the settings and draws every arena, before anything runs. `prefix` goes before the
/// settings' names in a message: "--" for the command line's flags (--families, --arenas,
/// --conditions, --set), "" for Python's keywords. Throws InvalidInput; a drawn arena that
/// fails its checks throws ArenaCheckFailed (a bug, not bad input).
PreparedBenchmark prepare_benchmark(const BenchmarkSettings& settings, const std::string& prefix);

/// The settings as DIR/journal/benchmark.json records them (conditions: their names, all of
/// them if none were given).
nlohmann::ordered_json benchmark_journal_header(const BenchmarkSettings& settings);

/// Reads DIR/journal/benchmark.json at `path`. Throws InvalidInput naming the file and the key
/// if it is malformed.
BenchmarkSettings read_benchmark_journal_header(const std::filesystem::path& path);

}  // namespace unstuck
