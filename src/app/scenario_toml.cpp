#include "scenario_toml.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <algorithm>
#include <optional>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "input_file.hpp"
#include "toml_guard.hpp"
#include "unstuck/error.hpp"
#include "unstuck/limits.hpp"

namespace unstuck {

std::string format_double(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string text(buffer, result.ptr);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
  return text;
}

namespace {

std::string num(double v) { return format_double(v); }
std::string point(Vec2 p) { return "[" + num(p.x) + ", " + num(p.y) + "]"; }

// A TOML basic string in ASCII: control characters and every non-ASCII character escaped
// (found by fuzzing: a neuron named "a\nb" was written with a raw newline, and one named
// "\u014F" raw, which the guard in front of toml++ refuses, so neither read back).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const auto u = static_cast<unsigned char>(c);
    char escape[16];
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      std::snprintf(escape, sizeof escape, "\\u%04X", static_cast<unsigned>(u));
      out += escape;
    } else if (u >= 0xC2 && u <= 0xF4) {
      // A UTF-8 sequence (names read from TOML are valid UTF-8): write its code point.
      const std::size_t n = u < 0xE0 ? 2 : (u < 0xF0 ? 3 : 4);
      unsigned cp = u & (n == 2 ? 0x1Fu : (n == 3 ? 0x0Fu : 0x07u));
      bool valid = i + n <= s.size();
      for (std::size_t k = 1; valid && k < n; ++k) {
        const auto b = static_cast<unsigned char>(s[i + k]);
        valid = (b & 0xC0u) == 0x80u;
        cp = (cp << 6) | (b & 0x3Fu);
      }
      if (!valid) {
        out += c;  // not UTF-8: left for the reader to refuse
        continue;
      }
      std::snprintf(escape, sizeof escape, cp <= 0xFFFF ? "\\u%04X" : "\\U%08X", cp);
      out += escape;
      i += n - 1;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

std::string detectors_to_toml(const DetectorParams& d) {
  std::ostringstream o;
  o << "[detectors.stasis]  # ../shared/spec/detectors.md\n"
    << "k1 = " << num(d.stasis.k1) << "  # decay of stasis while input changes [1/s]\n"
    << "k2 = " << num(d.stasis.k2) << "  # growth of stasis while input is unchanging [1/s]\n"
    << "tau_s = " << num(d.stasis.tau_s) << "  # sensor-change threshold [1/s]\n\n"
    << "[detectors.cycle]\n"
    << "alpha_tau = " << num(d.cycle.alpha_tau) << "  # event-threshold adaptation rate [1/s]\n"
    << "k3 = " << num(d.cycle.k3) << "  # decay of the cyclic level [1/s]\n"
    << "k4 = " << num(d.cycle.k4) << "  # increase per similar interval\n"
    << "window = " << num(d.cycle.window) << "  # w: interval similarity [s]\n\n"
    << "[detectors.gate]\n"
    << "w_max = " << num(d.gate.w_max) << "  # largest gated weight\n"
    << "tau_sigma = " << num(d.gate.tau_sigma) << "  # stasis level that starts opening the gate\n"
    << "lambda = " << num(d.gate.lambda) << "  # exponent of the gate's power law\n\n";
  const RecurrenceParams& rc = d.recurrence;
  o << "[detectors.recurrence]  # docs/spec/recurrence.md; the recurrence cycle detector\n"
    << "slots = " << rc.slots << "  # samples in the ring\n"
    << "stride = " << rc.stride << "  # samples between checks (memory slots*stride*dt [s])\n"
    << "lag = " << num(rc.lag) << "  # youngest age of a ring sample a return may be to [s]\n"
    << "tolerance = " << num(rc.tolerance) << "  # RMS distance over the sensors of a return\n"
    << "excursion = " << num(rc.excursion) << "  # RMS distance to go away before a return\n"
    << "growth = " << num(rc.growth) << "  # rise of the level per second of returns [1/s]\n"
    << "decay = " << num(rc.decay) << "  # fall of the level per second without [1/s]\n\n";
  return o.str();
}

std::string scenario_to_toml(const Scenario& s) {
  std::ostringstream o;
  const ArenaDef& a = s.arena;
  o << "# unstuck scenario. Units: length u, time s. Coordinates: x right, y down.\n"
    << "# Keys left out take the built-in paper scenario's values; unknown keys are errors.\n\n"
    << "dt = " << num(s.dt) << "  # step duration [s], <= every neuron time constant\n\n"
    << "[arena]\n"
    << "width = " << num(a.width) << "  # [u]\n"
    << "height = " << num(a.height) << "  # [u]\n"
    << "# Trials start at a uniformly random free point in this rectangle [u].\n"
    << "start_region = { x0 = " << num(a.start_region.x0) << ", y0 = " << num(a.start_region.y0)
    << ", x1 = " << num(a.start_region.x1) << ", y1 = " << num(a.start_region.y1) << " }\n";
  // Left out, the list would take the paper's barriers: "none" must be said.
  if (a.barriers.empty()) o << "barriers = []  # none\n";
  o << "\n# Barriers: segments [u] that block motion but not chemicals.\n";
  for (const Segment& b : a.barriers) {
    o << "[[arena.barriers]]\nfrom = " << point(b.a) << "\nto = " << point(b.b) << "\n\n";
  }
  o << "# Food patches: centre [u] and size p (signal p/d^2; radius food.radius_per_sqrt_size*sqrt(p)).\n";
  for (const PatchDef& p : a.patches) {
    o << "[[arena.patches]]\nx = " << num(p.center.x) << "\ny = " << num(p.center.y)
      << "\nsize = " << num(p.size) << "\n";
    // Written only where set, so that a scenario without decoys keeps its bytes (and hash).
    if (p.decoy) o << "decoy = true  # emits the signal of its size, holds no food\n";
    o << "\n";
  }
  const FoodDef& f = s.food;
  o << "[food]\n"
    << "radius_per_sqrt_size = " << num(f.radius_per_sqrt_size) << "  # [u]\n"
    << "eat_rate = " << num(f.eat_rate) << "  # size eaten per second of contact\n"
    << "consumed_below = " << num(f.consumed_below) << "  # a patch smaller than this is gone\n";
  // Written only where food grows back, so that the other scenarios keep their bytes (and hash).
  if (f.regrow_rate != 0.0)
    o << "regrow_rate = " << num(f.regrow_rate)
      << "  # size regrown per second a patch is not eaten, up to its first size\n";
  o << "\n";
  const BodyDef& b = s.body;
  o << "[body]\n"
    << "radius = " << num(b.radius) << "  # [u]\n"
    << "sensor_angle = " << num(b.sensor_angle) << "  # chemosensor angle from heading [rad]\n"
    << "k_v = " << num(b.k_v) << "  # speed = k_v * (m_l + m_r) / 2 [u/s]\n"
    << "k_theta = " << num(b.k_theta) << "  # turn rate = k_theta * (m_l - m_r) [rad/s]\n"
    << "chem_gain = " << num(b.chem_gain)
    << "  # sensor current = chem_gain * ln(1 + c / chem_reference)\n"
    << "chem_reference = " << num(b.chem_reference) << "\n\n";
  if (s.network.synapses.empty()) o << "[network]\nsynapses = []  # none\n\n";
  o << "# The chemotaxis circuit. f(v) = clamp(v - threshold, 0, 1);\n"
    << "# time_constant * dv/dt = -v + sum(weight * f(from)) + bias + input.\n";
  for (const NeuronDef& n : s.network.neurons) {
    o << "[[network.neurons]]\nname = " << quoted(n.name)
      << "\ntime_constant = " << num(n.time_constant) << "\nthreshold = " << num(n.threshold)
      << "\nbias = " << num(n.bias) << "\n\n";
  }
  o << "# Gated synapses have their weight multiplied by the stasis/cycle gate.\n";
  for (const SynapseDef& syn : s.network.synapses) {
    o << "[[network.synapses]]\nfrom = " << quoted(syn.from) << "\nto = " << quoted(syn.to)
      << "\nweight = " << num(syn.weight) << "\ngated = " << (syn.gated ? "true" : "false")
      << "\n\n";
  }
  o << detectors_to_toml(s.detectors);
  const ConditionParams& c = s.conditions;
  o << "[conditions]\n"
    << "injection_amplitude = " << num(c.injection_amplitude)
    << "  # uniform [-a, a] into LMI and RMI each step\n"
    << "random_weight = " << num(c.random_weight)
    << "  # 'random': fixed weight of LMI->LM and RMI->RM\n"
    << "noise_amplitude = " << num(c.noise_amplitude)
    << "  # 'stasis+noise': uniform [-a, a] into LM and RM each step\n\n";
  const StrategyParams& st = s.strategies;
  const StrategyParams::ProgressRecovery& pr = st.progress_recovery;
  o << "# The escape strategies from the field (docs/strategies.md): lengths scaled from the\n"
    << "# sources' robots to the body (0.2 m of robot radius = 2 u), times in seconds.\n"
    << "[strategies.progress-recovery]  # Nav2 SimpleProgressChecker + its recovery tree\n"
    << "radius = " << num(pr.radius) << "  # progress: moving this far from the baseline [u]\n"
    << "time = " << num(pr.time) << "  # ... within this time [s], else the next rung\n"
    << "spin_angle = " << num(pr.spin_angle) << "  # rung 2 (after clear): turn by this [rad]\n"
    << "spin_rate = " << num(pr.spin_rate) << "  # ... at this rate [rad/s]\n"
    << "wait_time = " << num(pr.wait_time) << "  # rung 3: stand still this long [s]\n"
    << "backup_length = " << num(pr.backup_length) << "  # rung 4: back up this far [u]\n"
    << "backup_speed = " << num(pr.backup_speed) << "  # ... at this speed [u/s]\n"
    << "retries = " << pr.retries << "  # recoveries without a reward before giving up\n"
    << "reset_on_progress = " << (pr.reset_on_progress ? "true" : "false")
    << "  # true: progress restarts the ladder (move_base)\n\n";
  const StrategyParams::ProgressRandomTurn& prt = st.progress_random_turn;
  o << "[strategies.progress-random-turn]  # the same progress check, a random recovery\n"
    << "radius = " << num(prt.radius) << "  # progress: moving this far from the baseline [u]\n"
    << "time = " << num(prt.time) << "  # ... within this time [s], else a recovery\n"
    << "turn_rate = " << num(prt.turn_rate) << "  # turn in place to a random heading [rad/s]\n"
    << "drive_time = " << num(prt.drive_time) << "  # then drive straight this long [s]\n"
    << "speed = " << num(prt.speed) << "  # ... at this speed [u/s]\n\n";
  const StrategyParams::RewardTimeout& rt = st.reward_timeout;
  o << "[strategies.reward-timeout]  # no reward for `time` opens the gate\n"
    << "time = " << num(rt.time) << "  # [s] without reward\n"
    << "duration = " << num(rt.duration) << "  # [s] the gate stays open (or until a reward)\n"
    << "weight = " << num(rt.weight) << "  # the gate's weight while open\n\n";
  const StrategyParams::Levy& lv = st.levy;
  o << "[strategies.levy]  # Levy-walk reorientations (Viswanathan et al. 1999)\n"
    << "time = " << num(lv.time) << "  # [s] without reward before the walk starts\n"
    << "mu = " << num(lv.mu) << "  # flight lengths P(l) ~ l^-mu, up to the arena's larger side\n"
    << "min_length = " << num(lv.min_length) << "  # the shortest flight [u]\n"
    << "speed = " << num(lv.speed) << "  # cruising speed, flight length to time [u/s]\n\n";
  const StrategyParams::AvoidPast& ap = st.avoid_past;
  o << "[strategies.avoid-past]  # Balch and Arkin 1993; given the body's position\n"
    << "cell = " << num(ap.cell) << "  # side of a visit-count grid cell [u]\n"
    << "gain = " << num(ap.gain) << "  # steering current per unit count gradient [per s/u]\n"
    << "max_current = " << num(ap.max_current) << "  # bound of the steering current\n\n";
  const ClassifyParams& k = s.classify;
  o << "[classify]  # failure of a trial that did not find all food, from its last steps\n"
    << "window_steps = " << k.window_steps << "\n"
    << "stuck_extent = " << num(k.stuck_extent) << "  # stasis: stays within this box [u]\n"
    << "loop_extent = " << num(k.loop_extent) << "  # cycle: stays within this box [u] ...\n"
    << "loop_turns = " << num(k.loop_turns) << "  # ... turning at least this many times,\n"
    << "loop_returns = " << k.loop_returns << "  # ... or coming back this many times to where\n"
    << "return_radius = " << num(k.return_radius) << "  # ... (within this distance [u])\n"
    << "return_heading = " << num(k.return_heading)
    << "  # ... and how (within this heading [rad]) it began\n";
  return o.str();
}

namespace {

// Reads one TOML table into fields, remembering where each key stood, and refuses keys that
// no field claims.
class Reader {
 public:
  /// `locate` says where a message about `key` (at node `at`, if known) points: a file's
  /// "source:line:column", or the --set that gave the key.
  using Locate = std::function<std::string(const std::string& key, const toml::node* at)>;

  /// `absent`, if given, collects the keys and tables the text leaves out (they keep the value
  /// they had: a file's, the built-in paper scenario's).
  Reader(Locate locate, std::map<std::string, toml::source_position>& lines,
         std::vector<std::string>* absent = nullptr)
      : locate_(std::move(locate)), lines_(lines), absent_(absent) {}

  [[noreturn]] void fail(const toml::node* at, const std::string& key,
                         const std::string& what) const {
    throw InvalidInput(locate_(key, at) + ": " + key + ": " + what);
  }

  void note(const std::string& key, const toml::node& node) { lines_[key] = node.source().begin; }

  // The node `name` of t, or nullptr (recorded as absent, but for the keys scenario_to_toml
  // writes only where they are set, whose absence means their default: a patch's decoy, false,
  // and food.regrow_rate, 0).
  const toml::node* find(const toml::table& t, const std::string& prefix, const char* name) {
    const toml::node* n = t.get(name);
    const std::string_view key = name;
    if (n == nullptr && absent_ != nullptr && key != "decoy" && key != "regrow_rate")
      absent_->push_back(prefix + name);
    return n;
  }

  void number(const toml::table& t, const std::string& prefix, const char* name, double& out) {
    const toml::node* n = find(t, prefix, name);
    if (n == nullptr) return;
    const std::string key = prefix + name;
    note(key, *n);
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
      // TOML has nan and inf literals; no scenario quantity may take them.
      if (!std::isfinite(*v)) fail(n, key, "expected a finite number, got " + format_double(*v));
      out = *v;
      return;
    }
    fail(n, key, "expected a number");
  }

  void integer(const toml::table& t, const std::string& prefix, const char* name,
               long long& out) {
    const toml::node* n = find(t, prefix, name);
    if (n == nullptr) return;
    const std::string key = prefix + name;
    note(key, *n);
    if (auto v = n->value<long long>(); v && n->is_integer()) {
      out = *v;
      return;
    }
    fail(n, key, "expected an integer");
  }

  void text(const toml::table& t, const std::string& prefix, const char* name, std::string& out) {
    const toml::node* n = find(t, prefix, name);
    if (n == nullptr) return;
    note(prefix + name, *n);
    if (auto v = n->value<std::string>(); v && n->is_string()) {
      out = *v;
      return;
    }
    fail(n, prefix + name, "expected a string");
  }

  void boolean(const toml::table& t, const std::string& prefix, const char* name, bool& out) {
    const toml::node* n = find(t, prefix, name);
    if (n == nullptr) return;
    note(prefix + name, *n);
    if (auto v = n->value<bool>(); v && n->is_boolean()) {
      out = *v;
      return;
    }
    fail(n, prefix + name, "expected true or false");
  }

  void vec2(const toml::table& t, const std::string& prefix, const char* name, Vec2& out) {
    const toml::node* n = find(t, prefix, name);
    if (n == nullptr) return;
    const std::string key = prefix + name;
    note(key, *n);
    const toml::array* arr = n->as_array();
    if (arr == nullptr || arr->size() != 2) fail(n, key, "expected a point [x, y]");
    double xy[2];
    for (std::size_t i = 0; i < 2; ++i) {
      auto v = (*arr)[i].value<double>();
      if (!v || !((*arr)[i].is_floating_point() || (*arr)[i].is_integer()))
        fail(n, key, "expected a point [x, y] of numbers");
      if (!std::isfinite(*v))
        fail(n, key, "expected a point [x, y] of finite numbers, got " + format_double(*v));
      xy[i] = *v;
    }
    out = {xy[0], xy[1]};
  }

  const toml::table* table(const toml::table& t, const std::string& prefix, const char* name) {
    const toml::node* n = find(t, prefix, name);
    if (n == nullptr) return nullptr;
    note(prefix + name, *n);
    const toml::table* sub = n->as_table();
    if (sub == nullptr) fail(n, prefix + name, "expected a table");
    return sub;
  }

  const toml::array* tables(const toml::table& t, const std::string& prefix, const char* name) {
    const toml::node* n = find(t, prefix, name);
    if (n == nullptr) return nullptr;
    note(prefix + name, *n);
    const toml::array* arr = n->as_array();
    // An empty list is written [] (no tables): it means "none", not "the default".
    if (arr == nullptr || !(arr->empty() || arr->is_array_of_tables()))
      fail(n, prefix + name, "expected an array of tables ([[" + prefix + name + "]])");
    return arr;
  }

  /// Refuses any key of t not in `known`.
  void only(const toml::table& t, const std::string& prefix,
            std::initializer_list<const char*> known) const {
    for (const auto& [key, node] : t) {
      bool ok = false;
      for (const char* k : known) ok = ok || key.str() == k;
      if (!ok) {
        std::string expected;
        for (const char* k : known) expected += (expected.empty() ? "" : ", ") + std::string(k);
        fail(&node, prefix + std::string(key.str()),
             "unknown key (expected one of: " + expected + ")");
      }
    }
  }

 private:
  Locate locate_;
  std::map<std::string, toml::source_position>& lines_;
  std::vector<std::string>* absent_;
};

Scenario read_scenario(const toml::table& root, Reader& r) {
  Scenario s = paper_scenario();
  r.only(root, "", {"dt", "math", "arena", "food", "body", "network", "detectors", "conditions",
                    "strategies", "classify"});
  r.number(root, "", "dt", s.dt);
  // The step's sin, cos and log1p: "portable", unstuck's own, is the only kind; a file may
  // still name it (docs/model.md, "Portable maths").
  std::string math = "portable";
  r.text(root, "", "math", math);
  if (math != "portable") {
    r.fail(root.get("math"), "math",
           "expected \"portable\" (\"libm\", the C library's sin, cos and log1p, was retired when "
           "the step was written once for every SIMD lane width; remove the key)");
  }
  if (const toml::table* a = r.table(root, "", "arena")) {
    r.only(*a, "arena.", {"width", "height", "start_region", "barriers", "patches"});
    r.number(*a, "arena.", "width", s.arena.width);
    r.number(*a, "arena.", "height", s.arena.height);
    if (const toml::table* sr = r.table(*a, "arena.", "start_region")) {
      r.only(*sr, "arena.start_region.", {"x0", "y0", "x1", "y1"});
      r.number(*sr, "arena.start_region.", "x0", s.arena.start_region.x0);
      r.number(*sr, "arena.start_region.", "y0", s.arena.start_region.y0);
      r.number(*sr, "arena.start_region.", "x1", s.arena.start_region.x1);
      r.number(*sr, "arena.start_region.", "y1", s.arena.start_region.y1);
    }
    if (const toml::array* bs = r.tables(*a, "arena.", "barriers")) {
      s.arena.barriers.clear();
      for (std::size_t i = 0; i < bs->size(); ++i) {
        const toml::table& b = *(*bs)[i].as_table();
        const std::string p = "arena.barriers[" + std::to_string(i) + "].";
        r.only(b, p, {"from", "to"});
        Segment seg;
        if (b.get("from") == nullptr || b.get("to") == nullptr)
          r.fail(&(*bs)[i], p.substr(0, p.size() - 1), "expected both 'from' and 'to'");
        r.vec2(b, p, "from", seg.a);
        r.vec2(b, p, "to", seg.b);
        r.note(p.substr(0, p.size() - 1), (*bs)[i]);
        s.arena.barriers.push_back(seg);
      }
    }
    if (const toml::array* ps = r.tables(*a, "arena.", "patches")) {
      s.arena.patches.clear();
      for (std::size_t i = 0; i < ps->size(); ++i) {
        const toml::table& t = *(*ps)[i].as_table();
        const std::string p = "arena.patches[" + std::to_string(i) + "].";
        r.only(t, p, {"x", "y", "size", "decoy"});
        for (const char* k : {"x", "y", "size"}) {
          if (t.get(k) == nullptr) r.fail(&(*ps)[i], p + k, "missing (x, y and size are needed)");
        }
        PatchDef patch;
        r.number(t, p, "x", patch.center.x);
        r.number(t, p, "y", patch.center.y);
        r.number(t, p, "size", patch.size);
        r.boolean(t, p, "decoy", patch.decoy);
        r.note(p.substr(0, p.size() - 1), (*ps)[i]);
        s.arena.patches.push_back(patch);
      }
    }
  }
  if (const toml::table* f = r.table(root, "", "food")) {
    r.only(*f, "food.", {"radius_per_sqrt_size", "eat_rate", "consumed_below", "regrow_rate"});
    r.number(*f, "food.", "radius_per_sqrt_size", s.food.radius_per_sqrt_size);
    r.number(*f, "food.", "eat_rate", s.food.eat_rate);
    r.number(*f, "food.", "consumed_below", s.food.consumed_below);
    r.number(*f, "food.", "regrow_rate", s.food.regrow_rate);
  }
  if (const toml::table* b = r.table(root, "", "body")) {
    r.only(*b, "body.",
           {"radius", "sensor_angle", "k_v", "k_theta", "chem_gain", "chem_reference"});
    r.number(*b, "body.", "radius", s.body.radius);
    r.number(*b, "body.", "sensor_angle", s.body.sensor_angle);
    r.number(*b, "body.", "k_v", s.body.k_v);
    r.number(*b, "body.", "k_theta", s.body.k_theta);
    r.number(*b, "body.", "chem_gain", s.body.chem_gain);
    r.number(*b, "body.", "chem_reference", s.body.chem_reference);
  }
  if (const toml::table* n = r.table(root, "", "network")) {
    r.only(*n, "network.", {"neurons", "synapses"});
    if (const toml::array* ns = r.tables(*n, "network.", "neurons")) {
      s.network.neurons.clear();
      for (std::size_t i = 0; i < ns->size(); ++i) {
        const toml::table& t = *(*ns)[i].as_table();
        const std::string p = "network.neurons[" + std::to_string(i) + "].";
        r.only(t, p, {"name", "time_constant", "threshold", "bias"});
        if (t.get("name") == nullptr) r.fail(&(*ns)[i], p + "name", "missing");
        NeuronDef def;
        r.text(t, p, "name", def.name);
        r.number(t, p, "time_constant", def.time_constant);
        r.number(t, p, "threshold", def.threshold);
        r.number(t, p, "bias", def.bias);
        r.note(p.substr(0, p.size() - 1), (*ns)[i]);
        s.network.neurons.push_back(def);
      }
    }
    if (const toml::array* ss = r.tables(*n, "network.", "synapses")) {
      s.network.synapses.clear();
      for (std::size_t i = 0; i < ss->size(); ++i) {
        const toml::table& t = *(*ss)[i].as_table();
        const std::string p = "network.synapses[" + std::to_string(i) + "].";
        r.only(t, p, {"from", "to", "weight", "gated"});
        // gated too: a synapse cut short (a file that ends mid-table) would be silently ungated.
        for (const char* k : {"from", "to", "weight", "gated"}) {
          if (t.get(k) == nullptr) r.fail(&(*ss)[i], p + k, "missing");
        }
        SynapseDef def;
        r.text(t, p, "from", def.from);
        r.text(t, p, "to", def.to);
        r.number(t, p, "weight", def.weight);
        r.boolean(t, p, "gated", def.gated);
        r.note(p.substr(0, p.size() - 1), (*ss)[i]);
        s.network.synapses.push_back(def);
      }
    }
  }
  if (const toml::table* d = r.table(root, "", "detectors")) {
    r.only(*d, "detectors.", {"stasis", "cycle", "gate", "recurrence"});
    if (const toml::table* t = r.table(*d, "detectors.", "stasis")) {
      r.only(*t, "detectors.stasis.", {"k1", "k2", "tau_s"});
      r.number(*t, "detectors.stasis.", "k1", s.detectors.stasis.k1);
      r.number(*t, "detectors.stasis.", "k2", s.detectors.stasis.k2);
      r.number(*t, "detectors.stasis.", "tau_s", s.detectors.stasis.tau_s);
    }
    if (const toml::table* t = r.table(*d, "detectors.", "cycle")) {
      r.only(*t, "detectors.cycle.", {"alpha_tau", "k3", "k4", "window"});
      r.number(*t, "detectors.cycle.", "alpha_tau", s.detectors.cycle.alpha_tau);
      r.number(*t, "detectors.cycle.", "k3", s.detectors.cycle.k3);
      r.number(*t, "detectors.cycle.", "k4", s.detectors.cycle.k4);
      r.number(*t, "detectors.cycle.", "window", s.detectors.cycle.window);
    }
    if (const toml::table* t = r.table(*d, "detectors.", "gate")) {
      r.only(*t, "detectors.gate.", {"w_max", "tau_sigma", "lambda"});
      r.number(*t, "detectors.gate.", "w_max", s.detectors.gate.w_max);
      r.number(*t, "detectors.gate.", "tau_sigma", s.detectors.gate.tau_sigma);
      r.number(*t, "detectors.gate.", "lambda", s.detectors.gate.lambda);
    }
    if (const toml::table* t = r.table(*d, "detectors.", "recurrence")) {
      const std::string p = "detectors.recurrence.";
      r.only(*t, p, {"slots", "stride", "lag", "tolerance", "excursion", "growth", "decay"});
      RecurrenceParams& rc = s.detectors.recurrence;
      r.integer(*t, p, "slots", rc.slots);
      r.integer(*t, p, "stride", rc.stride);
      r.number(*t, p, "lag", rc.lag);
      r.number(*t, p, "tolerance", rc.tolerance);
      r.number(*t, p, "excursion", rc.excursion);
      r.number(*t, p, "growth", rc.growth);
      r.number(*t, p, "decay", rc.decay);
    }
  }
  if (const toml::table* c = r.table(root, "", "conditions")) {
    r.only(*c, "conditions.", {"injection_amplitude", "random_weight", "noise_amplitude"});
    r.number(*c, "conditions.", "injection_amplitude", s.conditions.injection_amplitude);
    r.number(*c, "conditions.", "random_weight", s.conditions.random_weight);
    r.number(*c, "conditions.", "noise_amplitude", s.conditions.noise_amplitude);
  }
  if (const toml::table* st = r.table(root, "", "strategies")) {
    r.only(*st, "strategies.",
           {"progress-recovery", "progress-random-turn", "reward-timeout", "levy", "avoid-past"});
    StrategyParams& sp = s.strategies;
    if (const toml::table* t = r.table(*st, "strategies.", "progress-recovery")) {
      const std::string p = "strategies.progress-recovery.";
      r.only(*t, p, {"radius", "time", "spin_angle", "spin_rate", "wait_time", "backup_length",
                     "backup_speed", "retries", "reset_on_progress"});
      r.number(*t, p, "radius", sp.progress_recovery.radius);
      r.number(*t, p, "time", sp.progress_recovery.time);
      r.number(*t, p, "spin_angle", sp.progress_recovery.spin_angle);
      r.number(*t, p, "spin_rate", sp.progress_recovery.spin_rate);
      r.number(*t, p, "wait_time", sp.progress_recovery.wait_time);
      r.number(*t, p, "backup_length", sp.progress_recovery.backup_length);
      r.number(*t, p, "backup_speed", sp.progress_recovery.backup_speed);
      r.integer(*t, p, "retries", sp.progress_recovery.retries);
      r.boolean(*t, p, "reset_on_progress", sp.progress_recovery.reset_on_progress);
    }
    if (const toml::table* t = r.table(*st, "strategies.", "progress-random-turn")) {
      const std::string p = "strategies.progress-random-turn.";
      r.only(*t, p, {"radius", "time", "turn_rate", "drive_time", "speed"});
      r.number(*t, p, "radius", sp.progress_random_turn.radius);
      r.number(*t, p, "time", sp.progress_random_turn.time);
      r.number(*t, p, "turn_rate", sp.progress_random_turn.turn_rate);
      r.number(*t, p, "drive_time", sp.progress_random_turn.drive_time);
      r.number(*t, p, "speed", sp.progress_random_turn.speed);
    }
    if (const toml::table* t = r.table(*st, "strategies.", "reward-timeout")) {
      const std::string p = "strategies.reward-timeout.";
      r.only(*t, p, {"time", "duration", "weight"});
      r.number(*t, p, "time", sp.reward_timeout.time);
      r.number(*t, p, "duration", sp.reward_timeout.duration);
      r.number(*t, p, "weight", sp.reward_timeout.weight);
    }
    if (const toml::table* t = r.table(*st, "strategies.", "levy")) {
      const std::string p = "strategies.levy.";
      r.only(*t, p, {"time", "mu", "min_length", "speed"});
      r.number(*t, p, "time", sp.levy.time);
      r.number(*t, p, "mu", sp.levy.mu);
      r.number(*t, p, "min_length", sp.levy.min_length);
      r.number(*t, p, "speed", sp.levy.speed);
    }
    if (const toml::table* t = r.table(*st, "strategies.", "avoid-past")) {
      const std::string p = "strategies.avoid-past.";
      r.only(*t, p, {"cell", "gain", "max_current"});
      r.number(*t, p, "cell", sp.avoid_past.cell);
      r.number(*t, p, "gain", sp.avoid_past.gain);
      r.number(*t, p, "max_current", sp.avoid_past.max_current);
    }
  }
  if (const toml::table* k = r.table(root, "", "classify")) {
    r.only(*k, "classify.", {"window_steps", "stuck_extent", "loop_extent", "loop_turns",
                             "loop_returns", "return_radius", "return_heading"});
    r.integer(*k, "classify.", "window_steps", s.classify.window_steps);
    r.number(*k, "classify.", "stuck_extent", s.classify.stuck_extent);
    r.number(*k, "classify.", "loop_extent", s.classify.loop_extent);
    r.number(*k, "classify.", "loop_turns", s.classify.loop_turns);
    r.integer(*k, "classify.", "loop_returns", s.classify.loop_returns);
    r.number(*k, "classify.", "return_radius", s.classify.return_radius);
    r.number(*k, "classify.", "return_heading", s.classify.return_heading);
  }
  return s;
}

}  // namespace

namespace {

// Reads a parsed scenario and validates it (by constructing a ForagerModel). A validation
// message "key: ..." is located by `locate_key` given the key and where the reader saw it.
Scenario read_and_check(
    const toml::table& root, const Reader::Locate& locate,
    const std::function<std::string(const std::string& message,
                                    const std::map<std::string, toml::source_position>& lines)>&
        locate_message,
    std::vector<std::string>* absent = nullptr, bool check_recurrence = false) {
  std::map<std::string, toml::source_position> lines;
  Reader reader(locate, lines, absent);
  Scenario s = read_scenario(root, reader);
  try {
    ForagerModel check(s);
    if (check_recurrence) check.require_recurrence();
  } catch (const InvalidInput& e) {
    throw InvalidInput(locate_message(e.what(), lines) + ": " + e.what());
  }
  return s;
}

}  // namespace

Scenario scenario_from_toml(std::string_view text, const std::string& source,
                            std::vector<std::string>* defaults) {
  guard_toml_text(text, source);
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InvalidInput(source + ":" + std::to_string(e.source().begin.line) + ":" +
                       std::to_string(e.source().begin.column) + ": TOML syntax error: " +
                       std::string(e.description()));
  }
  const auto locate = [&source](const std::string&, const toml::node* at) {
    if (at == nullptr || at->source().begin.line == 0) return source;
    return source + ":" + std::to_string(at->source().begin.line) + ":" +
           std::to_string(at->source().begin.column);
  };
  // Point at the line of the longest key that the message starts with.
  const auto locate_message = [&source](const std::string& message,
                                        const std::map<std::string, toml::source_position>& lines) {
    std::string where = source;
    std::size_t best = 0;
    for (const auto& [key, pos] : lines) {
      if (key.size() > best && message.compare(0, key.size(), key) == 0) {
        best = key.size();
        where = source + ":" + std::to_string(pos.line) + ":" + std::to_string(pos.column);
      }
    }
    return where;
  };
  Scenario s = read_and_check(root, locate, locate_message, defaults);
  // `math` names the one kind of maths there is: leaving it out changes nothing.
  if (defaults) std::erase(*defaults, std::string("math"));
  return s;
}

