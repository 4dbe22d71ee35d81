#include "experiment_options.hpp"

#include <algorithm>

#include "unstuck/error.hpp"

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

EvaluateConfig evaluate_config(const EvaluationSettings& s, const std::string& prefix) {
  require(s.window >= 2, setting_name(prefix, "window"), "at least 2 steps",
          static_cast<double>(s.window));
  require(
      s.max_steps >= s.window, setting_name(prefix, "max_steps"),
      "at least " + setting_name(prefix, "window") + " (" + std::to_string(s.window) + " steps)",
      static_cast<double>(s.max_steps));
  require(s.threads >= 0, setting_name(prefix, "threads"), "0 (all cores) or more", s.threads);
  EvaluateConfig config;
  config.trials = s.trials;
  config.seed = s.seed;
  config.max_steps = s.max_steps;
  config.threads = s.threads;
  config.labels.window = s.window;
  if (s.conditions.empty()) {
    config.conditions = paper_conditions();
  } else {
    for (const std::string& name : s.conditions) {
      const Condition c = condition_or_throw(name, setting_name(prefix, "conditions"));
      // As ExperimentConfig::validate: a condition's traces scored twice say nothing more.
      if (std::find(config.conditions.begin(), config.conditions.end(), c) !=
          config.conditions.end())
        throw InvalidInput(setting_name(prefix, "conditions") +
                           ": expected each condition once, got '" + name + "' twice");
      config.conditions.push_back(c);
    }
  }
  return config;
}

}  // namespace unstuck
