// The live page's WebAssembly module (`unstuck view --live`, docs/viewer.md): the simulation core
// and the scenario reader behind a small C API that the page's script calls. The core is the
// same C++ as the native build's (the portable code; no x86 lanes), so a trial here gives the
// bits of `unstuck run`. One model and one trial at a time, held by this module.
//
// The API (every function `extern "C"`, exported as _unstuck_live_*):
//   int unstuck_live_model(const char* toml, const char* settings)
//       A new model: the scenario TOML text (empty: the built-in paper scenario) with
//       `settings`, newline-separated KEY=VALUE lines as `--set` takes them, applied by the same
//       reader (so a setting meets the same checks). 1 on success; 0 on bad input, the model
//       kept as it was and unstuck_live_error() saying why. Ends the current trial.
//   int unstuck_live_start(const char* condition, const char* seed, int trial, int shared)
//       Trial `trial` of `condition` with experiment seed `seed` (decimal text: a 64-bit seed
//       does not fit a JavaScript number), as `unstuck run --seed --trial` starts it (shared:
//       --starts shared). 1 on success, 0 on bad input (unstuck_live_error()).
//   int unstuck_live_advance(double steps)
//       Steps the trial on by at most `steps` (ends early when all food is found or the state is
//       no longer finite), recording each step for unstuck_live_record(). Returns the steps
//       taken. As advance_trial steps it, so the state's bits do not depend on how a run is cut
//       into calls.
//   const double* unstuck_live_state()
//       The state after the last step, kLiveStateFields doubles (the order of kStateNames).
//   const double* unstuck_live_record()   (and int unstuck_live_record_count())
//       The steps of the last unstuck_live_advance, kLiveRecordFields doubles each.
//   const double* unstuck_live_patches()  (and int unstuck_live_patch_count())
//       The trial's patches now: x, y, size, radius, eaten (0/1) each.
//   const char* unstuck_live_scenario()
//       The model's scenario as JSON: what draws its arena, as the replay pages have it
//       (scenario_drawing_json, json_text.hpp), the constants the page edits, and its TOML
//       (`unstuck scenario --write`'s).
//   const char* unstuck_live_conditions()
//       The condition table as JSON: name, label, colour, whether its level is r.
//   const char* unstuck_live_error()
//       The last bad input's message, as the CLI prints it.
#include <emscripten/emscripten.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "json_text.hpp"
#include "scenario_toml.hpp"
#include "unstuck/conditions.hpp"
#include "unstuck/error.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/trial.hpp"

namespace {

using namespace unstuck;

// unstuck_live_state(): step, x, y, heading, σ, the cycle level (c, or r for a condition gated
// by the recurrence detector), the gate, taste, patches left, the fault step (−1: none), done
// (1 once the trial has found all food or gone non-finite), the recurrence level r and c both.
constexpr int kLiveStateFields = 13;
// unstuck_live_record(): step, x, y, heading, σ, level, gate, taste, patches left.
constexpr int kLiveRecordFields = 9;

struct Live {
  std::unique_ptr<Scenario> scenario;
  std::unique_ptr<ForagerModel> model;
  std::optional<Condition> condition;
  std::optional<ForagerState> state;
  std::unique_ptr<FailureClassifier> classifier;
  std::string error;
  std::string text;  // the last string returned
  double state_out[kLiveStateFields] = {};
  std::vector<double> record;
  std::vector<double> patches;
};

Live& live() {
  static Live l;
  return l;
}

bool recurrence_level(Condition c) {
  return c.def().gate_recurrence;
}

void fill_state(Live& l) {
  double* o = l.state_out;
  for (int i = 0; i < kLiveStateFields; ++i) o[i] = 0;
  if (!l.state) return;
  const ForagerState& s = *l.state;
  o[0] = static_cast<double>(s.step);
  o[1] = s.position.x;
  o[2] = s.position.y;
  o[3] = s.heading;
  o[4] = s.stasis.level();
  o[5] = recurrence_level(*l.condition) ? s.recurrence.level() : s.cycle.level();
  o[6] = s.gate;
  o[7] = s.taste;
  o[8] = static_cast<double>(s.patches_left);
  o[9] = static_cast<double>(s.fault_step);
  o[10] = (s.patches_left <= 0 || s.fault_step >= 0) ? 1 : 0;
  o[11] = s.recurrence.level();
  o[12] = s.cycle.level();
}

std::vector<std::string> lines(const char* text) {
  std::vector<std::string> out;
  std::string line;
  for (const char* p = text; p != nullptr && *p != '\0'; ++p) {
    if (*p == '\n') {
      if (!line.empty()) out.push_back(line);
      line.clear();
    } else if (*p != '\r') {
      line += *p;
    }
  }
  if (!line.empty()) out.push_back(line);
  return out;
}

}  // namespace