namespace {

// One "KEY=VALUE" setting: where messages point ("--set KEY=VALUE"), its key and its value text.
struct Setting {
  std::string label;
  std::string key;
  std::string value;
};

// One part of a dotted key: "patches[0]" is {"patches", 0}.
struct KeyPart {
  std::string name;
  std::optional<std::size_t> index;
};

std::string trimmed(std::string_view text) {
  const std::size_t begin = text.find_first_not_of(" \t");
  if (begin == std::string_view::npos) return {};
  const std::size_t end = text.find_last_not_of(" \t");
  return std::string(text.substr(begin, end - begin + 1));
}

bool bare_key_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-';
}

Setting split_setting(const std::string& text, std::string_view flag) {
  const std::string label = std::string(flag) + " " + text;
  const std::size_t eq = text.find('=');
  Setting s{label, eq == std::string::npos ? std::string() : trimmed(text.substr(0, eq)),
            eq == std::string::npos ? std::string() : trimmed(text.substr(eq + 1))};
  if (eq == std::string::npos || s.key.empty())
    throw InvalidInput(label + ": expected KEY=VALUE with KEY a scenario key, e.g. body.k_v=1.2");
  if (s.value.empty()) throw InvalidInput(label + ": " + s.key + ": expected a value after '='");
  return s;
}

