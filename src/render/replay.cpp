#include "replay.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "arena_figure.hpp"
#include "json_text.hpp"
#include "number_text.hpp"
#include "path_record.hpp"
#include "replay_player.hpp"
#include "report.hpp"
#include "unstuck/trial.hpp"

namespace unstuck::render {

std::string_view mark_kind_name(ReplayMark::Kind k) {
  switch (k) {
    case ReplayMark::Kind::meal:
      return "meal";
    case ReplayMark::Kind::gate_open:
      return "gate-open";
    case ReplayMark::Kind::gate_shut:
      return "gate-shut";
    case ReplayMark::Kind::rung:
      return "rung";
    case ReplayMark::Kind::verdict:
      return "verdict";
  }
  return "meal";
}

ReplayRecorder::ReplayRecorder(const ForagerModel& model, Condition condition,
                               const ForagerState& start)
    : wiring_(model.wiring()), condition_(condition) {
  trial_.condition = std::string(condition.name());
  trial_.colour = condition.def().colour;
  trial_.recurrence = condition.def().gate_recurrence;
  for (const PatchState& p : start.patches) {
    last_size_.push_back(p.size);
    full_size_.push_back(p.size);
    last_eaten_.push_back(p.eaten);
  }
  add(start);
}

void ReplayRecorder::add(const ForagerState& s) {
  ReplaySample r;
  r.step = s.step;
  r.x = s.position.x;
  r.y = s.position.y;
  r.heading = s.heading;
  r.stasis = static_cast<float>(s.stasis.level());
  r.level = static_cast<float>(trial_.recurrence ? s.recurrence.level() : s.cycle.level());
  r.gate = static_cast<float>(s.gate);
  r.taste = static_cast<float>(s.taste);
  r.patches_left = static_cast<std::int32_t>(s.patches_left);
  switch (condition_.def().strategy) {
    case Strategy::progress_recovery:
      r.action = static_cast<std::int8_t>(s.strategy.action);
      break;
    case Strategy::reward_timeout:
      r.action = s.strategy.open_left > 0 ? 1 : 0;
      break;
    case Strategy::levy:
      r.action = s.strategy.next_turn >= 0 ? 1 : 0;
      break;
    default:
      break;
  }
  trial_.samples.push_back(r);
}

void ReplayRecorder::operator()(const ForagerState& s) {
  add(s);
  for (std::size_t p = 0; p < s.patches.size() && p < last_size_.size(); ++p) {
    // Every bite; food growing back (food.regrow_rate) in steps of a hundredth of the patch's
    // first size, when it is back and when it is full, so that a long trial stays small.
    const PatchState& q = s.patches[p];
    const double grown = q.size - last_size_[p];
    if (grown < 0 || q.eaten != last_eaten_[p] ||
        (grown > 0 && (grown >= 0.01 * full_size_[p] || q.size == full_size_[p]))) {
      trial_.bites.push_back({s.step, static_cast<int>(p), q.size, q.radius});
      last_size_[p] = q.size;
      last_eaten_[p] = q.eaten;
    }
  }
}

namespace {

std::string_view rung_label(Strategy strategy, int action) {
  switch (strategy) {
    case Strategy::progress_recovery:
      return action == 1   ? "clear"
             : action == 2 ? "spin"
             : action == 3 ? "wait"
             : action == 4 ? "back up"
                           : "recovery";
    case Strategy::reward_timeout:
      return "reward timeout: gate open";
    case Strategy::levy:
      return "Lévy walk starts";
    default:
      return "strategy";
  }
}

}  // namespace

void find_marks(ReplayTrial& trial, double w_max) {
  const auto& s = trial.samples;
  Strategy strategy = Strategy::gated_injection;
  if (auto c = parse_condition(trial.condition)) strategy = c->def().strategy;
  std::vector<ReplayMark> found;
  for (std::size_t k = 1; k < s.size(); ++k) {
    const ReplaySample& a = s[k - 1];
    const ReplaySample& b = s[k];
    if (b.patches_left < a.patches_left) {
      const int left = b.patches_left;
      found.push_back(
          {ReplayMark::Kind::meal, b.step, "patch eaten up (" + std::to_string(left) + " left)"});
    }
    const bool open_a = driver_of(a.gate, w_max) != Driver::chemotaxis;
    const bool open_b = driver_of(b.gate, w_max) != Driver::chemotaxis;
    if (open_b && !open_a) found.push_back({ReplayMark::Kind::gate_open, b.step, "gate opens"});
    if (open_a && !open_b) found.push_back({ReplayMark::Kind::gate_shut, b.step, "gate shuts"});
    if (b.action != 0 && b.action != a.action)
      found.push_back(
          {ReplayMark::Kind::rung, b.step, std::string(rung_label(strategy, b.action))});
  }
  found.insert(found.end(), trial.marks.begin(), trial.marks.end());
  std::stable_sort(found.begin(), found.end(),
                   [](const ReplayMark& x, const ReplayMark& y) { return x.step < y.step; });
  trial.marks = std::move(found);
}

std::string shell_word(const std::string& word) {
  bool plain = !word.empty();
  for (char c : word) {
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) ||
                      std::string_view("_-+.,/:=@%").find(c) != std::string_view::npos);
  }
  if (plain) return word;
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {

std::string trial_flags(Condition condition, std::uint64_t seed, int trial, Starts starts,
                        long long max_steps) {
  std::string out = " --condition " + shell_word(std::string(condition.name())) + " --seed " +
                    std::to_string(seed) + " --trial " + std::to_string(trial);
  if (starts == Starts::shared) out += " --starts shared";
  return out + " --max-steps " + std::to_string(max_steps);
}

}  // namespace