extern "C" {

EMSCRIPTEN_KEEPALIVE int unstuck_live_model(const char* toml, const char* settings) {
  Live& l = live();
  try {
    const std::string text = toml == nullptr ? "" : toml;
    const Scenario base = text.empty() ? paper_scenario() : scenario_from_toml(text, "scenario");
    auto scenario = std::make_unique<Scenario>(apply_settings(base, lines(settings)));
    auto model = std::make_unique<ForagerModel>(*scenario);
    l.scenario = std::move(scenario);
    l.model = std::move(model);
    l.state.reset();
    l.condition.reset();
    l.classifier.reset();
    l.record.clear();
    fill_state(l);
    l.error.clear();
    return 1;
  } catch (const std::exception& e) {
    l.error = e.what();
    return 0;
  }
}

EMSCRIPTEN_KEEPALIVE int unstuck_live_start(const char* condition, const char* seed, int trial,
                                            int shared) {
  Live& l = live();
  try {
    if (!l.model) throw InvalidInput("no model: call unstuck_live_model first");
    const auto c = parse_condition(condition == nullptr ? "" : condition);
    if (!c) throw InvalidInput(std::string("--condition: unknown condition '") + condition + "'");
    const std::string seed_text = seed == nullptr ? "" : seed;
    char* end = nullptr;
    errno = 0;
    const unsigned long long s = std::strtoull(seed_text.c_str(), &end, 10);
    if (seed_text.empty() || !std::isdigit(static_cast<unsigned char>(seed_text[0])) ||
        end == nullptr || *end != '\0' || errno == ERANGE)
      throw InvalidInput("--seed: expected a whole number from 0 to 2^64 - 1, got '" + seed_text +
                         "'");
    if (trial < 0 || trial > 1000000000)
      throw InvalidInput("--trial: expected a whole number from 0 to 1000000000");
    l.condition = *c;
    l.state =
        make_trial_state(*l.model, s, *c, trial, shared ? Starts::shared : Starts::independent);
    l.classifier = std::make_unique<FailureClassifier>(l.scenario->classify);
    l.record.clear();
    fill_state(l);
    l.error.clear();
    return 1;
  } catch (const std::exception& e) {
    l.error = e.what();
    return 0;
  }
}

EMSCRIPTEN_KEEPALIVE double unstuck_live_advance(double steps) {
  Live& l = live();
  l.record.clear();
  if (!l.state || !(steps >= 1)) return 0;
  ForagerState& s = *l.state;
  const long long from = s.step;
  const long long n = static_cast<long long>(std::min(steps, 1e12));
  const bool r = recurrence_level(*l.condition);
  l.record.reserve(static_cast<std::size_t>(std::min<long long>(n, 1 << 20)) * kLiveRecordFields);
  std::vector<double>& rec = l.record;
  advance_trial(
      *l.model, *l.condition, s, from + n, *l.classifier, [&rec, r](const ForagerState& x) {
        rec.insert(rec.end(), {static_cast<double>(x.step), x.position.x, x.position.y, x.heading,
                               x.stasis.level(), r ? x.recurrence.level() : x.cycle.level(), x.gate,
                               x.taste, static_cast<double>(x.patches_left)});
      });
  fill_state(l);
  return static_cast<double>(s.step - from);
}

EMSCRIPTEN_KEEPALIVE const double* unstuck_live_state() {
  return live().state_out;
}

EMSCRIPTEN_KEEPALIVE const double* unstuck_live_record() {
  return live().record.data();
}

EMSCRIPTEN_KEEPALIVE int unstuck_live_record_count() {
  return static_cast<int>(live().record.size() / kLiveRecordFields);
}

EMSCRIPTEN_KEEPALIVE int unstuck_live_patch_count() {
  Live& l = live();
  return l.state ? static_cast<int>(l.state->patches.size()) : 0;
}

EMSCRIPTEN_KEEPALIVE const double* unstuck_live_patches() {
  Live& l = live();
  l.patches.clear();
  if (l.state) {
    for (const PatchState& p : l.state->patches)
      l.patches.insert(l.patches.end(),
                       {p.center.x, p.center.y, p.size, p.radius, p.eaten ? 1.0 : 0.0});
  }
  return l.patches.data();
}

EMSCRIPTEN_KEEPALIVE const char* unstuck_live_scenario() {
  Live& l = live();
  if (!l.scenario) return "null";
  const Scenario& sc = *l.scenario;
  std::string o = "{" + scenario_drawing_json(sc);
  o += ",\"tau_sigma\":" + json_number(sc.detectors.gate.tau_sigma);
  o += ",\"injection_amplitude\":" + json_number(sc.conditions.injection_amplitude);
  o += ",\"strategy_time\":{\"progress-recovery\":" +
       json_number(sc.strategies.progress_recovery.time) +
       ",\"reward-timeout\":" + json_number(sc.strategies.reward_timeout.time) +
       ",\"levy\":" + json_number(sc.strategies.levy.time) + "}";
  o += ",\"toml\":" + json_string(scenario_to_toml(sc)) + "}";
  l.text = std::move(o);
  return l.text.c_str();
}

EMSCRIPTEN_KEEPALIVE const char* unstuck_live_conditions() {
  Live& l = live();
  std::string o = "[";
  bool first = true;
  for (Condition c : all_conditions()) {
    char colour[8];
    std::snprintf(colour, sizeof colour, "#%06x", c.def().colour & 0xFFFFFFu);
    o += (first ? "" : ",") + std::string("{\"name\":") + json_string(c.name()) +
         ",\"label\":" + json_string(c.def().label) + ",\"colour\":" + json_string(colour) +
         ",\"recurrence\":" + (recurrence_level(c) ? "true" : "false") +
         ",\"strategy\":" + json_string(strategy_name(c.def().strategy)) + "}";
    first = false;
  }
  l.text = o + "]";
  return l.text.c_str();
}

EMSCRIPTEN_KEEPALIVE const char* unstuck_live_error() {
  return live().error.c_str();
}

}  // extern "C"