// "arena.patches[0].size" -> arena, patches[0], size. Keys are TOML bare keys; an item of a list
// of tables is named by its index from 0, as the reader's messages name it.
std::vector<KeyPart> key_parts(const Setting& s) {
  std::vector<KeyPart> parts;
  std::size_t i = 0;
  const std::string& k = s.key;
  const auto bad = [&s]() {
    throw InvalidInput(s.label + ": " + s.key +
                       ": expected a dotted scenario key such as body.k_v or "
                       "arena.patches[0].size");
  };
  for (;;) {
    KeyPart part;
    while (i < k.size() && bare_key_char(k[i])) part.name += k[i++];
    if (part.name.empty()) bad();
    if (i < k.size() && k[i] == '[') {
      std::size_t index = 0;
      const auto [end, ec] = std::from_chars(k.data() + i + 1, k.data() + k.size(), index);
      if (ec != std::errc() || end == k.data() + i + 1 || end == k.data() + k.size() || *end != ']')
        bad();
      part.index = index;
      i = static_cast<std::size_t>(end - k.data()) + 1;
    }
    parts.push_back(std::move(part));
    if (parts.size() > static_cast<std::size_t>(limits::kMaxTomlNesting))
      throw InvalidInput(s.label.substr(0, 200) + (s.label.size() > 200 ? "..." : "") +
                         ": expected a scenario key of at most " +
                         std::to_string(limits::kMaxTomlNesting) + " dotted parts, got more");
    if (i == k.size()) return parts;
    if (k[i] != '.') bad();
    ++i;
  }
}

