#include "benchmark_json.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <optional>
#include <string_view>

namespace unstuck {

namespace {

using json = nlohmann::ordered_json;

json number_or_null(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

// progress-recovery's rungs of `trials` trials: counts and per-trial means.
json rungs_json(const std::array<long long, 4>& rungs, long long failures, long long gave_up,
                int trials) {
  const double n = trials > 0 ? static_cast<double>(trials) : 1.0;
  json j;
  const char* names[] = {"clear", "spin", "wait", "back_up"};
  for (std::size_t i = 0; i < 4; ++i) j[names[i]] = rungs[i];
  j["failed"] = failures;
  j["gave_up"] = gave_up;
  j["per_trial"] = {{"clear", rungs[0] / n}, {"spin", rungs[1] / n},   {"wait", rungs[2] / n},
                    {"back_up", rungs[3] / n}, {"failed", failures / n}, {"gave_up", gave_up / n}};
  return j;
}

// A word of a shell command: bare where it needs no quoting, else in single quotes.
std::string shell_word(const std::string& w) {
  const bool bare = !w.empty() && std::all_of(w.begin(), w.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string_view("_.+-=:/,[]@%").find(c) != std::string_view::npos;
  });
  if (bare) return w;
  std::string out = "'";
  for (char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

const std::vector<std::string>& settings_of(const BenchmarkOutcome& b, std::size_t condition) {
  static const std::vector<std::string> none;
  return condition < b.condition_settings.size() ? b.condition_settings[condition] : none;
}

json condition_summary_json(const BenchmarkConditionSummary& s) {
  return {{"condition", std::string(s.condition.name())},
          {"arenas", s.arenas},
          {"found_all_rate", s.found_all_rate},
          {"interval", {s.interval.low, s.interval.high}},
          {"mean_rank", s.mean_rank}};
}

}  // namespace

std::string benchmark_arena_file(const BenchmarkArena& arena) {
  const std::string family(arena_family_name(arena.family));
  return arena.family == ArenaFamily::paper ? family + ".toml"
                                            : family + "-" + std::to_string(arena.seed) + ".toml";
}

std::string benchmark_row_command(const BenchmarkOutcome& b, std::size_t condition,
                                  const std::string& scenario_path) {
  std::string sets;
  for (const std::string& s : settings_of(b, condition)) sets += " --set " + shell_word(s);
  return "unstuck reproduce --scenario " + scenario_path + " --seed " + std::to_string(b.seed) +
         " --trials " + std::to_string(b.trials) + " --max-steps " + std::to_string(b.max_steps) +
         " --conditions " + std::string(b.conditions.at(condition).name()) + sets +
         (b.starts == Starts::shared ? " --starts shared" : "");
}

std::string hex_hash(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

json benchmark_to_json(const BenchmarkOutcome& b, const std::string& command) {
  json doc;
  doc["unstuck_benchmark"] = 1;
  doc["command"] = command;
  doc["seed"] = b.seed;
  json families = json::array();
  for (ArenaFamily f : b.families) families.push_back(std::string(arena_family_name(f)));
  doc["families"] = families;
  doc["arenas_per_family"] = b.arenas_per_family;
  doc["trials"] = b.trials;
  doc["max_steps"] = b.max_steps;
  json conditions = json::array();
  for (Condition c : b.conditions) conditions.push_back(std::string(c.name()));
  doc["conditions"] = conditions;
  doc["starts"] = std::string(starts_name(b.starts));
  // Each condition's own settings (a tuned-settings file's, --set CONDITION:KEY=VALUE).
  json own = json::object();
  for (std::size_t c = 0; c < b.conditions.size(); ++c) {
    if (!settings_of(b, c).empty()) own[std::string(b.conditions[c].name())] = settings_of(b, c);
  }
  doc["condition_settings"] = own;
  doc["total_steps"] = b.total_steps;
  doc["wall_seconds"] = b.wall_seconds;
  json arenas = json::array();
  for (std::size_t a = 0; a < b.arenas.size(); ++a) {
    arenas.push_back({{"family", std::string(arena_family_name(b.arenas[a].family))},
                      {"arena_seed", b.arenas[a].seed},
                      {"scenario", b.arena_files[a]},
                      {"scenario_hash", hex_hash(b.scenario_hashes[a])}});
  }
  doc["arenas"] = arenas;
  json rows = json::array();
  for (std::size_t a = 0; a < b.rows.size(); ++a) {
    for (std::size_t c = 0; c < b.rows[a].size(); ++c) {
      const BenchmarkRow& r = b.rows[a][c];
      rows.push_back({{"family", std::string(arena_family_name(r.arena.family))},
                      {"arena_seed", r.arena.seed},
                      {"condition", std::string(r.condition.name())},
                      {"trials", r.trials},
                      {"found_all", r.found_all},
                      {"mean_steps", number_or_null(r.mean_steps)},
                      {"median_steps", number_or_null(r.median_steps)},
                      {"patches_eaten_mean", r.patches_eaten_mean},
                      {"numerical", r.numerical},
                      {"rungs", r.has_rungs ? rungs_json(r.rungs, r.rung_failures, r.gave_up,
                                                         r.trials)
                                            : json(nullptr)},
                      {"settings", settings_of(b, c)},
                      {"command", benchmark_row_command(b, c, b.arena_files[a])}});
    }
  }
  doc["rows"] = rows;
  // progress-recovery's rungs per condition over every arena.
  json recoveries = json::array();
  for (std::size_t c = 0; c < b.conditions.size(); ++c) {
    std::array<long long, 4> rungs{};
    long long failures = 0, gave_up = 0;
    int trials = 0;
    bool any = false;
    for (const auto& arena_rows : b.rows) {
      const BenchmarkRow& r = arena_rows[c];
      if (!r.has_rungs) continue;
      any = true;
      for (std::size_t i = 0; i < 4; ++i) rungs[i] += r.rungs[i];
      failures += r.rung_failures;
      gave_up += r.gave_up;
      trials += r.trials;
    }
    if (!any) continue;
    json j = rungs_json(rungs, failures, gave_up, trials);
    j["condition"] = std::string(b.conditions[c].name());
    j["trials"] = trials;
    recoveries.push_back(j);
  }
  doc["recoveries"] = recoveries;
  json summary = json::array();
  for (const BenchmarkConditionSummary& s : b.summary.overall)
    summary.push_back(condition_summary_json(s));
  doc["summary"] = summary;
  json by_family = json::array();
  for (const BenchmarkFamilySummary& f : b.summary.families) {
    json cs = json::array();
    for (const BenchmarkConditionSummary& s : f.conditions) cs.push_back(condition_summary_json(s));
    by_family.push_back({{"family", std::string(arena_family_name(f.family))}, {"summary", cs}});
  }
  doc["family_summary"] = by_family;
  doc["bootstrap"] = {{"resamples", b.summary.bootstrap_resamples},
                      {"seed", b.summary.bootstrap_seed},
                      {"level", 0.95},
                      {"resampled", "arenas, with replacement, within each family"},
                      {"speed_seed", b.summary.speed_bootstrap_seed}};
  json tests;
  if (b.summary.friedman) {
    const FriedmanResult& f = *b.summary.friedman;
    tests["friedman"] = {{"blocks", f.blocks},
                         {"treatments", f.treatments},
                         {"statistic", f.statistic},
                         {"df", f.df},
                         {"p", f.p}};
  } else {
    tests["friedman"] = nullptr;
  }
  json pairs = json::array();
  for (const BenchmarkPairTest& t : b.summary.pairs) {
    pairs.push_back({{"a", std::string(t.a.name())},
                     {"b", std::string(t.b.name())},
                     {"n", t.test.n},
                     {"w_plus", t.test.w_plus},
                     {"w_minus", t.test.w_minus},
                     {"exact", t.test.exact},
                     {"z", t.test.z},
                     {"p", t.test.p},
                     {"p_holm", t.p_holm}});
  }
  tests["wilcoxon"] = pairs;
  json speed = json::array();
  for (const BenchmarkSpeedPair& t : b.summary.speed) {
    const LogRankResult& l = t.log_rank;
    speed.push_back(
        {{"a", std::string(t.a.name())},
         {"b", std::string(t.b.name())},
         {"arenas", t.arenas},
         {"median_ratio", number_or_null(t.ratio)},
         {"interval", t.interval ? json{t.interval->low, t.interval->high} : json(nullptr)},
         {"log_rank", {{"strata", l.strata},
                       {"observed_a", l.observed_a},
                       {"expected_a", l.expected_a},
                       {"variance", l.variance},
                       {"z", l.z},
                       {"statistic", l.statistic},
                       {"p", l.p},
                       {"p_holm", t.p_holm}}}});
  }
  tests["speed"] = speed;
  doc["tests"] = tests;
  return doc;
}

}  // namespace unstuck
