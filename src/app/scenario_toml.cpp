#include "scenario_toml.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "input_file.hpp"
#include "toml_guard.hpp"
#include "unstuck/error.hpp"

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

std::string scenario_to_toml(const Scenario& s) {
  std::ostringstream o;
  const ArenaDef& a = s.arena;
  o << "# unstuck scenario. Units: length u, time s. Coordinates: x right, y down.\n"
    << "# Keys left out take the built-in paper scenario's values; unknown keys are errors.\n\n"
    << "dt = " << num(s.dt) << "  # step duration [s], <= every neuron time constant\n"
    << "math = \"" << math_library_name(s.math)
    << "\"  # sin, cos, log1p: \"portable\" (unstuck's own, the same bits everywhere) or "
       "\"libm\"\n\n"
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
      << "\nsize = " << num(p.size) << "\n\n";
  }
  const FoodDef& f = s.food;
  o << "[food]\n"
    << "radius_per_sqrt_size = " << num(f.radius_per_sqrt_size) << "  # [u]\n"
    << "eat_rate = " << num(f.eat_rate) << "  # size eaten per second of contact\n"
    << "consumed_below = " << num(f.consumed_below) << "  # a patch smaller than this is gone\n\n";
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
  const DetectorParams& d = s.detectors;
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
  const ConditionParams& c = s.conditions;
  o << "[conditions]\n"
    << "injection_amplitude = " << num(c.injection_amplitude)
    << "  # uniform [-a, a] into LMI and RMI each step\n"
    << "random_weight = " << num(c.random_weight)
    << "  # 'random': fixed weight of LMI->LM and RMI->RM\n"
    << "noise_amplitude = " << num(c.noise_amplitude)
    << "  # 'stasis+noise': uniform [-a, a] into LM and RM each step\n\n";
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
  Reader(const std::string& source, std::map<std::string, toml::source_position>& lines)
      : source_(source), lines_(lines) {}

  [[noreturn]] void fail(const toml::node* at, const std::string& key,
                         const std::string& what) const {
    std::string where = source_;
    if (at != nullptr && at->source().begin.line > 0) {
      where += ":" + std::to_string(at->source().begin.line) + ":" +
               std::to_string(at->source().begin.column);
    }
    throw InvalidInput(where + ": " + key + ": " + what);
  }

  void note(const std::string& key, const toml::node& node) { lines_[key] = node.source().begin; }

  void number(const toml::table& t, const std::string& prefix, const char* name, double& out) {
    const toml::node* n = t.get(name);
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
    const toml::node* n = t.get(name);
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
    const toml::node* n = t.get(name);
    if (n == nullptr) return;
    note(prefix + name, *n);
    if (auto v = n->value<std::string>(); v && n->is_string()) {
      out = *v;
      return;
    }
    fail(n, prefix + name, "expected a string");
  }

  void boolean(const toml::table& t, const std::string& prefix, const char* name, bool& out) {
    const toml::node* n = t.get(name);
    if (n == nullptr) return;
    note(prefix + name, *n);
    if (auto v = n->value<bool>(); v && n->is_boolean()) {
      out = *v;
      return;
    }
    fail(n, prefix + name, "expected true or false");
  }

  void vec2(const toml::table& t, const std::string& prefix, const char* name, Vec2& out) {
    const toml::node* n = t.get(name);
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
    const toml::node* n = t.get(name);
    if (n == nullptr) return nullptr;
    note(prefix + name, *n);
    const toml::table* sub = n->as_table();
    if (sub == nullptr) fail(n, prefix + name, "expected a table");
    return sub;
  }

  const toml::array* tables(const toml::table& t, const std::string& prefix, const char* name) {
    const toml::node* n = t.get(name);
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
  const std::string& source_;
  std::map<std::string, toml::source_position>& lines_;
};

Scenario read_scenario(const toml::table& root, Reader& r) {
  Scenario s = paper_scenario();
  r.only(root, "", {"dt", "math", "arena", "food", "body", "network", "detectors", "conditions",
                    "classify"});
  r.number(root, "", "dt", s.dt);
  std::string math(math_library_name(s.math));
  r.text(root, "", "math", math);
  if (const auto m = parse_math_library(math)) {
    s.math = *m;
  } else {
    r.fail(root.get("math"), "math", "expected \"portable\" or \"libm\"");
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
        r.only(t, p, {"x", "y", "size"});
        for (const char* k : {"x", "y", "size"}) {
          if (t.get(k) == nullptr) r.fail(&(*ps)[i], p + k, "missing (x, y and size are needed)");
        }
        PatchDef patch;
        r.number(t, p, "x", patch.center.x);
        r.number(t, p, "y", patch.center.y);
        r.number(t, p, "size", patch.size);
        r.note(p.substr(0, p.size() - 1), (*ps)[i]);
        s.arena.patches.push_back(patch);
      }
    }
  }
  if (const toml::table* f = r.table(root, "", "food")) {
    r.only(*f, "food.", {"radius_per_sqrt_size", "eat_rate", "consumed_below"});
    r.number(*f, "food.", "radius_per_sqrt_size", s.food.radius_per_sqrt_size);
    r.number(*f, "food.", "eat_rate", s.food.eat_rate);
    r.number(*f, "food.", "consumed_below", s.food.consumed_below);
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
        for (const char* k : {"from", "to", "weight"}) {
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
    r.only(*d, "detectors.", {"stasis", "cycle", "gate"});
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
  }
  if (const toml::table* c = r.table(root, "", "conditions")) {
    r.only(*c, "conditions.", {"injection_amplitude", "random_weight", "noise_amplitude"});
    r.number(*c, "conditions.", "injection_amplitude", s.conditions.injection_amplitude);
    r.number(*c, "conditions.", "random_weight", s.conditions.random_weight);
    r.number(*c, "conditions.", "noise_amplitude", s.conditions.noise_amplitude);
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

Scenario scenario_from_toml(std::string_view text, const std::string& source) {
  guard_toml_text(text, source);
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InvalidInput(source + ":" + std::to_string(e.source().begin.line) + ":" +
                       std::to_string(e.source().begin.column) + ": TOML syntax error: " +
                       std::string(e.description()));
  }
  std::map<std::string, toml::source_position> lines;
  Reader reader(source, lines);
  Scenario s = read_scenario(root, reader);
  try {
    ForagerModel check(s);
  } catch (const InvalidInput& e) {
    // Point at the line of the longest key that the message starts with.
    const std::string message = e.what();
    std::string where = source;
    std::size_t best = 0;
    for (const auto& [key, pos] : lines) {
      if (key.size() > best && message.compare(0, key.size(), key) == 0) {
        best = key.size();
        where = source + ":" + std::to_string(pos.line) + ":" + std::to_string(pos.column);
      }
    }
    throw InvalidInput(where + ": " + message);
  }
  return s;
}

Scenario load_scenario(const std::filesystem::path& path) {
  const std::string text = read_input_file(path.string(), "scenario file", kMaxScenarioBytes);
  return scenario_from_toml(text, path == "-" || path == "/dev/stdin" ? "<stdin>" : path.string());
}

}  // namespace unstuck