// A word that is taken as a string when it is not a TOML value: `name=SPARE`, not `name='"SPARE"'`.
bool bare_word(const std::string& v) {
  for (char c : v) {
    if (!bare_key_char(c) && c != '.' && c != '+') return false;
  }
  return true;
}

// VALUE as a TOML value (number, true/false, "string", 'string', [list]); a bare word that is
// none of these (libm, LSI) is a string. A table is refused: its keys left out would take the
// built-in values rather than the base scenario's, so keys are set one at a time.
toml::table parse_value(const Setting& s) {
  toml::table t;
  std::string why;
  try {
    const std::string text = "v = " + s.value;
    guard_toml_text(text, s.label);
    t = toml::parse(text, s.label);
    if (t.size() != 1) why = "more than one value";
  } catch (const toml::parse_error& e) {
    why = std::string(e.description());
  } catch (const InvalidInput& e) {  // the guard's "label:line:column: TOML syntax error: what"
    const std::string message = e.what();
    const std::string marker = "TOML syntax error: ";
    const std::size_t at = message.find(marker);
    why = at == std::string::npos ? message : message.substr(at + marker.size());
  }
  if (!why.empty()) {
    if (!bare_word(s.value))
      throw InvalidInput(s.label + ": " + s.key +
                         ": expected a TOML value (a number, true or false, a \"string\" or a "
                         "list [...]), got " +
                         s.value + " (" + why + ")");
    t.clear();
    t.insert("v", s.value);
  }
  if (t.get("v")->is_table())
    throw InvalidInput(s.label + ": " + s.key +
                       ": expected a value, not a table (set its keys one at a time, e.g. " +
                       s.key + ".KEY=VALUE)");
  return t;
}

