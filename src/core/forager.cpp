#include "unstuck/forager.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <sstream>

#include "lanes/types.hpp"
#include "unstuck/error.hpp"
#include "unstuck/limits.hpp"

namespace unstuck {

namespace {

void require_positive(double value, const std::string& key, const std::string& unit) {
  require(std::isfinite(value) && value > 0.0, key,
          "a finite value > 0" + (unit.empty() ? "" : " " + unit), value);
}
// A whole number as its digits: 1e6 is written 1000000.
std::string digits(double value) {
  char buffer[400];
  const int n = std::snprintf(buffer, sizeof buffer, "%.0f", value);
  return std::string(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
}
void require_nonnegative(double value, const std::string& key) {
  require(std::isfinite(value) && value >= 0.0, key, "a finite value >= 0", value);
}

// Euler integration of T dv/dt = ... is stable only for dt <= T: refuse a step longer than the
// fastest neuron's time constant, naming dt and that neuron.
void check_dt(const Scenario& s) {
  require_positive(s.dt, "dt", "s");
  const NeuronDef* fastest = nullptr;
  for (const NeuronDef& n : s.network.neurons) {
    if (std::isfinite(n.time_constant) && n.time_constant > 0 &&
        (fastest == nullptr || n.time_constant < fastest->time_constant))
      fastest = &n;
  }
  if (fastest == nullptr) return;  // Ctrnn reports the missing or invalid time constants
  std::ostringstream bound;
  bound << "a step <= the fastest neuron time constant (" << fastest->name << ": "
        << fastest->time_constant << " s), for a stable Euler integration";
  require(s.dt <= fastest->time_constant, "dt", bound.str(), s.dt);
}

// The escape strategies' constants (docs/strategies.md), each error naming its key.
void check_strategies(const Scenario& s) {
  const StrategyParams& st = s.strategies;
  const auto at_least_dt = [&s](double v, const std::string& key) {
    require(std::isfinite(v) && v >= s.dt, key, "a finite time >= dt [s]", v);
  };
  const std::string pr = "strategies.progress-recovery.";
  require_positive(st.progress_recovery.radius, pr + "radius", "u");
  at_least_dt(st.progress_recovery.time, pr + "time");
  require_positive(st.progress_recovery.spin_angle, pr + "spin_angle", "rad");
  require_positive(st.progress_recovery.spin_rate, pr + "spin_rate", "rad/s");
  at_least_dt(st.progress_recovery.wait_time, pr + "wait_time");
  require_positive(st.progress_recovery.backup_length, pr + "backup_length", "u");
  require_positive(st.progress_recovery.backup_speed, pr + "backup_speed", "u/s");
  require(st.progress_recovery.retries >= 0, pr + "retries", "a whole number >= 0",
          static_cast<double>(st.progress_recovery.retries));
  const std::string rt = "strategies.reward-timeout.";
  at_least_dt(st.reward_timeout.time, rt + "time");
  at_least_dt(st.reward_timeout.duration, rt + "duration");
  require_nonnegative(st.reward_timeout.weight, rt + "weight");
  const std::string rt2 = "strategies.progress-random-turn.";
  require_positive(st.progress_random_turn.radius, rt2 + "radius", "u");
  at_least_dt(st.progress_random_turn.time, rt2 + "time");
  require_positive(st.progress_random_turn.turn_rate, rt2 + "turn_rate", "rad/s");
  at_least_dt(st.progress_random_turn.drive_time, rt2 + "drive_time");
  require_positive(st.progress_random_turn.speed, rt2 + "speed", "u/s");
  const std::string lv = "strategies.levy.";
  at_least_dt(st.levy.time, lv + "time");
  require(std::isfinite(st.levy.mu) && st.levy.mu > 1.0 && st.levy.mu <= 3.0, lv + "mu",
          "an exponent in (1, 3]", st.levy.mu);
  const double longest = std::max(s.arena.width, s.arena.height);
  require(std::isfinite(st.levy.min_length) && st.levy.min_length > 0.0 &&
              st.levy.min_length < longest,
          lv + "min_length", "a finite length > 0 [u] below the arena's larger side",
          st.levy.min_length);
  require_positive(st.levy.speed, lv + "speed", "u/s");
  const std::string ap = "strategies.avoid-past.";
  require_positive(st.avoid_past.cell, ap + "cell", "u");
  const double columns = std::ceil(s.arena.width / st.avoid_past.cell);
  const double rows = std::ceil(s.arena.height / st.avoid_past.cell);
  require(columns >= 2 && rows >= 2 && columns * rows <= 4096.0, ap + "cell",
          "a cell giving 2 to 4096 cells across and along the arena, at most 4096 in all [u]",
          st.avoid_past.cell);
  require_nonnegative(st.avoid_past.gain, ap + "gain");
  require_nonnegative(st.avoid_past.max_current, ap + "max_current");
}

}  // namespace

void ForagerModel::require_recurrence() const {
  if (!recurrence_error_.empty()) throw InvalidInput(recurrence_error_);
}

ForagerModel::ForagerModel(const Scenario& s)
    : scenario_(s), network_((check_dt(s), s.network), s.dt) {
  const ArenaDef& a = s.arena;
  // Before the checks that divide the arena (the strategies' grid), so a huge side is blamed
  // on itself.
  for (const auto& [side, key] : {std::pair{a.width, "arena.width"}, {a.height, "arena.height"}})
    require(std::isfinite(side) && side > 0.0 && side <= limits::kMaxArenaSide, key,
            "a side in (0, " + digits(limits::kMaxArenaSide) + "] u", side);
  const BodyDef& b = s.body;
  require_positive(b.radius, "body.radius", "");
  require(std::isfinite(b.sensor_angle) && b.sensor_angle > 0.0 &&
              b.sensor_angle <= std::numbers::pi / 2,
          "body.sensor_angle", "an angle in (0, pi/2] rad", b.sensor_angle);
  require_nonnegative(b.k_v, "body.k_v");
  require_nonnegative(b.k_theta, "body.k_theta");
  require_nonnegative(b.chem_gain, "body.chem_gain");
  require_positive(b.chem_reference, "body.chem_reference", "");
  require(2 * b.radius < a.width && 2 * b.radius < a.height, "body.radius",
          "a body that fits in the arena", b.radius);
  const FoodDef& f = s.food;
  require_positive(f.radius_per_sqrt_size, "food.radius_per_sqrt_size", "");
  require_positive(f.eat_rate, "food.eat_rate", "size/s");
  require_positive(f.consumed_below, "food.consumed_below", "");
  require_nonnegative(f.regrow_rate, "food.regrow_rate");
  const ConditionParams& c = s.conditions;
  require_nonnegative(c.injection_amplitude, "conditions.injection_amplitude");
  require_nonnegative(c.random_weight, "conditions.random_weight");
  require_nonnegative(c.noise_amplitude, "conditions.noise_amplitude");
  check_strategies(s);
  const ClassifyParams& k = s.classify;
  require(k.window_steps >= 1, "classify.window_steps", "at least 1 step",
          static_cast<double>(k.window_steps));
  require_positive(k.stuck_extent, "classify.stuck_extent", "");
  require_positive(k.loop_extent, "classify.loop_extent", "");
  require_positive(k.loop_turns, "classify.loop_turns", "");
  require(k.loop_returns >= 1, "classify.loop_returns", "at least 1",
          static_cast<double>(k.loop_returns));
  require_positive(k.return_radius, "classify.return_radius", "u");
  require_positive(k.return_heading, "classify.return_heading", "rad");

  DetectorParams d = s.detectors;
  d.dt = s.dt;
  // Each section's errors carry its scenario key, e.g. "detectors.gate.tau_sigma".
  auto validate_section = [](const char* section, auto&& validate) {
    try {
      validate();
    } catch (const InvalidInput& e) {
      throw InvalidInput(std::string("detectors.") + section + "." + e.what());
    }
  };
  validate_section("stasis", [&] { d.stasis.validate(d.dt); });
  validate_section("cycle", [&] { d.cycle.validate(d.dt); });
  validate_section("gate", [&] { d.gate.validate(); });
  validate_section("recurrence", [&] { d.recurrence.validate_constants(); });
  try {
    d.recurrence.validate(d.dt);
  } catch (const InvalidInput& e) {
    recurrence_error_ = std::string("detectors.recurrence.") + e.what();
  }
  scenario_.detectors = d;

  const double w = a.width, h = a.height;
  solids_ = {{{0, 0}, {w, 0}}, {{w, 0}, {w, h}}, {{w, h}, {0, h}}, {{0, h}, {0, 0}}};
  for (std::size_t i = 0; i < a.barriers.size(); ++i) {
    const Segment& seg = a.barriers[i];
    const std::string key = "arena.barriers[" + std::to_string(i) + "]";
    for (double v : {seg.a.x, seg.a.y, seg.b.x, seg.b.y})
      require(std::isfinite(v), key, "finite coordinates", v);
    solids_.push_back(seg);
  }
  // The broad phase's grid serves every move of the paper's drive with room to spare (the
  // body's radius plus a step at full speed, |dx| + |dy| <= sqrt(2) k_v dt); a longer one (a
  // strategy's) tests every segment, with the same result.
  prepared_solids_ =
      PreparedSolids(solids_, 1.5 * (b.radius + 1.5 * std::abs(b.k_v) * s.dt));
  visit_grid_.columns = static_cast<std::int64_t>(std::ceil(w / s.strategies.avoid_past.cell));
  visit_grid_.rows = static_cast<std::int64_t>(std::ceil(h / s.strategies.avoid_past.cell));
  if (a.patches.empty()) throw InvalidInput("arena.patches: expected at least one food patch");
  if (std::all_of(a.patches.begin(), a.patches.end(), [](const PatchDef& p) { return p.decoy; }))
    throw InvalidInput("arena.patches: expected at least one food patch that is not a decoy");
  for (std::size_t i = 0; i < a.patches.size(); ++i) {
    const PatchDef& p = a.patches[i];
    const std::string key = "arena.patches[" + std::to_string(i) + "]";
    require_positive(p.size, key + ".size", "");
    require(p.size >= f.consumed_below, key + ".size", "a size >= food.consumed_below", p.size);
    const double r = f.radius_per_sqrt_size * std::sqrt(p.size);
    require(std::isfinite(p.center.x) && p.center.x - r >= 0 && p.center.x + r <= w, key + ".x",
            "a patch inside the arena", p.center.x);
    require(std::isfinite(p.center.y) && p.center.y - r >= 0 && p.center.y + r <= h, key + ".y",
            "a patch inside the arena", p.center.y);
    for (std::size_t j = 0; j < a.barriers.size(); ++j) {
      require(distance(a.barriers[j], p.center) >= r, key,
              "a patch that does not overlap arena.barriers[" + std::to_string(j) +
                  "] (distance from its centre to the barrier)",
              distance(a.barriers[j], p.center));
    }
  }
  const Rect& r = a.start_region;
  for (double v : {r.x0, r.y0, r.x1, r.y1})
    require(std::isfinite(v), "arena.start_region", "finite coordinates", v);
  if (!(r.x0 <= r.x1 && r.y0 <= r.y1)) {
    // The two coordinates as written, not a difference the user never wrote.
    auto text = [](double v) {
      char buffer[32];
      return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, v).ptr);
    };
    const bool x = !(r.x0 <= r.x1);
    throw InvalidInput("arena.start_region: expected x0 <= x1 and y0 <= y1, got " +
                       (x ? "x0 = " + text(r.x0) + ", x1 = " + text(r.x1)
                          : "y0 = " + text(r.y0) + ", y1 = " + text(r.y1)));
  }
  // Outside the walls every point is far from them, so is_free() alone would accept it.
  require(r.x0 >= 0 && r.x1 <= w, "arena.start_region",
          "x0 and x1 within the arena [0, arena.width]", r.x0 < 0 ? r.x0 : r.x1);
  require(r.y0 >= 0 && r.y1 <= h, "arena.start_region",
          "y0 and y1 within the arena [0, arena.height]", r.y0 < 0 ? r.y0 : r.y1);

