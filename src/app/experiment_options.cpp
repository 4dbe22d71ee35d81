#include "experiment_options.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "unstuck/arena_families.hpp"
#include "unstuck/benchmark.hpp"
#include "unstuck/error.hpp"
#include "scenario_toml.hpp"

namespace unstuck {

Condition condition_or_throw(const std::string& name, const std::string& what) {
  if (auto c = parse_condition(name)) return *c;
  throw InvalidInput(what + ": unknown condition '" + name + "' (expected " + condition_choices() +
                     ")");
}

Starts starts_or_throw(const std::string& name, const std::string& what) {
  if (auto s = parse_starts(name)) return *s;
  throw InvalidInput(what + ": unknown start mode '" + name + "' (expected independent or shared)");
}

ExperimentConfig experiment_config(const ExperimentOptions& o,
                                   const std::vector<Condition>& default_conditions,
                                   const std::string& prefix) {
  ExperimentConfig config;
  config.trials = o.trials;
  config.seed = o.seed;
  config.threads = o.threads;
  config.lanes = o.lanes;
  config.max_steps = o.max_steps;
  config.starts = starts_or_throw(o.starts, prefix + "starts");
  config.conditions = default_conditions;
  if (!o.conditions.empty()) {
    config.conditions.clear();
    for (const std::string& name : o.conditions)
      config.conditions.push_back(condition_or_throw(name, prefix + "conditions"));
  }
  config.validate();
  return config;
}

namespace {

// A setting's name in a message: a flag (--max-steps) after the prefix "--", else the keyword.
std::string setting_name(const std::string& prefix, std::string name) {
  if (prefix == "--") {
    for (char& c : name) c = c == '_' ? '-' : c;
  }
  return prefix + name;
}

}  // namespace

PreparedEvaluation prepare_evaluation(const EvaluationSettings& s, const Scenario& base,
                                      const std::string& prefix,
                                      const std::string& settings_name) {
  const auto name = [&prefix](const char* n) { return setting_name(prefix, n); };
  require(s.trials >= 1, name("trials"), "at least 1", s.trials);
  require(s.arenas >= 1, name("arenas"), "at least 1", s.arenas);
  require(s.threads >= 0, name("threads"), "0 (all cores) or more", s.threads);
  require(s.bootstrap >= 0, name("bootstrap"), "0 (no intervals) or more resamples", s.bootstrap);
  if (s.horizons.empty()) throw InvalidInput(name("horizons") + ": expected at least one horizon");
  for (std::size_t i = 0; i < s.horizons.size(); ++i) {
    require(std::isfinite(s.horizons[i]) && s.horizons[i] >= base.dt, name("horizons"),
            "seconds of at least one step (" + format_double(base.dt) + " s)", s.horizons[i]);
    if (i > 0 && !(s.horizons[i] > s.horizons[i - 1]))
      throw InvalidInput(name("horizons") + ": expected ascending values, got " +
                         format_double(s.horizons[i]) + " after " +
                         format_double(s.horizons[i - 1]));
  }
  const long long longest = std::llround(s.horizons.back() / base.dt);
  require(s.max_steps >= 2 * longest, name("max_steps"),
          "at least twice the longest horizon (" + std::to_string(2 * longest) + " steps)",
          static_cast<double>(s.max_steps));
  PreparedEvaluation p;
  EvaluateConfig& config = p.config;
  config.trials = s.trials;
  config.seed = s.seed;
  config.max_steps = s.max_steps;
  config.threads = s.threads;
  config.horizons = s.horizons;
  config.bootstrap = s.bootstrap;
  if (s.conditions.empty()) {
    config.agents = observer_agents();
  } else {
    for (const std::string& n : s.conditions) {
      const std::optional<EvaluatedAgent> a = parse_evaluated_agent(n);
      if (!a)
        throw InvalidInput(name("conditions") + ": unknown condition '" + n + "' (expected " +
                           evaluated_agent_choices() + ")");
      // As ExperimentConfig::validate: an agent's traces scored twice say nothing more.
      for (const EvaluatedAgent& b : config.agents)
        if (b.name == a->name)
          throw InvalidInput(name("conditions") + ": expected each condition once, got '" + n +
                             "' twice");
      config.agents.push_back(*a);
    }
  }
  std::vector<ArenaFamily> families;
  for (const std::string& n : s.families) {
    const std::optional<ArenaFamily> f = parse_arena_family(n);
    if (!f)
      throw InvalidInput(name("families") + ": unknown arena family '" + n + "' (expected " +
                         arena_family_choices() + ")");
    if (std::find(families.begin(), families.end(), *f) != families.end())
      throw InvalidInput(name("families") + ": expected each family once, got '" + n + "' twice");
    families.push_back(*f);
  }
  if (families.empty()) throw InvalidInput(name("families") + ": expected at least one family");
  for (const BenchmarkArena& a : benchmark_arenas(s.seed, families, s.arenas)) {
    Scenario drawn;
    if (a.family == ArenaFamily::paper) {
      drawn = base;
    } else {
      try {
        drawn = generate_arena(a.family, a.seed, base);
      } catch (const ArenaCheckFailed& e) {
        if (settings_name.empty()) throw;  // a bug in the generator
        throw InvalidInput(settings_name + ": the " + std::string(arena_family_name(a.family)) +
                           " family cannot draw arena " + std::to_string(a.seed) +
                           " from the scenario these settings make (" + e.what() +
                           "); expected settings its layouts fit (docs/arenas.md)");
      }
    }
    p.models.push_back(std::make_unique<const ForagerModel>(drawn));
    config.arenas.push_back({a.family, a.seed, p.models.back().get()});
  }
  return p;
}

}  // namespace unstuck