// Puts `value` at the setting's key in `root`. A key that the scenario does not have is added
// (tables included) for the reader to refuse as unknown, with the list of keys it expected.
void set_at_key(toml::table& root, const Setting& s, const toml::node& value) {
  const std::vector<KeyPart> parts = key_parts(s);
  toml::table* table = &root;
  std::string path;
  const auto fail = [&s, &path](const std::string& what) {
    throw InvalidInput(s.label + ": " + path + ": " + what);
  };
  const auto put = [&value](auto&& into) { value.visit([&into](const auto& v) { into(v); }); };
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const KeyPart& part = parts[i];
    const bool last = i + 1 == parts.size();
    path += (path.empty() ? "" : ".") + part.name;
    toml::node* child = table->get(part.name);
    if (part.index) {
      toml::array* list = child == nullptr ? nullptr : child->as_array();
      if (list == nullptr) fail(child == nullptr ? "unknown list" : "not a list");
      path += "[" + std::to_string(*part.index) + "]";
      if (*part.index >= list->size())
        fail("no such item (the list has " + std::to_string(list->size()) + ", from [0])");
      if (last) {
        put([&](const auto& v) { list->replace(list->cbegin() + *part.index, v); });
        return;
      }
      table = (*list)[*part.index].as_table();
      if (table == nullptr) fail("not a table");
      continue;
    }
    if (last) {
      put([&](const auto& v) { table->insert_or_assign(part.name, v); });
      return;
    }
    if (child == nullptr) child = table->insert(part.name, toml::table{}).first->second.as_table();
    if (toml::table* sub = child->as_table()) {
      table = sub;
    } else if (child->is_array()) {
      fail("a list: name one of its items, e.g. " + path + "[0]");
    } else {
      fail("a value, not a table");
    }
  }
}

