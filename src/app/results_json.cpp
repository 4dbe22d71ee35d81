#include "results_json.hpp"

#include <optional>

namespace unstuck {

std::uint64_t scenario_hash(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

namespace {

nlohmann::ordered_json number_or_null(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

char hex_digit(unsigned v) {
  return "0123456789abcdef"[v & 0xf];
}

}  // namespace

nlohmann::ordered_json paper_json(const std::optional<PaperRow>& paper) {
  if (!paper) return nullptr;
  return {{"found_all", paper->found_all},
          {"mean_steps", number_or_null(paper->mean)},
          {"sd_steps", number_or_null(paper->sd)}};
}

nlohmann::ordered_json conditions_to_json() {
  using json = nlohmann::ordered_json;
  json rows = json::array();
  for (const ConditionDef& d : condition_table()) {
    json row;
    row["name"] = std::string(d.name);
    row["label"] = std::string(d.label);
    std::string colour = "#";
    for (int shift = 20; shift >= 0; shift -= 4) colour += hex_digit(d.colour >> shift);
    row["colour"] = colour;
    row["dashed"] = d.dashed;
    json paper = paper_json(d.paper);
    if (d.paper) {
      paper["trials"] = d.paper->trials;
      paper["note"] = d.paper->note.empty() ? json(nullptr) : json(std::string(d.paper->note));
    }
    row["paper"] = paper;
    row["gate_fixed"] = d.gate_fixed;
    row["gate_stasis"] = d.gate_stasis;
    row["gate_cyclic"] = d.gate_cyclic;
    row["gate_recurrence"] = d.gate_recurrence;
    row["inject"] = d.inject;
    row["motor_noise"] = d.motor_noise;
    row["strategy"] = std::string(strategy_name(d.strategy));
    row["stream"] = d.stream;
    row["timeline"] = d.timeline;
    row["deterministic"] = d.deterministic();
    rows.push_back(row);
  }
  return {{"conditions", rows}};
}

nlohmann::ordered_json results_to_json(const ExperimentResult& result, const std::string& command,
                                       std::uint64_t scenario_hash) {
  using json = nlohmann::ordered_json;
  json doc;
  const ExperimentConfig& cfg = result.config;
  doc["seed"] = cfg.seed;
  doc["trials"] = cfg.trials;
  doc["max_steps"] = cfg.max_steps;
  doc["total_steps"] = result.total_steps;
  doc["wall_seconds"] = result.wall_seconds;
  // Of this process: a resumed run's journaled trials took no time here.
  doc["steps_per_second"] = result.wall_seconds > 0
                                ? static_cast<double>(result.simulated_steps) / result.wall_seconds
                                : 0.0;
  doc["threads"] = cfg.threads;
  doc["command"] = command;
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(scenario_hash));
  doc["scenario_hash"] = hash;
  doc["starts"] = std::string(starts_name(cfg.starts));
  doc["seed_derivation"] =
      cfg.starts == Starts::shared
          ? "trial seed = derive_seed(seed, condition stream, trial index); start pose from "
            "start_seed = derive_start_seed(seed, trial index), the same for every condition"
          : "trial seed = derive_seed(seed, condition stream, trial index); start pose from "
            "start_seed = the trial seed";
  json conditions = json::array();
  for (const ConditionResult& cr : result.conditions) {
    json c;
    c["name"] = std::string(cr.condition.name());
    c["trials"] = cr.runs.size();
    c["found_all"] = cr.found_all;
    c["mean_steps"] = cr.found_all > 0 ? json(cr.steps.mean) : json(nullptr);
    c["sd_steps"] = cr.found_all > 1 ? json(cr.steps.sd) : json(nullptr);
    json failures = json::object();
    for (Failure f : {Failure::stasis, Failure::cycle, Failure::other, Failure::numerical}) {
      int n = 0;
      for (const TrialResult& r : cr.runs) n += r.failure == f ? 1 : 0;
      failures[std::string(failure_name(f))] = n;
    }
    c["failures"] = failures;
    c["paper"] = paper_json(cr.condition.def().paper);
    json runs = json::array();
    for (std::size_t i = 0; i < cr.runs.size(); ++i) {
      const TrialResult& r = cr.runs[i];
      json run;
      run["trial"] = i;
      run["seed"] = r.seed;
      run["start_seed"] = start_seed(cfg.seed, cr.condition, static_cast<int>(i), cfg.starts);
      run["found_all"] = r.found_all;
      run["steps"] = r.steps;
      run["patches_eaten"] = r.patches_eaten;
      run["failure"] =
          r.failure == Failure::none ? json(nullptr) : json(std::string(failure_name(r.failure)));
      if (r.failure == Failure::numerical) run["fault_step"] = r.fault_step;
      runs.push_back(run);
    }
    c["runs"] = runs;
    conditions.push_back(c);
  }
  doc["conditions"] = conditions;
  json comparisons = json::array();
  for (const Comparison& cmp : result.comparisons) {
    json c;
    c["a"] = std::string(cmp.a.name());
    c["b"] = std::string(cmp.b.name());
    c["t"] = cmp.test ? json(cmp.test->t) : json(nullptr);
    c["df"] = cmp.test ? json(cmp.test->df) : json(nullptr);
    c["p"] = cmp.test ? json(cmp.test->p) : json(nullptr);
    c["significant"] = cmp.test ? json(cmp.test->p < 0.05) : json(nullptr);
    comparisons.push_back(c);
  }
  doc["comparisons"] = comparisons;
  return doc;
}

}  // namespace unstuck
