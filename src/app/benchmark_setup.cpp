#include "benchmark_setup.hpp"

#include <algorithm>
#include <optional>

#include "benchmark_json.hpp"
#include "experiment_options.hpp"
#include "input_file.hpp"
#include "results_json.hpp"
#include "scenario_toml.hpp"
#include "unstuck/arena_families.hpp"
#include "unstuck/error.hpp"

namespace unstuck {

namespace {

using json = nlohmann::ordered_json;

std::vector<ArenaFamily> families_or_throw(const std::vector<std::string>& names,
                                           const std::string& what) {
  std::vector<ArenaFamily> out;
  for (const std::string& name : names) {
    const std::optional<ArenaFamily> f = parse_arena_family(name);
    if (!f)
      throw InvalidInput(what + ": unknown arena family '" + name + "' (expected " +
                         arena_family_choices() + ")");
    if (std::find(out.begin(), out.end(), *f) != out.end())
      throw InvalidInput(what + ": expected each family once, got '" + name + "' twice");
    out.push_back(*f);
  }
  if (out.empty()) throw InvalidInput(what + ": expected at least one arena family");
  return out;
}

std::string shell_list(const std::vector<std::string>& settings) {
  std::string out;
  for (const std::string& s : settings) out += " --set '" + s + "'";
  return out;
}

PreparedArena prepare_arena(const BenchmarkArena& a, const Scenario& base,
                            const std::vector<std::string>& settings) {
  PreparedArena p;
  p.arena = a;
  p.file = benchmark_arena_file(a);
  // A failed check throws ArenaCheckFailed, naming family and seed: a bug, exit status 1, unless
  // --set changed the scenario the family draws from (a body too large for its corridors, say):
  // then it is the settings' doing, exit 2.
  Scenario drawn;
  try {
    drawn = generate_arena(a.family, a.seed, base);
  } catch (const ArenaCheckFailed& e) {
    if (settings.empty()) throw;
    // The check's own reason, without its "a bug in the generator" (it is not one here).
    std::string why = e.what();
    const std::string marker = "validation: ";
    if (const std::size_t at = why.find(marker); at != std::string::npos)
      why = why.substr(at + marker.size());
    throw InvalidInput(shell_list(settings).substr(1) + ": the " +
                       std::string(arena_family_name(a.family)) + " family cannot draw arena " +
                       std::to_string(a.seed) + " from the scenario these settings make (" + why +
                       "); expected settings its layouts fit (docs/arenas.md)");
  }
  const std::string family(arena_family_name(a.family));
  const std::string command =
      "unstuck arena --family " + family +
      (a.family == ArenaFamily::paper ? std::string() : " --seed " + std::to_string(a.seed));
  // Without --set, the very file `unstuck arena` writes.
  p.toml = (settings.empty() ? "# Written by: " + command + "\n"
                             : "# Written by: unstuck benchmark: " + command +
                                   " from the paper scenario with" + shell_list(settings) + "\n") +
           scenario_to_toml(drawn);
  // The trials run on the file as read back, as `reproduce --scenario FILE` reads it.
  const Scenario read = scenario_from_toml(p.toml, p.file);
  p.model = std::make_unique<const ForagerModel>(read);
  p.hash = scenario_hash(scenario_to_toml(read));
  return p;
}

}  // namespace

std::vector<BenchmarkRunArena> PreparedBenchmark::run_arenas() const {
  std::vector<BenchmarkRunArena> out;
  for (const PreparedArena& a : arenas)
    out.push_back({a.arena, a.model.get(), "arenas/" + a.file, a.hash});
  return out;
}

PreparedBenchmark prepare_benchmark(const BenchmarkSettings& s, const std::string& prefix) {
  PreparedBenchmark b;
  b.families = families_or_throw(s.families, prefix + "families");
  if (s.arenas < 1) require(false, prefix + "arenas", "at least 1", s.arenas);
  // A benchmark compares every row unless told which; its trials are paired unless told
  // otherwise: trial k of every condition starts from the pose of start_seed(seed, k) in the
  // arena (common random numbers), each condition's noise from its own trial_seed stream.
  b.config = experiment_config({s.trials, s.seed, 1, s.lanes, s.max_steps, s.conditions, s.starts},
                               all_conditions(), prefix);
  const Scenario base =
      apply_settings(paper_scenario(), s.settings, prefix.empty() ? "settings" : "--set");
  for (const BenchmarkArena& a : benchmark_arenas(s.seed, b.families, s.arenas))
    b.arenas.push_back(prepare_arena(a, base, s.settings));
  for (const PreparedArena& a : b.arenas) check_conditions(*a.model, b.config.conditions);
  return b;
}

json benchmark_journal_header(const BenchmarkSettings& s) {
  std::vector<std::string> conditions = s.conditions;
  if (conditions.empty()) {
    for (Condition c : all_conditions()) conditions.emplace_back(c.name());
  }
  return {{"unstuck_benchmark_journal", 1},
          {"seed", s.seed},
          {"families", s.families},
          {"arenas", s.arenas},
          {"trials", s.trials},
          {"max_steps", s.max_steps},
          {"conditions", conditions},
          {"settings", s.settings},
          {"starts", s.starts}};
}

BenchmarkSettings read_benchmark_journal_header(const std::filesystem::path& path) {
  const std::string where = path.string();
  json h;
  try {
    h = json::parse(read_input_file(where, "benchmark journal header", 1 << 20));
  } catch (const json::exception& e) {
    throw InvalidInput(where + ": malformed benchmark journal header (" + e.what() + ")");
  }
  auto field = [&](const char* key) -> const json& {
    if (!h.is_object() || !h.contains(key))
      throw InvalidInput(where + ": missing key '" + std::string(key) + "'");
    return h[key];
  };
  if (field("unstuck_benchmark_journal") != 1)
    throw InvalidInput(where + ": 'unstuck_benchmark_journal': expected 1");
  try {
    BenchmarkSettings j;
    j.seed = field("seed").get<std::uint64_t>();
    j.families = field("families").get<std::vector<std::string>>();
    j.arenas = field("arenas").get<int>();
    j.trials = field("trials").get<int>();
    j.max_steps = field("max_steps").get<long long>();
    j.conditions = field("conditions").get<std::vector<std::string>>();
    j.settings = field("settings").get<std::vector<std::string>>();
    // Journals written before paired starts were the default ran independent starts.
    j.starts = h.contains("starts") ? h["starts"].get<std::string>() : "independent";
    return j;
  } catch (const json::exception& e) {
    throw InvalidInput(where + ": malformed benchmark journal header (" + e.what() + ")");
  }
}

}  // namespace unstuck