bool key_within(const std::string& key, const std::string& outer) {
  return key.size() > outer.size() && key.compare(0, outer.size(), outer) == 0 &&
         (key[outer.size()] == '.' || key[outer.size()] == '[');
}

// The settings a message about `key` is about: those that set it, a key inside it, or the table
// or list it is in; all of them if none does (a check across keys, such as dt against the
// neurons' time constants).
std::string settings_label(const std::vector<Setting>& settings, const std::string& key) {
  std::string label;
  for (const Setting& s : settings) {
    if (s.key == key || key_within(key, s.key) || key_within(s.key, key))
      label += (label.empty() ? "" : ", ") + s.label;
  }
  if (!label.empty()) return label;
  for (const Setting& s : settings) label += (label.empty() ? "" : ", ") + s.label;
  return label;
}

}  // namespace

Scenario apply_settings(const Scenario& base, std::span<const std::string> settings,
                        std::string_view flag) {
  if (settings.empty()) return base;
  std::vector<Setting> parsed;
  for (const std::string& text : settings) parsed.push_back(split_setting(text, flag));
  const std::string base_text = scenario_to_toml(base);
  guard_toml_text(base_text, "the scenario " + std::string(flag) + " applies to");
  const std::string base_name = "scenario";
  toml::table root = toml::parse(base_text, base_name);
  for (const Setting& s : parsed) {
    const toml::table value = parse_value(s);
    set_at_key(root, s, *value.get("v"));
  }
  const auto locate = [&parsed](const std::string& key, const toml::node*) {
    return settings_label(parsed, key);
  };
  const auto locate_message = [&parsed](const std::string& message,
                                        const std::map<std::string, toml::source_position>&) {
    return settings_label(parsed, message.substr(0, message.find(':')));
  };
  // A setting of the recurrence detector's constants asks for that detector: its lag is then
  // checked against the ring's memory now (ForagerModel defers it to the runs that use it).
  const bool recurrence = std::any_of(parsed.begin(), parsed.end(), [](const Setting& s) {
    return s.key.rfind("detectors.recurrence", 0) == 0;
  });
  return read_and_check(root, locate, locate_message, nullptr, recurrence);
}

Scenario load_scenario(const std::filesystem::path& path, std::vector<std::string>* defaults) {
  const std::string text = read_input_file(path.string(), "scenario file", kMaxScenarioBytes);
  return scenario_from_toml(text, path == "-" || path == "/dev/stdin" ? "<stdin>" : path.string(),
                            defaults);
}

}  // namespace unstuck