  auto& wiring = wiring_;
  std::size_t* slots[] = {&wiring.lcs, &wiring.rcs, &wiring.ts,  &wiring.lm, &wiring.rm,
                          &wiring.lsi, &wiring.rsi, &wiring.lmi, &wiring.rmi};
  for (std::size_t i = 0; i < kRequiredNeurons.size(); ++i) {
    try {
      *slots[i] = network_.index(kRequiredNeurons[i]);
    } catch (const InvalidInput&) {
      throw InvalidInput(std::string("network.neurons: expected a neuron named ") +
                         kRequiredNeurons[i] + " (the forager wires its sensors and motors to it)");
    }
  }
  sensor_angle_ = portable_sin_cos(b.sensor_angle);
  // A start region without free space is an error here, not a hang when a trial starts.
  (void)make_state(0);
}

bool ForagerModel::is_free(Vec2 p, double margin) const {
  const double r = scenario_.body.radius;
  for (const Segment& s : solids_) {
    if (distance(s, p) < r + margin) return false;
  }
  for (const PatchDef& patch : scenario_.arena.patches) {
    const double pr = scenario_.food.radius_per_sqrt_size * std::sqrt(patch.size);
    if (norm(p - patch.center) < r + pr + margin) return false;
  }
  return true;
}

std::pair<Vec2, double> ForagerModel::draw_start(Rng& rng) const {
  const Rect& r = scenario_.arena.start_region;
  const double margin = scenario_.body.radius;
  for (int attempt = 0; attempt < 100000; ++attempt) {
    const Vec2 p{rng.uniform(r.x0, r.x1), rng.uniform(r.y0, r.y1)};
    const double heading = rng.uniform(-std::numbers::pi, std::numbers::pi);
    if (is_free(p, margin)) return {p, heading};
  }
  throw InvalidInput(
      "arena.start_region: no free start point (every point tried is within a body radius of "
      "a wall, barrier or patch)");
}

