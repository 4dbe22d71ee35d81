#include "benchmark_setup.hpp"

#include <algorithm>
#include <optional>
#include <utility>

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

// CONDITION:KEY=VALUE (a ':' before the first '='): the condition's name, else nullopt.
std::optional<std::pair<std::string, std::string>> condition_setting(const std::string& text) {
  const std::size_t eq = text.find('=');
  const std::size_t colon = text.substr(0, eq).find(':');
  if (colon == std::string::npos) return std::nullopt;
  return std::make_pair(text.substr(0, colon), text.substr(colon + 1));
}

// A JSON value of a settings file as TOML text, as --set takes it.
std::string toml_value(const json& v, const std::string& where) {
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return v.dump();
  if (v.is_number_float()) return format_double(v.get<double>());
  if (v.is_string()) {
    std::string out = "\"";
    for (char c : v.get<std::string>()) {
      if (c == '"' || c == '\\') out += '\\';
      if (static_cast<unsigned char>(c) < 0x20)
        throw InvalidInput(where + ": expected a string without control characters");
      out += c;
    }
    return out + "\"";
  }
  throw InvalidInput(where + ": expected a number, true or false, or a string, got " +
                     std::string(v.type_name()));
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

std::vector<std::pair<std::string, std::string>> read_settings_file(const std::string& path,
                                                                   const std::string& flag) {
  const std::string where = flag + " " + path;
  json doc;
  try {
    doc = json::parse(read_input_file(path, "settings file", 1 << 22));
  } catch (const json::parse_error& e) {
    // nlohmann's message names the line and column.
    throw InvalidInput(where + ": malformed JSON (" + e.what() + ")");
  }
  if (!doc.is_object())
    throw InvalidInput(where + ": expected a JSON object with unstuck_settings and conditions");
  for (const auto& [key, value] : doc.items()) {
    if (key != "unstuck_settings" && key != "conditions" && key != "provenance")
      throw InvalidInput(where + ": unknown key '" + key +
                         "' (expected unstuck_settings, conditions, provenance)");
  }
  if (!doc.contains("unstuck_settings") || doc["unstuck_settings"] != 1)
    throw InvalidInput(where + ": unstuck_settings: expected 1 (the format of the files "
                               "`python -m unstuck.tune` writes)");
  if (!doc.contains("conditions") || !doc["conditions"].is_object())
    throw InvalidInput(where + ": conditions: expected an object: condition name -> "
                               "{scenario key: value}");
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [name, keys] : doc["conditions"].items()) {
    const std::string at = where + ": conditions." + name;
    if (!parse_condition(name))
      throw InvalidInput(at + ": unknown condition '" + name + "' (expected " +
                         condition_choices() + ")");
    if (!keys.is_object())
      throw InvalidInput(at + ": expected an object of scenario key: value, got " +
                         std::string(keys.type_name()));
    for (const auto& [key, value] : keys.items())
      out.emplace_back(name, key + "=" + toml_value(value, at + "." + key));
  }
  return out;
}

