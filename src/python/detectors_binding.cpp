// The detectors for Python (unstuck._unstuck): DetectorParams, DetectorBank on numpy arrays,
// and the one-agent StasisDetector, CycleDetector and gate_weight. Arrays are taken as they
// are, never converted: float64 (bool for a mask), C-contiguous, of the expected shape, or a
// TypeError / ValueError that names the argument and says what was expected.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "fit_binding.hpp"
#include "gym_binding.hpp"
#include "simulation_binding.hpp"
#include "unstuck/detector_bank.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/error.hpp"
#include "unstuck/limits.hpp"
#include "unstuck/stats.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace unstuck::python {
namespace {

// ---- Arguments ---------------------------------------------------------------------------------

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  return s + (shape.size() == 1 ? ",)" : ")");
}

std::string type_of(nb::handle h) {
  return nb::type_name(h.type()).c_str();
}

// str() of an object.
std::string text_of(nb::handle h) {
  return nb::steal<nb::str>(PyObject_Str(h.ptr())).c_str();
}

// The dtype ("float64", "float32", ">f8", ...) of an array-like object, or "" if it has none.
std::string dtype_name(nb::handle h) {
  if (!nb::hasattr(h, "dtype")) return "";
  return text_of(h.attr("dtype"));
}

// Whether numpy's flag `name` of h is set (true if h has no such flag).
bool flag(nb::handle h, const char* name) {
  if (!nb::hasattr(h, "flags")) return true;
  return nb::cast<bool>(h.attr("flags").attr(name));
}

// An array argument viewed without conversion: T (double or bool), C-contiguous, on the CPU,
// with exactly `shape`. Throws TypeError for something that is not such an array (wrong type or
// dtype) and ValueError for the wrong shape or layout, naming the argument.
template <class T, class Array>
Array array_arg(nb::handle h, const char* name, const std::vector<std::size_t>& shape) {
  const char* dtype = std::is_same_v<std::remove_const_t<T>, bool> ? "bool" : "float64";
  const std::string expected =
      std::string("a C-contiguous numpy array of ") + dtype + " with shape " + shape_text(shape);
  Array array;
  if (!nb::try_cast(h, array, /*convert=*/false)) {
    const std::string got = dtype_name(h);
    if (got.empty())
      throw nb::type_error(
          (std::string(name) + ": expected " + expected + ", got " + type_of(h)).c_str());
    if (got != dtype)
      throw nb::type_error((std::string(name) + ": expected " + expected + ", got dtype " + got +
                            " (convert it explicitly, e.g. numpy.asarray(x, dtype=numpy." + dtype +
                            (std::string(dtype) == "bool" ? "_" : "") + "))")
                               .c_str());
    if (!flag(h, "c_contiguous"))
      throw nb::value_error((std::string(name) + ": expected " + expected +
                             ", got an array that is not C-contiguous (numpy.ascontiguousarray "
                             "makes one)")
                                .c_str());
    if (!std::is_const_v<T> && !flag(h, "writeable"))
      throw nb::value_error(
          (std::string(name) + ": expected a writable array, got a read-only one").c_str());
    throw nb::type_error(
        (std::string(name) + ": expected " + expected + ", got " + type_of(h) + " that is not one")
            .c_str());
  }
  bool same = array.ndim() == shape.size();
  for (std::size_t i = 0; same && i < shape.size(); ++i) same = array.shape(i) == shape[i];
  if (!same) {
    std::vector<std::size_t> got(array.ndim());
    for (std::size_t i = 0; i < got.size(); ++i) got[i] = array.shape(i);
    throw nb::value_error(
        (std::string(name) + ": expected shape " + shape_text(shape) + ", got " + shape_text(got))
            .c_str());
  }
  return array;
}

using InArray = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;
using OutArray = nb::ndarray<double, nb::c_contig, nb::device::cpu>;
using MaskArray = nb::ndarray<const bool, nb::c_contig, nb::device::cpu>;
using NumpyVector = nb::ndarray<nb::numpy, double, nb::ndim<1>>;

// A new float64 numpy array of n values (its memory owned by the array), not initialised: the
// caller writes every value.
NumpyVector new_vector(std::size_t n, double*& data) {
  auto owner = std::make_unique_for_overwrite<double[]>(n);
  data = owner.get();
  nb::capsule capsule(owner.get(), [](void* p) noexcept { delete[] static_cast<double*>(p); });
  owner.release();
  return NumpyVector(data, {n}, capsule);
}

// One agent's sensor sample: a 1-D float64 array of n values, or a list or tuple of n numbers.
std::vector<double> sample_arg(nb::handle h, std::size_t n) {
  if (nb::isinstance<nb::list>(h) || nb::isinstance<nb::tuple>(h)) {
    const std::size_t size = nb::len(h);
    if (size != n)
      throw nb::value_error(
          ("sensors: expected " + std::to_string(n) + " values, got " + std::to_string(size))
              .c_str());
    std::vector<double> values(n);
    for (std::size_t i = 0; i < n; ++i) {
      nb::handle item = h[i];
      if (!nb::isinstance<nb::float_>(item) && !nb::isinstance<nb::int_>(item))
        throw nb::type_error(
            ("sensors[" + std::to_string(i) + "]: expected a number, got " + type_of(item))
                .c_str());
      values[i] = nb::cast<double>(item);
    }
    return values;
  }
  const InArray a = array_arg<const double, InArray>(h, "sensors", {n});
  return std::vector<double>(a.data(), a.data() + n);
}

