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
  /// KEY=VALUE on the paper scenario, the arenas' base; CONDITION:KEY=VALUE on that condition's
  /// trials alone, on top of each arena's file (as `reproduce --scenario FILE --set KEY=VALUE`).
  std::vector<std::string> settings;
  /// A tuned-settings file (read_settings_file): per condition, settings as CONDITION:KEY=VALUE
  /// would give them, before those of `settings` (so a `settings` entry of the same key wins).
  std::string settings_file;
  int lanes = 0;
  /// "shared" (paired: trial k of every condition in an arena starts from the same pose) or
  /// "independent" (each condition's trial k draws its own), as reproduce --starts.
  std::string starts = "shared";
};

/// The settings of a tuned-settings file (JSON, docs/benchmark.md, "Tuned settings"): its
/// `conditions` object, condition name -> {scenario key: value}, as (condition, KEY=VALUE)
/// pairs in the file's order, VALUE as TOML text. Other top-level keys: `unstuck_settings` (1)
/// and `provenance` (anything; not read). Throws InvalidInput naming the file and the key (the
/// line and column of a JSON syntax error) for anything else, an unknown condition included.
std::vector<std::pair<std::string, std::string>> read_settings_file(
    const std::string& path, const std::string& flag = "--settings");

/// One arena, ready to run.
struct PreparedArena {
  BenchmarkArena arena;
  std::string file;  ///< its scenario file's name in DIR/arenas (benchmark_arena_file)
  std::string toml;  ///< the file's text: what `unstuck arena` writes, with a comment line
  /// The model of the file as read back, as `reproduce --scenario FILE` reads it.
  std::unique_ptr<const ForagerModel> model;
  std::uint64_t hash = 0;  ///< scenario_hash of that scenario
  /// Per condition of the config, the model of a condition with settings of its own (the file
  /// as read back with them applied); null for `model`.
  std::vector<std::shared_ptr<const ForagerModel>> condition_models;
  /// The model condition `c` (of the config) runs on.
  const ForagerModel& model_of(std::size_t c) const {
    return c < condition_models.size() && condition_models[c] ? *condition_models[c] : *model;
  }
};

struct PreparedBenchmark {
  std::vector<ArenaFamily> families;
  ExperimentConfig config;  ///< trials, seed, step limit, lanes, conditions (all if none given)
  std::vector<PreparedArena> arenas;
  /// Per condition of the config, its own settings (KEY=VALUE, the file's then --set's), as its
  /// rows' `reproduce` commands give them.
  std::vector<std::vector<std::string>> condition_settings;
  /// The arenas as run_benchmark_arenas takes them, files as "arenas/FILE".
  std::vector<BenchmarkRunArena> run_arenas() const;
};

/// Checks the settings and draws every arena, before anything runs. `prefix` goes before the
/// settings' names in a message: "--" for the command line's flags (--families, --arenas,
/// --conditions, --set), "" for Python's keywords. Throws InvalidInput; a drawn arena that
/// fails its checks throws ArenaCheckFailed (a bug, not bad input).
PreparedBenchmark prepare_benchmark(const BenchmarkSettings& settings, const std::string& prefix);

/// The settings as DIR/journal/benchmark.json records them (conditions: their names, all of
/// them if none were given), with the conditions' own settings as `prepared` resolved them.
nlohmann::ordered_json benchmark_journal_header(const BenchmarkSettings& settings,
                                                const PreparedBenchmark& prepared);

/// The conditions' own settings a journal header records (condition name -> KEY=VALUE list;
/// empty for a header written before they were recorded).
std::vector<std::pair<std::string, std::vector<std::string>>> journal_condition_settings(
    const std::filesystem::path& path);

/// prepared.condition_settings by condition name, conditions without settings left out.
std::vector<std::pair<std::string, std::vector<std::string>>> named_condition_settings(
    const PreparedBenchmark& prepared);

/// Reads DIR/journal/benchmark.json at `path`. Throws InvalidInput naming the file and the key
/// if it is malformed.
BenchmarkSettings read_benchmark_journal_header(const std::filesystem::path& path);

}  // namespace unstuck