std::string view_command(Condition condition, std::uint64_t seed, int trial, Starts starts,
                         long long max_steps, const std::string& flags, const std::string& out) {
  return "unstuck view" + trial_flags(condition, seed, trial, starts, max_steps) + flags +
         " --out " + shell_word(out);
}

ReplayTrial record_replay(const ForagerModel& model, Condition condition, std::uint64_t seed,
                          int trial, Starts starts, long long max_steps,
                          const std::string& run_flags, StepObserver also) {
  const Scenario& sc = model.scenario();
  ForagerState state = make_trial_state(model, seed, condition, trial, starts);
  const int patches = state.patches_left;
  ReplayRecorder recorder(model, condition, state);
  FailureClassifier classifier(sc.classify);
  advance_trial(model, condition, state, max_steps, classifier, [&](const ForagerState& s) {
    recorder(s);
    if (also.call != nullptr) also.call(also.context, s);
  });
  const TrialResult result = trial_result(state, patches, classifier);
  ReplayTrial t = recorder.take();
  t.title = std::string(condition.name()) + " \u00B7 seed " + std::to_string(seed) +
            " \u00B7 trial " + std::to_string(trial);
  if (result.found_all) {
    t.outcome = "Found all food in " + with_commas(result.steps) + " steps (" +
                with_commas(static_cast<long long>(static_cast<double>(result.steps) * sc.dt)) +
                " s).";
    t.marks.push_back({ReplayMark::Kind::verdict, result.steps, "all food found"});
  } else {
    const std::string failure(failure_name(result.failure));
    t.outcome = "Did not find all food in " + with_commas(result.steps) +
                " steps: " + std::to_string(result.patches_eaten) + " of " +
                std::to_string(patches) +
                " patches eaten; the failure classifier's verdict on the last " +
                with_commas(std::min<long long>(sc.classify.window_steps, result.steps)) +
                " steps (shaded): " + failure + ".";
    t.marks.push_back({ReplayMark::Kind::verdict, result.steps, "failure: " + failure});
    if (result.failure != Failure::numerical)
      t.window_from = std::max(0LL, max_steps - sc.classify.window_steps);
  }
  find_marks(t, sc.detectors.gate.w_max);
  t.run_command =
      "unstuck run" + trial_flags(condition, seed, trial, starts, max_steps) + run_flags;
  return t;
}