// ---- Parameters --------------------------------------------------------------------------------

// The constants of DetectorParams in Python, in the order of its repr and its pickled tuple.
// lambda_ is the scenario's detectors.gate.lambda (lambda is a Python keyword); lam, its old
// name, is an alias.
constexpr std::array<const char*, 11> kParamNames = {
    "dt", "k1", "k2", "tau_s", "alpha_tau", "k3", "k4", "window", "w_max", "tau_sigma", "lambda_"};
using ParamValues = std::array<double, 11>;

ParamValues param_values(const DetectorParams& p) {
  return {p.dt,       p.stasis.k1,    p.stasis.k2,  p.stasis.tau_s,   p.cycle.alpha_tau, p.cycle.k3,
          p.cycle.k4, p.cycle.window, p.gate.w_max, p.gate.tau_sigma, p.gate.lambda};
}

// "lambda: ..." from GateParams::validate() is "lambda_: ..." in Python.
[[noreturn]] void rethrow_params(const InvalidInput& e) {
  std::string message = e.what();
  if (message.rfind("lambda:", 0) == 0) message = "lambda_" + message.substr(6);
  throw nb::value_error(message.c_str());
}

DetectorParams make_params(const ParamValues& v) {
  DetectorParams p;
  p.dt = v[0];
  p.stasis = {v[1], v[2], v[3]};
  p.cycle = {v[4], v[5], v[6], v[7]};
  p.gate = {v[8], v[9], v[10]};
  try {
    p.stasis.validate(p.dt);
    p.cycle.validate(p.dt);
    p.gate.validate();
  } catch (const InvalidInput& e) {
    rethrow_params(e);
  }
  return p;
}

// A constant's value: a real number (float, int, numpy's), not a bool or a str.
double param_arg(nb::handle h, const std::string& name) {
  if (nb::isinstance<nb::bool_>(h) || nb::isinstance<nb::str>(h) || nb::isinstance<nb::bytes>(h))
    throw nb::type_error((name + ": expected a real number, got " + type_of(h)).c_str());
  const double x = PyFloat_AsDouble(h.ptr());
  if (x == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    throw nb::type_error((name + ": expected a real number, got " + type_of(h)).c_str());
  }
  return x;
}

// base with the constants named in kwargs changed (every key checked: an unknown one is a
// TypeError naming it; lam and lambda_ are one constant, given once). `what` names the caller.
DetectorParams params_with(const DetectorParams& base, const nb::args& args,
                           const nb::kwargs& kwargs, const char* what) {
  if (args.size() != 0)
    throw nb::type_error((std::string(what) + ": takes keyword arguments only (dt=..., k1=..., "
                          "...), got " + std::to_string(args.size()) + " positional")
                             .c_str());
  ParamValues v = param_values(base);
  bool lambda_given = false;
  for (auto [key, value] : kwargs) {
    std::string name = nb::cast<std::string>(nb::str(key));
    if (name == "lam") {
      if (lambda_given)
        throw nb::type_error((std::string(what) + ": lambda_ and its alias lam given both").c_str());
      name = "lambda_";
    }
    std::size_t i = 0;
    while (i < kParamNames.size() && name != kParamNames[i]) ++i;
    if (i == kParamNames.size()) {
      std::string names;
      for (const char* n : kParamNames) names += std::string(names.empty() ? "" : ", ") + n;
      throw nb::type_error((std::string(what) + ": unknown constant '" + name + "' (expected " +
                            names + ", or lam for lambda_)")
                               .c_str());
    }
    if (i == 10) {
      if (lambda_given)
        throw nb::type_error((std::string(what) + ": lambda_ and its alias lam given both").c_str());
      lambda_given = true;
    }
    v[i] = param_arg(value, name);
  }
  return make_params(v);
}

std::string repr_double(double x) {
  return nb::repr(nb::float_(x)).c_str();
}

std::string params_repr(const DetectorParams& p) {
  const ParamValues v = param_values(p);
  std::string out = "DetectorParams(";
  for (std::size_t i = 0; i < v.size(); ++i)
    out += std::string(i ? ", " : "") + kParamNames[i] + "=" + repr_double(v[i]);
  return out + ")";
}

using ParamsTuple = std::tuple<double, double, double, double, double, double, double, double,
                               double, double, double>;

ParamsTuple params_tuple(const DetectorParams& p) {
  const ParamValues v = param_values(p);
  return {v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10]};
}

