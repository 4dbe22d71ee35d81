#include "evaluation_json.hpp"

#include <cmath>
#include <vector>

namespace unstuck {

namespace {

nlohmann::ordered_json latency_json(const std::vector<double>& latencies) {
  using json = nlohmann::ordered_json;
  const auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  long long undetected = 0;
  for (const double l : latencies) undetected += std::isinf(l);
  json j;
  j["episodes"] = latencies.size();
  j["undetected"] = undetected;
  j["miss_rate"] =
      latencies.empty()
          ? json(nullptr)
          : json(static_cast<double>(undetected) / static_cast<double>(latencies.size()));
  j["median_latency_s"] =
      latencies.empty() ? json(nullptr) : number(latency_quantile(latencies, 0.5));
  j["p90_latency_s"] = latencies.empty() ? json(nullptr) : number(latency_quantile(latencies, 0.9));
  return j;
}

}  // namespace

nlohmann::ordered_json evaluation_to_json(const EvaluationResult& r, const std::string& command) {
  using json = nlohmann::ordered_json;
  json doc;
  doc["command"] = command;
  doc["seed"] = r.config.seed;
  doc["trials"] = r.config.trials;
  doc["max_steps"] = r.config.max_steps;
  json conditions = json::array();
  for (const Condition c : r.config.conditions) conditions.push_back(std::string(c.name()));
  doc["conditions"] = conditions;
  doc["traces"] = r.traces;
  doc["numerical_traces"] = r.numerical_traces;
  doc["labels"] = {{"window_steps", r.config.labels.window},
                   {"stuck_extent", r.config.labels.stuck_extent},
                   {"loop_extent", r.config.labels.loop_extent},
                   {"loop_turns", r.config.labels.loop_turns},
                   {"rule", "docs/detectors.md"}};
  doc["steps"] = {
      {"productive", r.productive_steps}, {"stuck", r.stuck_steps}, {"looping", r.looping_steps}};
  doc["episodes"] = {{"stuck", r.stuck_episodes}, {"looping", r.looping_episodes}};
  json detectors = json::array();
  for (std::size_t d = 0; d < r.detectors.size(); ++d) {
    const DetectorDef& def = r.detectors[d];
    json dj;
    dj["name"] = def.name;
    dj["score"] = def.score;
    dj["source"] = def.source;
    dj["unit"] = def.seconds ? "s" : "level";
    dj["default_threshold"] = def.default_threshold;
    dj["default_note"] = def.default_note;
    json sweep = json::array();
    for (const ThresholdResult& t : r.results[d]) {
      std::vector<double> all = t.stuck_latency;
      all.insert(all.end(), t.looping_latency.begin(), t.looping_latency.end());
      json row;
      row["threshold"] = t.threshold;
      row["false_alarm_rate"] = r.productive_steps > 0
                                    ? json(static_cast<double>(t.flagged_productive) /
                                           static_cast<double>(r.productive_steps))
                                    : json(nullptr);
      row.update(latency_json(all));
      row["stuck"] = latency_json(t.stuck_latency);
      row["looping"] = latency_json(t.looping_latency);
      if (t.threshold == def.default_threshold) dj["at_default"] = row;
      sweep.push_back(row);
    }
    dj["sweep"] = sweep;
    detectors.push_back(dj);
  }
  doc["detectors"] = detectors;
  return doc;
}

}  // namespace unstuck
