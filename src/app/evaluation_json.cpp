#include "evaluation_json.hpp"

#include <cmath>
#include <vector>

namespace unstuck {

namespace {

using json = nlohmann::ordered_json;

// A rate or a latency: null where undefined (no episode, no productive step) or infinite (a
// latency quantile that falls on undetected episodes).
json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json estimate_json(const Estimate& e) {
  return {{"value", number(e.value)}, {"low", number(e.low)}, {"high", number(e.high)}};
}

json kind_json(const KindScore& k) {
  return {{"episodes", k.episodes},
          {"undetected", k.undetected},
          {"miss_rate", k.episodes > 0 ? json(static_cast<double>(k.undetected) /
                                              static_cast<double>(k.episodes))
                                       : json(nullptr)},
          {"median_latency_s", number(k.median_latency)}};
}

json score_json(const HorizonResult& h, const ThresholdScore& t) {
  json row;
  row["horizon_s"] = h.horizon;
  row["episodes"] = t.all.episodes;
  row["undetected"] = t.all.undetected;
  row["miss_rate"] = estimate_json(t.all.miss_rate);
  row["false_alarm_rate"] = estimate_json(t.all.false_alarm_rate);
  row["median_latency_s"] = estimate_json(t.all.median_latency);
  row["p90_latency_s"] = estimate_json(t.all.p90_latency);
  row["flagged_productive"] = t.all.flagged_productive;
  row["kinds"] = {{"stasis", kind_json(t.stasis)},
                  {"cycle", kind_json(t.cycle)},
                  {"other", kind_json(t.other)}};
  return row;
}

}  // namespace

nlohmann::ordered_json evaluation_to_json(const EvaluationResult& r, const std::string& command) {
  json doc;
  const EvaluateConfig& c = r.config;
  doc["command"] = command;
  doc["seed"] = c.seed;
  doc["trials"] = c.trials;
  doc["max_steps"] = c.max_steps;
  json agents = json::array();
  bool closed_loop = false;
  for (const EvaluatedAgent& a : c.agents) {
    agents.push_back({{"name", a.name}, {"observer", a.observer()}});
    closed_loop = closed_loop || !a.observer();
  }
  doc["agents"] = agents;
  json arenas = json::array();
  for (std::size_t i = 0; i < c.arenas.size(); ++i)
    arenas.push_back({{"family", std::string(arena_family_name(c.arenas[i].family))},
                      {"seed", c.arenas[i].seed},
                      {"trace_seed", evaluation_trace_seed(c.seed, c.arenas[i])}});
  doc["arenas"] = arenas;
  doc["traces"] = r.traces;
  doc["steps"] = r.steps;
  doc["meals"] = r.meals;
  doc["finished_traces"] = r.finished_traces;
  doc["numerical_traces"] = r.numerical_traces;
  const ClassifyParams& k = c.arenas.front().model->scenario().classify;
  doc["labelling"] = {
      {"rule", "outcome"},
      {"productive", "the agent eats within the horizon after the step"},
      {"hopeless", "it does not, and the trace shows the whole horizon"},
      {"censored", "it does not before the trace ends, within the horizon: neither, not scored"},
      {"episode", "a maximal run of hopeless steps; its onset is its first step"},
      {"traces", closed_loop ? "closed loop: some agents act on their own alarms, so their paths "
                               "are those the alarms changed"
                             : "open loop: no agent acts on an alarm"},
      {"horizons_s", c.horizons},
      {"kinds",
       {{"rule", "the failure classifier on the episode's last window_steps steps"},
        {"window_steps", k.window_steps},
        {"stuck_extent", k.stuck_extent},
        {"loop_extent", k.loop_extent},
        {"loop_turns", k.loop_turns},
        {"loop_returns", k.loop_returns},
        {"return_radius", k.return_radius},
        {"return_heading", k.return_heading}}},
      {"doc", "docs/detectors.md"}};
  doc["bootstrap"] = {{"resamples", c.bootstrap},
                      {"over", "traces"},
                      {"interval", "95 % percentile"},
                      {"seed", c.seed}};
  json horizons = json::array();
  for (const HorizonResult& h : r.horizons)
    horizons.push_back({{"horizon_s", h.horizon},
                        {"horizon_steps", h.horizon_steps},
                        {"steps",
                         {{"productive", h.productive_steps},
                          {"hopeless", h.hopeless_steps},
                          {"censored", h.censored_steps}}},
                        {"episodes",
                         {{"all", h.episodes},
                          {"stasis", h.stasis_episodes},
                          {"cycle", h.cycle_episodes},
                          {"other", h.other_episodes}}}});
  doc["horizons"] = horizons;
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
    json at_default = json::array(), sweep = json::array();
    for (std::size_t i = 0; i < def.thresholds.size(); ++i) {
      json row;
      row["threshold"] = def.thresholds[i];
      json per = json::array();
      for (const HorizonResult& h : r.horizons) per.push_back(score_json(h, h.scores[d][i]));
      row["horizons"] = per;
      if (def.thresholds[i] == def.default_threshold) at_default = per;
      sweep.push_back(row);
    }
    dj["at_default"] = at_default;
    dj["sweep"] = sweep;
    detectors.push_back(dj);
  }
  doc["detectors"] = detectors;
  return doc;
}

}  // namespace unstuck