// The signature of DetectorParams(...) and replace(...), with the C++ defaults (help(),
// inspect.signature and the stub show them).
std::string params_signature(const char* def) {
  const ParamValues d = param_values(DetectorParams{});
  std::string sig = std::string("def ") + def + "(self, *";
  for (std::size_t i = 0; i < d.size(); ++i) {
    sig += std::string(", ") + kParamNames[i] + ": float";
    if (std::string(def) == "__init__") sig += " = " + repr_double(d[i]);
    else sig += " = ...";
  }
  return sig + ", lam: float = ...) -> " + (std::string(def) == "__init__" ? "None" : "DetectorParams");
}

// ---- Pickled states ----------------------------------------------------------------------------

// DetectorParams as pickled: the 11 constants Python sees, then the recurrence detector's 7,
// which Python does not show but a fit sets (a pickle of fitted constants keeps them).
nb::tuple params_state(const DetectorParams& p) {
  const RecurrenceParams& r = p.recurrence;
  return nb::make_tuple(params_tuple(p), nb::make_tuple(r.slots, r.stride, r.lag, r.tolerance,
                                                        r.excursion, r.growth, r.decay));
}

DetectorParams params_from_state(nb::handle h) {
  const nb::tuple t = nb::cast<nb::tuple>(h);
  // An 11-tuple is what a pickle made before the recurrence constants were kept holds.
  const bool flat = t.size() == 11;
  if (!flat && t.size() != 2)
    throw nb::value_error("DetectorParams.__setstate__: expected the tuple __getstate__ gives");
  const auto [dt, k1, k2, tau_s, alpha_tau, k3, k4, window, w_max, tau_sigma, lam] =
      nb::cast<ParamsTuple>(flat ? nb::handle(t) : t[0]);
  DetectorParams p =
      make_params({dt, k1, k2, tau_s, alpha_tau, k3, k4, window, w_max, tau_sigma, lam});
  if (!flat) {
    const auto [slots, stride, lag, tolerance, excursion, growth, decay] =
        nb::cast<std::tuple<long long, long long, double, double, double, double, double>>(t[1]);
    p.recurrence = {slots, stride, lag, tolerance, excursion, growth, decay};
    try {
      p.recurrence.validate_constants();
    } catch (const InvalidInput& e) {
      throw nb::value_error(e.what());
    }
  }
  return p;
}

// A detector state as a dict of its fields (the detectors' field lists), and back.
nb::object field_to_python(double v) { return nb::float_(v); }
nb::object field_to_python(std::int64_t v) { return nb::int_(v); }
template <class T>
nb::object field_to_python(const std::vector<T>& v) {
  return nb::cast(v);
}
void field_from_python(nb::handle h, double& out) { out = nb::cast<double>(h); }
void field_from_python(nb::handle h, std::int64_t& out) { out = nb::cast<std::int64_t>(h); }
template <class T>
void field_from_python(nb::handle h, std::vector<T>& out) {
  out = nb::cast<std::vector<T>>(h);
}