std::vector<BenchmarkRunArena> PreparedBenchmark::run_arenas() const {
  std::vector<BenchmarkRunArena> out;
  for (const PreparedArena& a : arenas) {
    BenchmarkRunArena r{a.arena, a.model.get(), "arenas/" + a.file, a.hash, {}};
    for (const auto& m : a.condition_models) r.condition_models.push_back(m.get());
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<std::pair<std::string, std::vector<std::string>>> named_condition_settings(
    const PreparedBenchmark& p) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (std::size_t c = 0; c < p.config.conditions.size(); ++c) {
    if (!p.condition_settings[c].empty())
      out.emplace_back(std::string(p.config.conditions[c].name()), p.condition_settings[c]);
  }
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
  const std::string set_flag = prefix.empty() ? "settings" : "--set";
  // The settings of the base scenario, and those of one condition (the file's first).
  std::vector<std::string> base_settings;
  std::vector<std::pair<std::string, std::string>> own;  // (condition, KEY=VALUE)
  std::vector<std::string> own_label;                   // the flag a message names
  if (!s.settings_file.empty()) {
    const std::string flag = prefix.empty() ? "settings_file" : "--settings";
    for (auto& entry : read_settings_file(s.settings_file, flag)) {
      own_label.push_back(flag + " " + s.settings_file +
                          ": conditions." + entry.first + ":");
      own.push_back(std::move(entry));
    }
  }
  for (const std::string& text : s.settings) {
    if (auto c = condition_setting(text)) {
      if (!parse_condition(c->first))
        throw InvalidInput(set_flag + " " + text + ": unknown condition '" + c->first +
                           "' (expected CONDITION:KEY=VALUE with CONDITION one of " +
                           condition_choices() + ")");
      if (std::none_of(b.config.conditions.begin(), b.config.conditions.end(),
                       [&](Condition k) { return k.name() == c->first; }))
        throw InvalidInput(set_flag + " " + text + ": the condition '" + c->first +
                           "' is not run (expected one of the benchmark's conditions)");
      own_label.push_back(set_flag + " " + c->first + ":");
      own.push_back(std::move(*c));
    } else {
      base_settings.push_back(text);
    }
  }
  const Scenario base = apply_settings(paper_scenario(), base_settings, set_flag);
  for (const BenchmarkArena& a : benchmark_arenas(s.seed, b.families, s.arenas))
    b.arenas.push_back(prepare_arena(a, base, base_settings));
  // Each condition's settings, checked on every arena's scenario (an arena's keys, such as a
  // patch's index, can differ between arenas).
  b.condition_settings.assign(b.config.conditions.size(), {});
  std::vector<std::vector<std::size_t>> entries(b.config.conditions.size());  // into `own`
  for (std::size_t i = 0; i < own.size(); ++i) {
    for (std::size_t c = 0; c < b.config.conditions.size(); ++c) {
      if (b.config.conditions[c].name() != own[i].first) continue;
      b.condition_settings[c].push_back(own[i].second);
      entries[c].push_back(i);
    }
  }
  for (PreparedArena& a : b.arenas) {
    a.condition_models.assign(b.config.conditions.size(), nullptr);
    for (std::size_t c = 0; c < b.config.conditions.size(); ++c) {
      if (b.condition_settings[c].empty()) continue;
      // Conditions with the same settings share a model (and so run as one experiment).
      for (std::size_t d = 0; d < c && !a.condition_models[c]; ++d) {
        if (b.condition_settings[d] == b.condition_settings[c])
          a.condition_models[c] = a.condition_models[d];
      }
      if (a.condition_models[c]) continue;
      // In order, each message naming where its setting came from.
      Scenario sc = a.model->scenario();
      for (std::size_t i : entries[c])
        sc = apply_settings(sc, std::vector<std::string>{own[i].second}, own_label[i]);
      a.condition_models[c] = std::make_shared<const ForagerModel>(sc);
    }
  }
  // Each condition on the model it runs on.
  for (const PreparedArena& a : b.arenas)
    for (std::size_t c = 0; c < b.config.conditions.size(); ++c)
      check_conditions(a.model_of(c), std::span<const Condition>(&b.config.conditions[c], 1));
  return b;
}

json benchmark_journal_header(const BenchmarkSettings& s, const PreparedBenchmark& prepared) {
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
          {"starts", s.starts},
          {"settings_file", s.settings_file},
          {"condition_settings", named_condition_settings(prepared)}};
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
    j.settings_file = h.contains("settings_file") ? h["settings_file"].get<std::string>() : "";
    return j;
  } catch (const json::exception& e) {
    throw InvalidInput(where + ": malformed benchmark journal header (" + e.what() + ")");
  }
}

std::vector<std::pair<std::string, std::vector<std::string>>> journal_condition_settings(
    const std::filesystem::path& path) {
  const std::string where = path.string();
  try {
    const json h = json::parse(read_input_file(where, "benchmark journal header", 1 << 20));
    if (!h.is_object() || !h.contains("condition_settings")) return {};
    return h["condition_settings"]
        .get<std::vector<std::pair<std::string, std::vector<std::string>>>>();
  } catch (const json::exception& e) {
    throw InvalidInput(where + ": malformed benchmark journal header (" + e.what() + ")");
  }
}

}  // namespace unstuck