ForagerState ForagerModel::make_state(std::uint64_t seed) const {
  Rng rng(seed);
  const auto [position, heading] = draw_start(rng);
  ForagerState s = make_state(position, heading, seed);
  s.rng = rng;  // continue the same stream: the trial is a function of its seed alone
  return s;
}

ForagerState ForagerModel::make_state(std::uint64_t start_seed, std::uint64_t stream_seed) const {
  Rng rng(start_seed);
  const auto [position, heading] = draw_start(rng);
  return make_state(position, heading, stream_seed);
}

ForagerState ForagerModel::make_state(Vec2 position, double heading, std::uint64_t seed) const {
  ForagerState s;
  s.position = position;
  s.heading = heading;
  const SinCos dir = portable_sin_cos(heading);
  s.heading_dir = {dir.cos, dir.sin};
  s.rng.reseed(seed);
  s.patches_left = 0;
  for (const PatchDef& p : scenario_.arena.patches) {
    s.patches.push_back(
        {p.center, p.size, scenario_.food.radius_per_sqrt_size * std::sqrt(p.size), false, false});
    if (!p.decoy) ++s.patches_left;  // decoys are not food: finding all does not need them
  }
  s.network = network_.make_state();
  const double none = std::numeric_limits<double>::quiet_NaN();  // no event yet
  for (int i = 0; i < 3; ++i) s.cycle.e0[i] = s.cycle.e1[i] = none;
  s.cycle.k = -1;
  const auto slots = static_cast<std::size_t>(scenario_.detectors.recurrence.slots);
  s.recurrence.ring.assign(3 * slots, 0.0);
  s.recurrence.ring_ready.assign(slots, 0);
  s.recurrence.ring_away.assign(slots, 0);
  s.strategy.visits.assign(visit_grid_.cells(), 0.0);
  return s;
}

ConditionLanes<1> condition_lanes(Condition c) {
  const ConditionDef& d = c.def();
  ConditionLanes<1> m;
#define UNSTUCK_SET_MASK(mask, flag) m.mask = (flag) ? -1 : 0;
  UNSTUCK_CONDITION_MASKS(UNSTUCK_SET_MASK)
#undef UNSTUCK_SET_MASK
  return m;
}

}  // namespace unstuck