#define UNSTUCK_FIELD_TO_PY(type, name, init, state, dict) dict[#name] = field_to_python(state.name);
#define UNSTUCK_FIELD_FROM_PY(type, name, init, state, dict)               \
  if (!dict.contains(#name))                                               \
    throw nb::value_error("__setstate__: the state has no field '" #name "'"); \
  field_from_python(dict[#name], state.name);

nb::dict stasis_to_python(const StasisState& s) {
  nb::dict d;
  UNSTUCK_STASIS_FIELDS(UNSTUCK_FIELD_TO_PY, s, d)
  return d;
}
nb::dict cycle_to_python(const CycleState& c) {
  nb::dict d;
  UNSTUCK_CYCLE_FIELDS(UNSTUCK_FIELD_TO_PY, c, d)
  return d;
}
StasisState stasis_from_python(nb::handle h) {
  const nb::dict d = nb::cast<nb::dict>(h);
  StasisState s;
  UNSTUCK_STASIS_FIELDS(UNSTUCK_FIELD_FROM_PY, s, d)
  return s;
}
CycleState cycle_from_python(nb::handle h) {
  const nb::dict d = nb::cast<nb::dict>(h);
  CycleState c;
  UNSTUCK_CYCLE_FIELDS(UNSTUCK_FIELD_FROM_PY, c, d)
  return c;
}

#undef UNSTUCK_FIELD_TO_PY
#undef UNSTUCK_FIELD_FROM_PY

// A restore's InvalidInput ("stasis.sigma: expected ...") as the ValueError Python expects.
template <class F>
void restoring(F&& restore) {
  try {
    restore();
  } catch (const InvalidInput& e) {
    throw nb::value_error((std::string("__setstate__: ") + e.what()).c_str());
  }
}

// ---- The bank ----------------------------------------------------------------------------------

// A DetectorBank with a lock: observe() runs without the GIL, so two Python threads could call
// it on one bank at once.
struct Bank {
  Bank(std::size_t agents, std::size_t sensors, const DetectorParams& p)
      : bank(p, agents, sensors) {}
  // A copy of another bank's detectors, state included (copy.copy, copy.deepcopy); the lock is
  // its own.
  explicit Bank(const DetectorBank& other) : bank(other) {}
  DetectorBank bank;
  std::mutex mutex;
};


// A count argument: a Python int (or numpy integer; not a bool), as a long long.
long long count_arg(nb::handle h, const char* name) {
  if (nb::isinstance<nb::bool_>(h) || !nb::hasattr(h, "__index__") || nb::isinstance<nb::float_>(h))
    throw nb::type_error((std::string(name) + ": expected an int, got " + type_of(h)).c_str());
  const long long n = PyLong_AsLongLong(nb::steal(PyNumber_Index(h.ptr())).ptr());
  if (n == -1 && PyErr_Occurred()) {
    PyErr_Clear();
    throw nb::value_error((std::string(name) + ": expected an int below 2**63, got " +
                           text_of(h)).c_str());
  }
  return n;
}

// params: None (the defaults) or a DetectorParams.
DetectorParams params_arg(nb::handle h) {
  if (h.is_none()) return DetectorParams{};
  DetectorParams* p = nullptr;
  if (!nb::try_cast(h, p, /*convert=*/false) || p == nullptr)
    throw nb::type_error(
        ("params: expected an unstuck.DetectorParams or None, got " + type_of(h)).c_str());
  return *p;
}

void make_bank(Bank* self, long long agents, long long sensors, const DetectorParams& params) {
  if (agents < 1)
    throw nb::value_error(
        ("n_agents: expected at least 1 agent, got " + std::to_string(agents)).c_str());
  if (sensors < 1)
    throw nb::value_error(
        ("n_sensors: expected at least 1 sensor, got " + std::to_string(sensors)).c_str());
  // The shared limits (unstuck/limits.hpp): beyond them the bank cannot be allocated.
  if (agents > limits::kMaxLanes)
    throw nb::value_error(("n_agents: expected at most " + std::to_string(limits::kMaxLanes) +
                           " agents, got " + std::to_string(agents))
                              .c_str());
  if (sensors > limits::kMaxBankSensors / agents)
    throw nb::value_error(("n_agents * n_sensors: expected at most " +
                           std::to_string(limits::kMaxBankSensors) + " sensors in all, got " +
                           std::to_string(agents) + " * " + std::to_string(sensors))
                              .c_str());
  try {
    new (self) Bank(static_cast<std::size_t>(agents), static_cast<std::size_t>(sensors), params);
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
}

nb::tuple observe(Bank& self, nb::handle sensors_arg, nb::handle reward_arg, nb::handle out) {
  const std::size_t n = self.bank.agents(), m = self.bank.sensors();
  const InArray sensors = array_arg<const double, InArray>(sensors_arg, "sensors", {n, m});
  const InArray reward = array_arg<const double, InArray>(reward_arg, "reward", {n});
  double *stasis = nullptr, *cyclic = nullptr, *gate = nullptr;
  nb::object results[3];
  if (out.is_none()) {
    results[0] = nb::cast(new_vector(n, stasis));
    results[1] = nb::cast(new_vector(n, cyclic));
    results[2] = nb::cast(new_vector(n, gate));
  } else {
    if (!nb::isinstance<nb::tuple>(out) || nb::len(out) != 3)
      throw nb::type_error(
          ("out: expected a tuple of 3 arrays (stasis, cyclic, gate), got " + type_of(out))
              .c_str());
    const char* names[3] = {"out[0]", "out[1]", "out[2]"};
    double** data[3] = {&stasis, &cyclic, &gate};
    for (int i = 0; i < 3; ++i) {
      nb::handle h = out[i];
      OutArray a = array_arg<double, OutArray>(h, names[i], {n});
      *data[i] = a.data();
      results[i] = nb::borrow(h);
    }
    if (stasis == cyclic || stasis == gate || cyclic == gate)
      throw nb::value_error("out: expected three distinct arrays");
  }
  try {
    nb::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(self.mutex);
    self.bank.observe(sensors.data(), reward.data(), stasis, cyclic, gate);
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
  return nb::make_tuple(results[0], results[1], results[2]);
}

void reset(Bank& self, nb::handle mask_arg) {
  if (mask_arg.is_none()) {
    nb::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(self.mutex);
    self.bank.reset(nullptr);
    return;
  }
  const MaskArray mask = array_arg<const bool, MaskArray>(mask_arg, "mask", {self.bank.agents()});
  nb::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(self.mutex);
  self.bank.reset(mask.data());
}

// Copies of one state row per agent, as a new array.
template <class Get>
NumpyVector levels(const Bank& self, Get get) {
  double* data = nullptr;
  NumpyVector v = new_vector(self.bank.agents(), data);
  for (std::size_t a = 0; a < self.bank.agents(); ++a) data[a] = get(a);
  return v;
}

// ---- One agent ---------------------------------------------------------------------------------

struct Stasis {
  Stasis(std::size_t n, const DetectorParams& p) : params(p), detector(p.stasis, n, p.dt) {}
  DetectorParams params;
  StasisDetector detector;
};

struct Cycle {
  Cycle(std::size_t n, const DetectorParams& p) : params(p), detector(p.cycle, n, p.dt) {}
  DetectorParams params;
  CycleDetector detector;
};

std::size_t sensor_count(long long n) {
  if (n < 1)
    throw nb::value_error(
        ("n_sensors: expected at least 1 sensor, got " + std::to_string(n)).c_str());
  return static_cast<std::size_t>(n);
}

double finite_arg(double x, const char* name) {
  if (!std::isfinite(x))
    throw nb::value_error(
        (std::string(name) + ": expected a finite value, got " + repr_double(x)).c_str());
  return x;
}

}  // namespace
}  // namespace unstuck::python

using namespace unstuck;
using namespace unstuck::python;

NB_MODULE(_unstuck, m) {
  m.doc() = "The stasis detector, the cycle detector and the gate of unstuck, from its C++ core.";

  static const std::string init_sig = params_signature("__init__");
  static const std::string replace_sig = params_signature("replace");
  static const std::string dunder_replace_sig = params_signature("__replace__");
  nb::class_<DetectorParams>(
      m, "DetectorParams",
      "Constants of the stasis detector, the cycle detector and the gate (immutable).\n\n"
      "Every field is keyword-only and optional; the defaults are the C++ library's (the\n"
      "forager's, docs/calibration.md). Rates are per unit of time and dt is the duration of\n"
      "one sample in the same unit, so the detectors work on any clock (seconds, env steps).\n"
      "A value that is not a real number raises TypeError naming the field, an invalid one\n"
      "ValueError. The names are the scenario's (detectors.stasis.k1, ..., detectors.gate.lambda\n"
      "as lambda_); lam is the old name of lambda_, still accepted. replace(**changes) (and\n"
      "copy.replace) gives a copy with some changed; it pickles and copies.\n\n"
      "dt: duration of one sample (> 0).\n"
      "k1: decay rate of the stasis level while the sensors change (>= 0).\n"
      "k2: growth rate of the stasis level while they do not (>= 0).\n"
      "tau_s: sensor-change threshold, in sensor units per unit of time (>= 0).\n"
      "alpha_tau: adaptation rate of the cycle detector's event thresholds (0 <= alpha_tau*dt "
      "<= 1).\n"
      "k3: decay rate of the cyclic level (>= 0).\n"
      "k4: increase of the cyclic level per similar interval (>= 0).\n"
      "window: largest difference of successive event intervals that counts as similar (> 0).\n"
      "w_max: largest gate value (>= 0).\n"
      "tau_sigma: stasis level at which stasis starts opening the gate, in [0, 1).\n"
      "lambda_ (or lam): exponent of the gate's power law (> 0).")
      .def(
          "__init__",
          [](DetectorParams* self, const nb::args& args, const nb::kwargs& kwargs) {
            new (self) DetectorParams(params_with(DetectorParams{}, args, kwargs, "DetectorParams"));
          },
          nb::sig(init_sig.c_str()))
      .def(
          "replace",
          [](const DetectorParams& p, const nb::args& args, const nb::kwargs& kwargs) {
            return params_with(p, args, kwargs, "replace");
          },
          nb::sig(replace_sig.c_str()),
          "A copy with the constants given changed (the same names and checks as the "
          "constructor).")
      .def(
          "__replace__",
          [](const DetectorParams& p, const nb::args& args, const nb::kwargs& kwargs) {
            return params_with(p, args, kwargs, "replace");
          },
          nb::sig(dunder_replace_sig.c_str()),
          "copy.replace(params, **changes) (Python >= 3.13): as replace().")
      .def_prop_ro("dt", [](const DetectorParams& p) { return p.dt; })
      .def_prop_ro("k1", [](const DetectorParams& p) { return p.stasis.k1; })
      .def_prop_ro("k2", [](const DetectorParams& p) { return p.stasis.k2; })
      .def_prop_ro("tau_s", [](const DetectorParams& p) { return p.stasis.tau_s; })
      .def_prop_ro("alpha_tau", [](const DetectorParams& p) { return p.cycle.alpha_tau; })
      .def_prop_ro("k3", [](const DetectorParams& p) { return p.cycle.k3; })
      .def_prop_ro("k4", [](const DetectorParams& p) { return p.cycle.k4; })
      .def_prop_ro("window", [](const DetectorParams& p) { return p.cycle.window; })
      .def_prop_ro("w_max", [](const DetectorParams& p) { return p.gate.w_max; })
      .def_prop_ro("tau_sigma", [](const DetectorParams& p) { return p.gate.tau_sigma; })
      .def_prop_ro(
          "lambda_", [](const DetectorParams& p) { return p.gate.lambda; },
          "The gate's exponent, the scenario's detectors.gate.lambda.")
      .def_prop_ro(
          "lam", [](const DetectorParams& p) { return p.gate.lambda; },
          "The old name of lambda_.")
      .def("__repr__", &params_repr)
      .def(
          "__eq__", [](const DetectorParams& a, const DetectorParams& b) { return a == b; },
          nb::is_operator())
      .def("__hash__", [](const DetectorParams& p) { return nb::hash(nb::cast(params_tuple(p))); })
      .def("__copy__", [](const DetectorParams& p) { return p; })
      .def("__deepcopy__", [](const DetectorParams& p, nb::handle) { return p; }, "memo"_a)
      .def("__getstate__", &params_state)
      .def("__setstate__", [](DetectorParams& p, nb::handle t) {
        new (&p) DetectorParams(params_from_state(t));
      });

  nb::class_<Bank>(
      m, "DetectorBank",
      "The detectors and the gate for n_agents independent agents of n_sensors sensors each.\n\n"
      "Each agent's row gives exactly the bits of a StasisDetector, a CycleDetector and\n"
      "gate_weight() fed the same stream (and of `unstuck detect`). The update runs in C++,\n"
      "vectorised over agents, without the GIL.")
      .def(
          "__init__",
          [](Bank* self, nb::handle n_agents, nb::handle n_sensors, nb::handle params) {
            make_bank(self, count_arg(n_agents, "n_agents"), count_arg(n_sensors, "n_sensors"),
                      params_arg(params));
          },
          "n_agents"_a.none(), "n_sensors"_a.none(), "params"_a.none() = nb::none(),
          nb::sig("def __init__(self, n_agents: int, n_sensors: int, params: DetectorParams | "
                  "None = None) -> None"),
          "params: DetectorParams (default: DetectorParams()).")
      .def("observe", &observe, "sensors"_a.none(), "reward"_a.none(), nb::kw_only(),
           "out"_a.none() = nb::none(),
           nb::sig("def observe(self, sensors: numpy.typing.NDArray[numpy.float64], reward: "
                   "numpy.typing.NDArray[numpy.float64], *, out: tuple[numpy.typing.NDArray["
                   "numpy.float64], numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray["
                   "numpy.float64]] | None = None) -> tuple[numpy.typing.NDArray[numpy.float64], "
                   "numpy.typing.NDArray[numpy.float64], numpy.typing.NDArray[numpy.float64]]"),
           "Feeds every agent its next sample; returns (stasis, cyclic, gate) after the update.\n\n"
           "sensors: float64 array of shape (n_agents, n_sensors), C-contiguous.\n"
           "reward: float64 array of shape (n_agents,); any non-zero reward resets that agent's\n"
           "    stasis level.\n"
           "out: optional tuple of three distinct, writable, C-contiguous float64 arrays of\n"
           "    shape (n_agents,) to write the results into (no allocation); returned as given.\n"
           "    Without it the results are three new arrays.\n\n"
           "Arrays of another dtype or layout are refused (TypeError / ValueError), never\n"
           "converted; a value that is not finite raises ValueError naming it, e.g.\n"
           "'sensors[4, 2]: expected a finite value, got nan', and leaves the state unchanged.")
      .def("reset", &reset, "mask"_a.none() = nb::none(),
           nb::sig("def reset(self, mask: numpy.typing.NDArray[numpy.bool_] | None = None) -> "
                   "None"),
           "Returns agents to their initial state (no sample seen): all of them, or those where\n"
           "mask (a bool array of shape (n_agents,)) is True.")
      .def_prop_ro("n_agents", [](const Bank& b) { return b.bank.agents(); })
      .def_prop_ro("n_sensors", [](const Bank& b) { return b.bank.sensors(); })
      .def_prop_ro("params", [](const Bank& b) { return b.bank.params(); })
      .def_prop_ro(
          "kernel", [](const Bank& b) { return std::string(b.bank.kernel_name()); },
          "The code observe() runs on this CPU: 'avx512' (8 agents a vector), 'avx2' (4) or\n"
          "'baseline' (the portable copy, 8 a vector, for the baseline instruction set). Every\n"
          "code gives the same bits.")
      .def_prop_ro(
          "stasis",
          [](const Bank& b) {
            return levels(b, [&](std::size_t a) { return b.bank.stasis_level(a); });
          },
          nb::rv_policy::automatic, "Each agent's stasis level now (a new array).")
      .def_prop_ro(
          "cyclic",
          [](const Bank& b) {
            return levels(b, [&](std::size_t a) { return b.bank.cyclic_level(a); });
          },
          nb::rv_policy::automatic, "Each agent's cyclic level now (a new array).")
      .def_prop_ro(
          "samples",
          [](const Bank& b) {
            return levels(b, [&](std::size_t a) { return static_cast<double>(b.bank.samples(a)); });
          },
          nb::rv_policy::automatic,
          "Samples each agent has observed since its last reset (a new float64 array).")
      .def(
          "__copy__",
          [](Bank& b) {
            std::lock_guard<std::mutex> lock(b.mutex);
            return std::make_unique<Bank>(b.bank);
          },
          "A copy with the same state: it continues as this bank would, bit for bit.")
      .def(
          "__deepcopy__",
          [](Bank& b, nb::handle) {
            std::lock_guard<std::mutex> lock(b.mutex);
            return std::make_unique<Bank>(b.bank);
          },
          "memo"_a.none(), "As __copy__ (the bank holds no Python objects).")
      .def(
          "__getstate__",
          [](Bank& b) {
            std::lock_guard<std::mutex> lock(b.mutex);
            nb::list agents;
            for (std::size_t a = 0; a < b.bank.agents(); ++a)
              agents.append(nb::make_tuple(stasis_to_python(b.bank.stasis_state(a)),
                                           cycle_to_python(b.bank.cycle_state(a))));
            return nb::make_tuple(params_state(b.bank.params()), b.bank.agents(),
                                  b.bank.sensors(), agents);
          },
          "The constants, the shape and every agent's state: a bank unpickled continues as\n"
          "this one would, bit for bit (on whichever code the loading machine runs).")
      .def("__setstate__",
           [](Bank& self, const nb::tuple& t) {
             if (t.size() != 4)
               throw nb::value_error("DetectorBank.__setstate__: expected the tuple __getstate__ gives");
             const nb::list agents = nb::cast<nb::list>(t[3]);
             make_bank(&self, nb::cast<long long>(t[1]), nb::cast<long long>(t[2]),
                       params_from_state(t[0]));
             if (agents.size() != self.bank.agents())
               throw nb::value_error("DetectorBank.__setstate__: one state per agent expected");
             for (std::size_t a = 0; a < agents.size(); ++a) {
               const nb::tuple st = nb::cast<nb::tuple>(agents[a]);
               restoring([&] {
                 self.bank.restore(a, stasis_from_python(st[0]), cycle_from_python(st[1]));
               });
             }
           })
      .def("__repr__", [](const Bank& b) {
        return "DetectorBank(n_agents=" + std::to_string(b.bank.agents()) +
               ", n_sensors=" + std::to_string(b.bank.sensors()) +
               ", params=" + params_repr(b.bank.params()) + ")";
      });

  nb::class_<Stasis>(m, "StasisDetector",
                     "Stasis level of one agent in [0, 1]: grows while its sensors are unchanging "
                     "and no reward comes (uses dt, k1, k2, tau_s of params).")
      .def(
          "__init__",
          [](Stasis* self, nb::handle n_sensors, nb::handle params) {
            new (self) Stasis(sensor_count(count_arg(n_sensors, "n_sensors")), params_arg(params));
          },
          "n_sensors"_a.none(), "params"_a.none() = nb::none(),
          nb::sig("def __init__(self, n_sensors: int, params: DetectorParams | None = None) -> "
                  "None"))
      .def(
          "observe",
          [](Stasis& s, nb::handle sensors, nb::handle reward_arg) {
            const std::vector<double> sample = sample_arg(sensors, s.detector.sensors());
            const double reward = finite_arg(param_arg(reward_arg, "reward"), "reward");
            try {
              return s.detector.observe(sample, reward);
            } catch (const InvalidInput& e) {
              throw nb::value_error(e.what());
            }
          },
          "sensors"_a.none(), "reward"_a.none(),
          nb::sig("def observe(self, sensors: numpy.typing.NDArray[numpy.float64] | "
                  "collections.abc.Sequence[float], reward: float) -> float"),
          "Feeds the next sample (a float64 array of n_sensors values, or a list or tuple of\n"
          "numbers) and its reward; returns the stasis level after the update.")
      .def(
          "reset",
          [](Stasis& s) {
            s.detector = StasisDetector(s.params.stasis, s.detector.sensors(), s.params.dt);
          },
          "Returns to the initial state (no sample seen).")
      .def_prop_ro("level", [](const Stasis& s) { return s.detector.level(); })
      .def_prop_ro(
          "last_rate", [](const Stasis& s) { return s.detector.last_rate(); },
          "Mean absolute rate of change of the last sample (0 before the second).")
      .def_prop_ro("n_sensors", [](const Stasis& s) { return s.detector.sensors(); })
      .def_prop_ro("params", [](const Stasis& s) { return s.params; })
      .def("__copy__", [](const Stasis& s) { return s; },
           "A copy with the same state: it continues as this detector would, bit for bit.")
      .def("__deepcopy__", [](const Stasis& s, nb::handle) { return s; }, "memo"_a.none(),
           "As __copy__.")
      .def(
          "__getstate__",
          [](const Stasis& s) {
            return nb::make_tuple(params_state(s.params), s.detector.sensors(),
                                  stasis_to_python(s.detector.state()));
          },
          "The constants, the sensors and the state: unpickled, it continues bit for bit.")
      .def("__setstate__", [](Stasis& self, const nb::tuple& t) {
        if (t.size() != 3)
          throw nb::value_error("StasisDetector.__setstate__: expected the tuple __getstate__ gives");
        new (&self) Stasis(sensor_count(nb::cast<long long>(t[1])), params_from_state(t[0]));
        restoring([&] { self.detector.restore(stasis_from_python(t[2])); });
      });

  nb::class_<Cycle>(m, "CycleDetector",
                    "Cyclic level of one agent in [0, 1]: grows when sensor events (upward "
                    "crossings of adaptive thresholds) recur at near-constant intervals (uses dt, "
                    "alpha_tau, k3, k4, window of params).")
      .def(
          "__init__",
          [](Cycle* self, nb::handle n_sensors, nb::handle params) {
            new (self) Cycle(sensor_count(count_arg(n_sensors, "n_sensors")), params_arg(params));
          },
          "n_sensors"_a.none(), "params"_a.none() = nb::none(),
          nb::sig("def __init__(self, n_sensors: int, params: DetectorParams | None = None) -> "
                  "None"))
      .def(
          "observe",
          [](Cycle& c, nb::handle sensors) {
            const std::vector<double> sample = sample_arg(sensors, c.detector.sensors());
            try {
              return c.detector.observe(sample);
            } catch (const InvalidInput& e) {
              throw nb::value_error(e.what());
            }
          },
          "sensors"_a.none(),
          nb::sig("def observe(self, sensors: numpy.typing.NDArray[numpy.float64] | "
                  "collections.abc.Sequence[float]) -> float"),
          "Feeds the next sample (as StasisDetector.observe); returns the cyclic level after it.")
      .def(
          "reset",
          [](Cycle& c) {
            c.detector = CycleDetector(c.params.cycle, c.detector.sensors(), c.params.dt);
          },
          "Returns to the initial state (no sample seen).")
      .def_prop_ro("level", [](const Cycle& c) { return c.detector.level(); })
      .def_prop_ro(
          "last_hits", [](const Cycle& c) { return c.detector.last_hits(); },
          "Similar-interval events of the last sample.")
      .def_prop_ro(
          "samples", [](const Cycle& c) { return c.detector.samples(); },
          "Samples observed so far.")
      .def_prop_ro(
          "thresholds",
          [](const Cycle& c) {
            double* data = nullptr;
            NumpyVector v = new_vector(c.detector.sensors(), data);
            for (std::size_t i = 0; i < c.detector.sensors(); ++i)
              data[i] = c.detector.threshold(i);
            return v;
          },
          nb::rv_policy::automatic, "Each sensor's adaptive event threshold (a new array).")
      .def_prop_ro("n_sensors", [](const Cycle& c) { return c.detector.sensors(); })
      .def_prop_ro("params", [](const Cycle& c) { return c.params; })
      .def("__copy__", [](const Cycle& c) { return c; },
           "A copy with the same state: it continues as this detector would, bit for bit.")
      .def("__deepcopy__", [](const Cycle& c, nb::handle) { return c; }, "memo"_a.none(),
           "As __copy__.")
      .def(
          "__getstate__",
          [](const Cycle& c) {
            return nb::make_tuple(params_state(c.params), c.detector.sensors(),
                                  cycle_to_python(c.detector.state()));
          },
          "The constants, the sensors and the state: unpickled, it continues bit for bit.")
      .def("__setstate__", [](Cycle& self, const nb::tuple& t) {
        if (t.size() != 3)
          throw nb::value_error("CycleDetector.__setstate__: expected the tuple __getstate__ gives");
        new (&self) Cycle(sensor_count(nb::cast<long long>(t[1])), params_from_state(t[0]));
        restoring([&] { self.detector.restore(cycle_from_python(t[2])); });
      });

  m.def(
      "gate_weight",
      [](nb::handle params_h, nb::handle sigma_h, nb::handle c_h) {
        if (params_h.is_none())
          throw nb::type_error("params: expected an unstuck.DetectorParams, got NoneType");
        const DetectorParams params = params_arg(params_h);
        const double sigma = param_arg(sigma_h, "sigma"), c = param_arg(c_h, "c");
        for (auto [x, name] : {std::pair{sigma, "sigma"}, std::pair{c, "c"}}) {
          if (!(x >= 0.0 && x <= 1.0))
            throw nb::value_error(
                (std::string(name) + ": expected a value in [0, 1], got " + repr_double(x))
                    .c_str());
        }
        return gate_weight(params.gate, sigma, c);
      },
      "params"_a.none(), "sigma"_a.none(), "c"_a.none(),
      nb::sig("def gate_weight(params: DetectorParams, sigma: float, c: float) -> float"),
      "The gate for stasis level sigma and cyclic level c (both in [0, 1]):\n"
      "w_max * min(1, base)**lam, base = c, plus (sigma - tau_sigma) / (1 - tau_sigma) once\n"
      "sigma >= tau_sigma.");

  // The core's Welch test (what results.json's comparisons report), for tools that test tables
  // of their own (tools/calibration.py).
  m.def(
      "_welch_t_test",
      [](long long n_a, double mean_a, double sd_a, long long n_b, double mean_b,
         double sd_b) -> std::optional<std::tuple<double, double, double>> {
        const std::optional<WelchResult> r =
            welch_t_test(Summary{n_a, mean_a, sd_a}, Summary{n_b, mean_b, sd_b});
        if (!r) return std::nullopt;
        return std::tuple{r->t, r->df, r->p};
      },
      "n_a"_a, "mean_a"_a, "sd_a"_a, "n_b"_a, "mean_b"_a, "sd_b"_a,
      "Welch's t-test of two samples given by count, mean and sample sd: (t, df, two-sided p),\n"
      "or None if either has fewer than 2 values or both have zero variance.");

  bind_simulation(m);
  bind_gym(m);
  bind_fit(m);
}