Thinning thin_samples(const ReplayTrial& trial, std::size_t budget, long long window) {
  const auto& s = trial.samples;
  const std::size_t n = s.size();
  Thinning t;
  if (n == 0) return t;
  const long long first = s.front().step;
  for (long long w = std::max(0LL, window);; w = w / 2) {
    // Forced: the first and last samples, meals, and every step within w of a mark.
    std::vector<char> forced(n, 0);
    forced.front() = forced.back() = 1;
    for (std::size_t k = 0; k < n; ++k)
      if (s[k].taste > 0) forced[k] = 1;
    for (const ReplayMark& m : trial.marks) {
      const long long c = m.step - first;
      const long long lo = std::max(0LL, c - w - 1);  // and the sample before, to draw from
      const long long hi = std::min(static_cast<long long>(n) - 1, c + w);
      for (long long k = lo; k <= hi; ++k) forced[static_cast<std::size_t>(k)] = 1;
    }
    std::size_t n_forced = 0;
    for (char f : forced) n_forced += f != 0;
    long long stride = 1;
    auto count = [&](long long st) {
      std::size_t c = n_forced;
      for (std::size_t k = 0; k < n; ++k)
        if (!forced[k] && s[k].step % st == 0) ++c;
      return c;
    };
    while (count(stride) > budget && stride < (1LL << 40)) stride *= 2;
    if (count(stride) <= budget || w == 0) {
      t.window = w;
      t.stride = stride;
      for (std::size_t k = 0; k < n; ++k)
        if (forced[k] || s[k].step % stride == 0) t.kept.push_back(k);
      return t;
    }
  }
}

namespace {

template <class T>
void append_le(std::string& bytes, T v) {
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(T));
  bytes.append(reinterpret_cast<const char*>(raw), sizeof(T));
}

// One column of the kept samples as base64 of little-endian values.
template <class T, class Get>
std::string column(const ReplayTrial& t, const Thinning& th, Get get) {
  std::string bytes;
  bytes.reserve(th.kept.size() * sizeof(T));
  for (std::size_t k : th.kept) append_le<T>(bytes, static_cast<T>(get(t.samples[k])));
  return json_string(base64(bytes));
}

std::string hex_colour(std::uint32_t c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%06x", c & 0xFFFFFFu);
  return buf;
}

std::string rgb_css(Rgb c) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "rgb(%d,%d,%d)", static_cast<int>(std::lround(c.r * 255)),
                static_cast<int>(std::lround(c.g * 255)), static_cast<int>(std::lround(c.b * 255)));
  return buf;
}

std::string scenario_json(const Scenario& sc) {
  std::string o = "{" + scenario_drawing_json(sc);
  o += ",\"colours\":{\"chemotaxis\":" + json_string(rgb_css(kChemotaxisColour)) +
       ",\"weak\":" + json_string(rgb_css(kWeakInjectionColour)) +
       ",\"strong\":" + json_string(rgb_css(kStrongInjectionColour)) +
       ",\"patch\":" + json_string(rgb_css(kPatchColour)) +
       ",\"barrier\":" + json_string(rgb_css(kBarrierColour)) +
       ",\"end\":" + json_string(rgb_css(kEndColour)) + "}";
  o += ",\"weak_from\":" + json_number(kWeakInjectionFrom) +
       ",\"strong_from\":" + json_number(kStrongInjectionFrom);
  return o + "}";
}

