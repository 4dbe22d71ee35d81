#include "unstuck/forager.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstring>
#include <numbers>
#include <sstream>

#include "unstuck/error.hpp"

namespace unstuck {

std::string_view condition_name(Condition c) {
  switch (c) {
    case Condition::reactive:
      return "reactive";
    case Condition::random:
      return "random";
    case Condition::stasis:
      return "stasis";
    case Condition::stasis_noise:
      return "stasis+noise";
    case Condition::stasis_cyclic:
      return "stasis+cyclic";
  }
  return "?";
}

std::optional<Condition> parse_condition(std::string_view name) {
  for (Condition c : kAllConditions) {
    if (condition_name(c) == name) return c;
  }
  return std::nullopt;
}

std::string_view math_library_name(MathLibrary m) {
  return m == MathLibrary::libm ? "libm" : "portable";
}

std::optional<MathLibrary> parse_math_library(std::string_view name) {
  if (name == "portable") return MathLibrary::portable;
  if (name == "libm") return MathLibrary::libm;
  return std::nullopt;
}

namespace {

void require_positive(double value, const std::string& key, const std::string& unit) {
  require(std::isfinite(value) && value > 0.0, key,
          "a finite value > 0" + (unit.empty() ? "" : " " + unit), value);
}
void require_nonnegative(double value, const std::string& key) {
  require(std::isfinite(value) && value >= 0.0, key, "a finite value >= 0", value);
}

bool uses_injection(Condition c) {
  return c != Condition::reactive;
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

}  // namespace

ForagerModel::ForagerModel(const Scenario& s)
    : scenario_(s), network_((check_dt(s), s.network), s.dt) {
  const ArenaDef& a = s.arena;
  require_positive(a.width, "arena.width", "");
  require_positive(a.height, "arena.height", "");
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
  const ConditionParams& c = s.conditions;
  require_nonnegative(c.injection_amplitude, "conditions.injection_amplitude");
  require_nonnegative(c.random_weight, "conditions.random_weight");
  require_nonnegative(c.noise_amplitude, "conditions.noise_amplitude");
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
  d.stasis.dt = d.cycle.dt = s.dt;
  // Each section's errors carry its scenario key, e.g. "detectors.gate.tau_sigma".
  auto validate_section = [](const char* section, auto&& validate) {
    try {
      validate();
    } catch (const InvalidInput& e) {
      throw InvalidInput(std::string("detectors.") + section + "." + e.what());
    }
  };
  validate_section("stasis", [&] { d.stasis.validate(); });
  validate_section("cycle", [&] { d.cycle.validate(); });
  validate_section("gate", [&] { d.gate.validate(); });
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
  prepared_solids_ = PreparedSolids(solids_);
  if (a.patches.empty()) throw InvalidInput("arena.patches: expected at least one food patch");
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
  static std::atomic<std::uint64_t> next_id{1};
  id_ = next_id.fetch_add(1, std::memory_order_relaxed);
  // A start region without free space is an error now, not a hang later.
  (void)make_state(0);
}

double ForagerModel::concentration(const std::vector<PatchState>& patches, Vec2 at) const {
  double c = 0.0;
  for (const PatchState& p : patches) {
    if (p.eaten) continue;
    const Vec2 d = at - p.center;
    const double d2 = std::max(dot(d, d), p.radius * p.radius);
    c += p.size / d2;
  }
  return c;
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
  s.rng.reseed(seed);
  for (const PatchDef& p : scenario_.arena.patches) {
    s.patches.push_back(
        {p.center, p.size, scenario_.food.radius_per_sqrt_size * std::sqrt(p.size), false});
  }
  s.patches_left = static_cast<int>(s.patches.size());
  s.network = network_.make_state();
  s.stasis = StasisDetector(scenario_.detectors.stasis, 3);
  s.cycle = CycleDetector(scenario_.detectors.cycle, 3);
  s.input.assign(network_.size(), 0.0);
  // The memo's buffers, so that the step loop allocates nothing.
  // Sized rather than reserved: a copy of the state keeps a vector's size, not its capacity.
  s.memo.field_patches = s.patches;
  s.memo.net_key.assign(3 * network_.size(), 0.0);
  s.memo.net_out.assign(3 * network_.size(), 0.0);
  s.memo.fixed_patches = s.patches;
  s.memo.fixed_net.assign(4 * network_.size(), 0.0);
  return s;
}

namespace {

// (cos, sin) of heading ∓ sensor angle from (cos, sin) of the heading h and (cos, sin) of the
// sensor angle a: the angle-difference and angle-sum identities.
Vec2 rotate_back(Vec2 h, SinCos a) {
  return {h.x * a.cos + h.y * a.sin, h.y * a.cos - h.x * a.sin};
}
Vec2 rotate_on(Vec2 h, SinCos a) {
  return {h.x * a.cos - h.y * a.sin, h.y * a.cos + h.x * a.sin};
}
Vec2 direction(double angle) {
  const SinCos sc = portable_sin_cos(angle);
  return {sc.cos, sc.sin};
}

}  // namespace

Vec2 ForagerModel::left_sensor(const ForagerState& s) const {
  const BodyDef& b = scenario_.body;
  if (scenario_.math == MathLibrary::portable)
    return s.position + b.radius * rotate_back(direction(s.heading), sensor_angle_);
  const double a = s.heading - b.sensor_angle;
  return s.position + b.radius * Vec2{std::cos(a), std::sin(a)};
}

Vec2 ForagerModel::right_sensor(const ForagerState& s) const {
  const BodyDef& b = scenario_.body;
  if (scenario_.math == MathLibrary::portable)
    return s.position + b.radius * rotate_on(direction(s.heading), sensor_angle_);
  const double a = s.heading + b.sensor_angle;
  return s.position + b.radius * Vec2{std::cos(a), std::sin(a)};
}

namespace {

// Bitwise equality: the memo reuses a result only for inputs with the very same bits (so -0.0
// and 0.0 differ, and a NaN never matches a non-NaN).
bool same(double a, double b) {
  return detail::same_bits(a, b);
}
bool same(Vec2 a, Vec2 b) {
  return same(a.x, b.x) && same(a.y, b.y);
}
bool same(const PatchState& a, const PatchState& b) {
  return same(a.center, b.center) && same(a.size, b.size) && same(a.radius, b.radius) &&
         a.eaten == b.eaten;
}
using detail::same_bits;
// The bits in which a and b differ (0: the same bits), to test many values with one branch.
std::uint64_t bit_diff(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) ^ std::bit_cast<std::uint64_t>(b);
}
std::uint64_t bit_diff(const PatchState& a, const PatchState& b) {
  return bit_diff(a.center.x, b.center.x) | bit_diff(a.center.y, b.center.y) |
         bit_diff(a.size, b.size) | bit_diff(a.radius, b.radius) |
         static_cast<std::uint64_t>(a.eaten != b.eaten);
}
// Whether the memo's fixed-point buffers were made for this state (make_state sizes them).
bool fixed_buffers_fit(const StepMemo& m, const ForagerState& s, std::size_t n) {
  const CtrnnState& net = s.network;
  return m.fixed_patches.size() == s.patches.size() && m.fixed_net.size() == 4 * n &&
         net.v.size() == n && net.rate.size() == n && net.net.size() == n && s.input.size() == n;
}

// Whether the state has the very bits of the memo's fixed point (see StepMemo) in every part a
// reactive step reads: pose, patches, network v and rates, inputs and gate.
bool at_fixed_point(const StepMemo& m, const ForagerState& s, std::size_t n) {
  if (!fixed_buffers_fit(m, s, n)) return false;
  const CtrnnState& net = s.network;
  std::uint64_t diff = bit_diff(m.fixed_position.x, s.position.x) |
                       bit_diff(m.fixed_position.y, s.position.y) |
                       bit_diff(m.fixed_heading, s.heading) | bit_diff(m.fixed_gate, s.gate);
  for (std::size_t i = 0; i < s.patches.size(); ++i)
    diff |= bit_diff(m.fixed_patches[i], s.patches[i]);
  const double* k = m.fixed_net.data();
  return diff == 0 && same_bits(k, net.v.data(), n) && same_bits(k + n, net.rate.data(), n) &&
         same_bits(k + 3 * n, s.input.data(), n);
}

// Keeps the state, just stepped from a state with the same bits in every part it reads, as the
// fixed point; false if the memo's buffers were not made for it (nothing is allocated here).
bool keep_fixed_point(StepMemo& m, const ForagerState& s, std::size_t n, bool finite, bool fault) {
  if (!fixed_buffers_fit(m, s, n)) return false;
  const CtrnnState& net = s.network;
  m.fixed_position = s.position;
  m.fixed_heading = s.heading;
  m.fixed_gate = s.gate;
  m.fixed_taste = s.taste;
  m.fixed_turn = s.turn;
  m.fixed_chem[0] = s.chem_left;
  m.fixed_chem[1] = s.chem_right;
  std::copy(s.patches.begin(), s.patches.end(), m.fixed_patches.begin());
  double* k = m.fixed_net.data();
  std::memcpy(k, net.v.data(), n * sizeof(double));
  std::memcpy(k + n, net.rate.data(), n * sizeof(double));
  std::memcpy(k + 2 * n, net.net.data(), n * sizeof(double));
  std::memcpy(k + 3 * n, s.input.data(), n * sizeof(double));
  m.fixed_finite = finite;
  m.fixed_fault = fault;
  return true;
}

}  // namespace

// Inlined into both paths of step(), which call it every step.
[[gnu::always_inline]] inline void ForagerModel::observe_and_gate(Condition condition,
                                                                  ForagerState& s) const {
  // Detectors on LSI, RSI and TS, reward = taste; the gate for the next step.
  const Wiring& w = wiring_;
  const std::array<double, 3> watched = {s.network.rate[w.lsi], s.network.rate[w.rsi],
                                         s.network.rate[w.ts]};
  const double sigma = s.stasis.observe(watched, s.taste);
  const double cyc = s.cycle.observe(watched);
  const Scenario& sc = scenario_;
  switch (condition) {
    case Condition::reactive:
      s.gate = 0.0;
      break;
    case Condition::random:
      s.gate = sc.conditions.random_weight;
      break;
    case Condition::stasis:
    case Condition::stasis_noise:
      s.gate = gate_weight(sc.detectors.gate, sigma, 0.0);
      break;
    case Condition::stasis_cyclic:
      s.gate = gate_weight(sc.detectors.gate, sigma, cyc);
      break;
  }
}

bool ForagerModel::at_reactive_fixed_point(Condition condition, const ForagerState& s) const {
  const StepMemo& memo = s.memo;
  return condition == Condition::reactive && memo.model == id_ && memo.fixed_ok &&
         at_fixed_point(memo, s, network_.size());
}

void ForagerModel::step_at_fixed_point(ForagerState& s) const {
  // The step would compute the fixed point's outputs and write back the bits every part it
  // reads already has (see StepMemo); the guard's verdict is the fixed point's.
  const StepMemo& memo = s.memo;
  const std::size_t n = network_.size();
  s.chem_left = memo.fixed_chem[0];
  s.chem_right = memo.fixed_chem[1];
  s.taste = memo.fixed_taste;
  s.turn = memo.fixed_turn;
  std::memcpy(s.network.net.data(), memo.fixed_net.data() + 2 * n, n * sizeof(double));
  if (memo.fixed_finite) observe_and_gate(Condition::reactive, s);
  ++s.step;
  if (memo.fixed_fault && s.fault_step < 0) s.fault_step = s.step;
}

void ForagerModel::repeat_fixed_point(ForagerState& s, long long count) const {
  assert(count >= 1 && !s.memo.fixed_fault);
  step_at_fixed_point(s);  // writes the outputs, which the other steps would write again
  if (s.memo.fixed_finite && count > 1) {
    // observe_and_gate(reactive) count − 1 more times: the detectors see the same sample every
    // time (the state is fixed), each detector's updates depend on its own state only, and the
    // reactive gate is 0 whatever they say.
    const Wiring& w = wiring_;
    const std::array<double, 3> watched = {s.network.rate[w.lsi], s.network.rate[w.rsi],
                                           s.network.rate[w.ts]};
    s.stasis.observe_repeatedly(watched, s.taste, count - 1);
    s.cycle.observe_repeatedly(watched, count - 1);
    s.gate = 0.0;
  }
  s.step += count - 1;
}

void ForagerModel::step(Condition condition, ForagerState& s) const {
  const Scenario& sc = scenario_;
  const double dt = sc.dt;
  const Wiring& w = wiring_;
  StepMemo& memo = s.memo;
  if (memo.model != id_) {
    memo.model = id_;
    memo.pinned = memo.sense_ok = memo.turn_ok = memo.move_ok = memo.field_ok = memo.net_ok = false;
    memo.log_ok[0] = memo.log_ok[1] = false;
    memo.fixed_ok = false;
  }
  const std::size_t n = network_.size();
  const bool reactive = condition == Condition::reactive;
  if (reactive && memo.fixed_ok && at_fixed_point(memo, s, n)) {
    step_at_fixed_point(s);
    return;
  }
  // What a reactive step reads and may write, to tell whether it is a fixed point.
  const Vec2 position0 = s.position;
  const double heading0 = s.heading, gate0 = s.gate;

  const bool portable = sc.math == MathLibrary::portable;
  // 1. Sense, and eat while touching a patch (the nearest one, if several).
  if (portable) {
    // The heading's direction is the one the last step moved along (unless the state was
    // made or changed since).
    if (!(memo.turn_ok && same(memo.turn_heading, s.heading))) {
      memo.move_dir = direction(s.heading);
      memo.turn_heading = s.heading;
      memo.turn_ok = true;
    }
    memo.left_dir = rotate_back(memo.move_dir, sensor_angle_);
    memo.right_dir = rotate_on(memo.move_dir, sensor_angle_);
  } else if (!(memo.sense_ok && same(memo.sense_heading, s.heading))) {
    const double al = s.heading - sc.body.sensor_angle;
    const double ar = s.heading + sc.body.sensor_angle;
    memo.left_dir = Vec2{std::cos(al), std::sin(al)};
    memo.right_dir = Vec2{std::cos(ar), std::sin(ar)};
    memo.sense_heading = s.heading;
    memo.sense_ok = true;
  }
  const Vec2 left = s.position + sc.body.radius * memo.left_dir;
  const Vec2 right = s.position + sc.body.radius * memo.right_dir;
  // While the agent stands still the field at its sensors is reused, unless a patch changed.
  bool field_hit = false;
  if (memo.pinned && memo.field_ok && same(memo.field_at[0], left) &&
      same(memo.field_at[1], right) && memo.field_patches.size() == s.patches.size()) {
    field_hit = true;
    for (std::size_t i = 0; i < s.patches.size() && field_hit; ++i)
      field_hit = same(memo.field_patches[i], s.patches[i]);
  }
  if (field_hit) {
    s.chem_left = memo.field[0];
    s.chem_right = memo.field[1];
  } else {
    s.chem_left = concentration(s.patches, left);
    s.chem_right = concentration(s.patches, right);
    memo.field_ok = false;
    if (memo.pinned && memo.field_patches.size() == s.patches.size()) {
      std::copy(s.patches.begin(), s.patches.end(), memo.field_patches.begin());
      memo.field_at[0] = left;
      memo.field_at[1] = right;
      memo.field[0] = s.chem_left;
      memo.field[1] = s.chem_right;
      memo.field_ok = true;
    }
  }
  PatchState* meal = nullptr;
  double meal_gap = 0.0;
  for (PatchState& p : s.patches) {
    if (p.eaten) continue;
    // A patch clearly out of reach (squared distance above 1.25 times the squared touching
    // distance: far beyond any rounding) has gap > 0; skipping its square root changes nothing.
    // A NaN distance is not skipped.
    const Vec2 to_patch = s.position - p.center;
    const double reach = p.radius + sc.body.radius;
    const double d2 = dot(to_patch, to_patch);
    if (d2 > 1.25 * (reach * reach)) continue;
    const double gap = std::sqrt(d2) - p.radius - sc.body.radius;
    if (gap <= 0.0 && (meal == nullptr || gap < meal_gap)) {
      meal = &p;
      meal_gap = gap;
    }
  }
  s.taste = meal != nullptr ? 1.0 : 0.0;
  if (meal != nullptr) {
    meal->size -= sc.food.eat_rate * dt;
    if (meal->size < sc.food.consumed_below) {
      meal->eaten = true;
      meal->size = 0.0;
      meal->radius = 0.0;
      --s.patches_left;
    } else {
      meal->radius = sc.food.radius_per_sqrt_size * std::sqrt(meal->size);
    }
  }

  // 2. Network: sensor currents, random injection, motor noise.
  const double g = sc.body.chem_gain, c0 = sc.body.chem_reference;
  const auto log_term = [&memo, portable](int side, double x) {
    if (!(memo.log_ok[side] && same(memo.log_x[side], x))) {
      memo.log_x[side] = x;
      memo.log_y[side] = portable ? portable_log1p(x) : std::log1p(x);
      memo.log_ok[side] = true;
    }
    return memo.log_y[side];
  };
  const double lcs = g * log_term(0, s.chem_left / c0);
  const double rcs = g * log_term(1, s.chem_right / c0);
  const bool inputs_kept =
      same(s.input[w.lcs], lcs) && same(s.input[w.rcs], rcs) && same(s.input[w.ts], s.taste);
  s.input[w.lcs] = lcs;
  s.input[w.rcs] = rcs;
  s.input[w.ts] = s.taste;
  if (uses_injection(condition)) {
    const double a = sc.conditions.injection_amplitude;
    s.input[w.lmi] = s.rng.uniform(-a, a);
    s.input[w.rmi] = s.rng.uniform(-a, a);
  }
  if (condition == Condition::stasis_noise) {
    const double a = sc.conditions.noise_amplitude;
    s.input[w.lm] = s.rng.uniform(-a, a);
    s.input[w.rm] = s.rng.uniform(-a, a);
  }
  // While the agent stands still its network may sit at a fixed point: the update is reused
  // when v, rates, inputs and gate all repeat.
  CtrnnState& net = s.network;
  const bool net_memo = memo.pinned && memo.net_key.size() == 3 * n &&
                        memo.net_out.size() == 3 * n && net.v.size() == n && net.rate.size() == n &&
                        net.net.size() == n && s.input.size() == n;
  double* key = memo.net_key.data();
  double* out = memo.net_out.data();
  if (net_memo && memo.net_ok && same(memo.net_gate, s.gate) && same_bits(key, net.v.data(), n) &&
      same_bits(key + n, net.rate.data(), n) && same_bits(key + 2 * n, s.input.data(), n)) {
    // At a fixed point (output v and rates = input ones, which the state has just matched) only
    // the net inputs need writing.
    if (!memo.net_fixed) {
      std::memcpy(net.v.data(), out, n * sizeof(double));
      std::memcpy(net.rate.data(), out + n, n * sizeof(double));
    }
    std::memcpy(net.net.data(), out + 2 * n, n * sizeof(double));
  } else if (net_memo) {
    std::memcpy(key, net.v.data(), n * sizeof(double));
    std::memcpy(key + n, net.rate.data(), n * sizeof(double));
    std::memcpy(key + 2 * n, s.input.data(), n * sizeof(double));
    memo.net_gate = s.gate;
    network_.step(net, s.input, s.gate, dt);
    std::memcpy(out, net.v.data(), n * sizeof(double));
    std::memcpy(out + n, net.rate.data(), n * sizeof(double));
    std::memcpy(out + 2 * n, net.net.data(), n * sizeof(double));
    memo.net_fixed = same_bits(key, out, 2 * n);
    memo.net_ok = true;
  } else {
    memo.net_ok = false;
    network_.step(net, s.input, s.gate, dt);
  }

  // 3. Detectors and gate.
  const bool finite_rates =
      std::isfinite(s.network.rate[w.lsi] + s.network.rate[w.rsi] + s.network.rate[w.ts]);
  if (finite_rates) observe_and_gate(condition, s);

  // 4. Differential drive, then collision with walls and barriers.
  const double ml = s.network.rate[w.lm], mr = s.network.rate[w.rm];
  const double speed = sc.body.k_v * 0.5 * (ml + mr);
  s.turn = sc.body.k_theta * (ml - mr) * dt;
  double heading = s.heading + s.turn;
  if (heading > std::numbers::pi) heading -= 2 * std::numbers::pi;
  if (heading <= -std::numbers::pi) heading += 2 * std::numbers::pi;
  s.heading = heading;
  if (!(memo.turn_ok && same(memo.turn_heading, heading))) {
    memo.move_dir = portable ? direction(heading) : Vec2{std::cos(heading), std::sin(heading)};
    memo.turn_heading = heading;
    memo.turn_ok = true;
  }
  const Vec2 displacement = (speed * dt) * memo.move_dir;
  const bool move_hit =
      memo.move_ok && same(memo.move_from, s.position) && same(memo.move_d, displacement);
  if (!move_hit) {
    memo.move_from = s.position;
    memo.move_d = displacement;
    memo.move_to = prepared_solids_.move_disc(s.position, displacement, sc.body.radius);
    memo.move_ok = true;
  }
  s.position = memo.move_to;
  memo.pinned = move_hit;
  ++s.step;

  // 5. Numerical guard: a non-finite state is caught at the step it appears.
  double sum = s.position.x + s.position.y + s.heading + s.gate;
  for (double v : s.network.v) sum += v;
  const bool fault = !finite_rates || !std::isfinite(sum);
  if (fault && s.fault_step < 0) s.fault_step = s.step;

  // A reactive step that changed nothing it reads (no meal, the same pose, network and gate
  // as before it) is a fixed point.
  memo.fixed_ok = reactive && meal == nullptr && inputs_kept && net_memo && memo.net_fixed &&
                  same(s.position, position0) && same(s.heading, heading0) && same(s.gate, gate0) &&
                  keep_fixed_point(memo, s, n, finite_rates, fault);
}

}  // namespace unstuck