std::string trial_json(const ReplayTrial& t, const Thinning& th) {
  std::string o = "{";
  o += "\"title\":" + json_string(t.title);
  o += ",\"condition\":" + json_string(t.condition);
  o += ",\"colour\":" + json_string(hex_colour(t.colour));
  o += ",\"level_name\":" + json_string(t.recurrence ? "r" : "c");
  o += ",\"outcome\":" + json_string(t.outcome);
  o += ",\"run_command\":" + json_string(t.run_command);
  o += ",\"window_from\":" + std::to_string(t.window_from);
  o += ",\"recorded\":" + std::to_string(t.samples.size());
  o += ",\"kept\":" + std::to_string(th.kept.size());
  o += ",\"thin_window\":" + std::to_string(th.window);
  o += ",\"thin_stride\":" + std::to_string(th.stride);
  o += ",\"first_step\":" + std::to_string(t.samples.empty() ? 0 : t.samples.front().step);
  o += ",\"last_step\":" + std::to_string(t.samples.empty() ? 0 : t.samples.back().step);
  // Steps as differences from the previous kept sample (the first from first_step: 0).
  {
    std::string bytes;
    long long prev = t.samples.empty() ? 0 : t.samples.front().step;
    for (std::size_t k : th.kept) {
      const long long d = t.samples[k].step - prev;
      append_le<std::uint32_t>(bytes,
                               static_cast<std::uint32_t>(std::min<long long>(d, 0xFFFFFFFFLL)));
      prev = t.samples[k].step;
    }
    o += ",\"dstep\":" + json_string(base64(bytes));
  }
  o += ",\"x\":" + column<double>(t, th, [](const ReplaySample& s) { return s.x; });
  o += ",\"y\":" + column<double>(t, th, [](const ReplaySample& s) { return s.y; });
  o += ",\"heading\":" + column<double>(t, th, [](const ReplaySample& s) { return s.heading; });
  o += ",\"stasis\":" + column<float>(t, th, [](const ReplaySample& s) { return s.stasis; });
  o += ",\"level\":" + column<float>(t, th, [](const ReplaySample& s) { return s.level; });
  o += ",\"gate\":" + column<float>(t, th, [](const ReplaySample& s) { return s.gate; });
  o += ",\"taste\":" +
       column<std::uint8_t>(t, th, [](const ReplaySample& s) { return s.taste > 0 ? 1 : 0; });
  o += ",\"left\":" + column<std::uint16_t>(t, th, [](const ReplaySample& s) {
         return std::clamp(s.patches_left, 0, 65535);
       });
  o += ",\"action\":" + column<std::uint8_t>(t, th, [](const ReplaySample& s) {
         return static_cast<std::uint8_t>(std::max<int>(0, s.action));
       });
  o += ",\"bites\":[";
  for (std::size_t i = 0; i < t.bites.size(); ++i) {
    const ReplayBite& b = t.bites[i];
    o += (i ? "," : "") + std::string("[") + std::to_string(b.step) + "," +
         std::to_string(b.patch) + "," + json_number(b.size) + "," + json_number(b.radius) + "]";
  }
  o += "],\"marks\":[";
  for (std::size_t i = 0; i < t.marks.size(); ++i) {
    const ReplayMark& m = t.marks[i];
    o += (i ? "," : "") + std::string("[") + std::to_string(m.step) + "," +
         json_string(mark_kind_name(m.kind)) + "," + json_string(m.label) + "]";
  }
  return o + "]}";
}

}  // namespace

std::string replay_html(const ReplayPage& page) {
  const Scenario& sc = *page.scenario;
  const std::size_t per_trial =
      std::max<std::size_t>(1000, page.budget / std::max<std::size_t>(1, page.trials.size()));
  std::string data = "{\"title\":" + json_string(page.title) +
                     ",\"command\":" + json_string(page.command) +
                     ",\"scenario_label\":" + json_string(page.scenario_label) +
                     ",\"scenario\":" + scenario_json(sc) + ",\"trials\":[";
  for (std::size_t i = 0; i < page.trials.size(); ++i) {
    const Thinning th = thin_samples(page.trials[i], per_trial);
    data += (i ? "," : "") + trial_json(page.trials[i], th);
  }
  data += "]}";
  std::string html;
  html.reserve(data.size() + 64 * 1024);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>" + html_escape(page.title) + "</title>\n<style>\n";
  html += replay_player_style();
  html += "</style>\n</head>\n<body>\n";
  html += "<h1>" + html_escape(page.title) + "</h1>\n";
  html += "<div id=\"viewer\" data-step=\"\"></div>\n";
  html +=
      "<noscript><p>This replay needs JavaScript (it runs inline; nothing is fetched).</p>"
      "</noscript>\n";
  html += "<script id=\"replay-data\" type=\"application/json\">" + data + "</script>\n";
  html += "<script>\n";
  html += replay_player_script();
  html += "</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace unstuck::render
