// unstuck._unstuck.fit_detectors, FitReport and FitWarning: the detectors fitted to recordings of
// normal running (include/unstuck/fit.hpp, docs/spec/fitting.md). Recordings are taken as
// numpy.ascontiguousarray(x, dtype=float64) of them (a fit reads them once; a copy costs little
// beside it), with a TypeError or ValueError naming the argument for anything that is not a 2-D
// array of steps × sensors.
#include "fit_binding.hpp"

#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "unstuck/detectors.hpp"
#include "unstuck/error.hpp"
#include "unstuck/fit.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace unstuck::python {
namespace {

using Array = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;

PyObject* fit_warning = nullptr;  // unstuck.FitWarning, a UserWarning

// x as a C-contiguous float64 array of `ndim` dimensions (converted by numpy), or the error
// naming `name`.
Array as_array(nb::handle x, const std::string& name, std::size_t ndim, nb::object& keep) {
  nb::module_ np = nb::module_::import_("numpy");
  try {
    keep = np.attr("ascontiguousarray")(x, "dtype"_a = np.attr("float64"));
  } catch (const nb::python_error& e) {
    throw nb::type_error((name + ": expected an array of numbers, got " +
                          std::string(nb::type_name(x.type()).c_str()))
                             .c_str());
  }
  Array a;
  if (!nb::try_cast(keep, a, /*convert=*/false))
    throw nb::type_error((name + ": expected an array of numbers").c_str());
  if (a.ndim() != ndim) {
    throw nb::value_error((name + ": expected a " + std::to_string(ndim) + "-D array (" +
                           (ndim == 2 ? "steps x sensors" : "one value per step") + "), got " +
                           std::to_string(a.ndim()) + "-D")
                              .c_str());
  }
  return a;
}

nb::dict false_alarms(const FalseAlarms& f) {
  nb::dict d;
  d["flagged"] = f.flagged;
  d["steps"] = f.steps;
  d["rate"] = f.rate;
  d["low"] = f.low;
  d["high"] = f.high;
  return d;
}

nb::dict flag_rates_dict(const FlagRates& r) {
  nb::dict d;
  d["stasis"] = false_alarms(r.stasis);
  d["cycle"] = false_alarms(r.cycle);
  d["recurrence"] = false_alarms(r.recurrence);
  d["any"] = false_alarms(r.any);
  return d;
}

struct PyFitReport {
  FitReport report;
  RecurrenceParams recurrence;
};

nb::tuple fit(nb::handle sensors, nb::handle reward, double dt,
              std::optional<double> detection_time, double false_alarm_rate, double flag_level,
              double holdout, double margin) {
  // One recording or a list (or tuple) of them; rewards None, one array, or one per recording.
  std::vector<nb::handle> items;
  const bool many = nb::isinstance<nb::list>(sensors) || nb::isinstance<nb::tuple>(sensors);
  if (many) {
    for (nb::handle h : sensors) items.push_back(h);
    if (items.empty()) throw nb::value_error("sensors: expected at least one recording, got none");
  } else {
    items.push_back(sensors);
  }
  std::vector<nb::handle> rewards(items.size(), nb::none());
  if (!reward.is_none()) {
    if (many) {
      if (!(nb::isinstance<nb::list>(reward) || nb::isinstance<nb::tuple>(reward)) ||
          nb::len(reward) != items.size())
        throw nb::value_error(("reward: expected None or a list of " +
                               std::to_string(items.size()) +
                               " rewards (an array or None each), one per recording")
                                  .c_str());
      for (std::size_t j = 0; j < items.size(); ++j) rewards[j] = reward[j];
    } else {
      rewards[0] = reward;
    }
  }
  std::vector<nb::object> keep(2 * items.size());
  std::vector<Recording> recordings;
  std::size_t n = 0;
  for (std::size_t j = 0; j < items.size(); ++j) {
    const std::string name = many ? "sensors[" + std::to_string(j) + "]" : "sensors";
    const Array a = as_array(items[j], name, 2, keep[2 * j]);
    if (j == 0) n = a.shape(1);
    if (a.shape(1) != n || n == 0)
      throw nb::value_error((name + ": expected " + std::to_string(n) +
                             " sensors as the first recording has, got " +
                             std::to_string(a.shape(1)))
                                .c_str());
    Recording r{{a.data(), a.shape(0) * a.shape(1)}, {}};
    if (!rewards[j].is_none()) {
      const std::string rname = many ? "reward[" + std::to_string(j) + "]" : "reward";
      const Array b = as_array(rewards[j], rname, 1, keep[2 * j + 1]);
      if (b.shape(0) != a.shape(0))
        throw nb::value_error((rname + ": expected one reward per step (" +
                               std::to_string(a.shape(0)) + "), got " + std::to_string(b.shape(0)))
                                  .c_str());
      r.reward = {b.data(), b.shape(0)};
    }
    recordings.push_back(r);
  }
  if (!detection_time)
    throw nb::type_error(
        "detection_time: expected a time in seconds (how soon a stream that stops changing "
        "must be flagged); the fit has no default for it");
  FitOptions o;
  o.detection_time = *detection_time;
  o.false_alarm_rate = false_alarm_rate;
  o.flag_level = flag_level;
  o.holdout = holdout;
  o.margin = margin;
  FitResult result;
  try {
    nb::gil_scoped_release release;
    result = fit_detectors(recordings, n, dt, o);
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
  if (!result.report.reached) {
    const std::string message = "the fit misses its budget: " + result.report.message;
    if (PyErr_WarnEx(fit_warning, message.c_str(), 1) < 0) throw nb::python_error();
  }
  return nb::make_tuple(result.params, PyFitReport{result.report, result.params.recurrence});
}

using NumpyVector = nb::ndarray<nb::numpy, double, nb::ndim<1>>;

NumpyVector new_vector(std::size_t n, double*& data) {
  auto owner = std::make_unique<double[]>(n);
  data = owner.get();
  nb::capsule capsule(owner.get(), [](void* p) noexcept { delete[] static_cast<double*>(p); });
  owner.release();
  return NumpyVector(data, {n}, capsule);
}

// The three levels after each step of one recording, from fresh detectors with params.
nb::tuple detector_levels(const DetectorParams& params, nb::handle sensors, nb::handle reward) {
  nb::object keep_s, keep_r;
  const Array a = as_array(sensors, "sensors", 2, keep_s);
  const std::size_t steps = a.shape(0), n = a.shape(1);
  if (n == 0) throw nb::value_error("sensors: expected at least 1 sensor, got 0");
  const double* r = nullptr;
  if (!reward.is_none()) {
    const Array b = as_array(reward, "reward", 1, keep_r);
    if (b.shape(0) != steps)
      throw nb::value_error(("reward: expected one reward per step (" + std::to_string(steps) +
                             "), got " + std::to_string(b.shape(0)))
                                .c_str());
    r = b.data();
  }
  double *sigma = nullptr, *c = nullptr, *rr = nullptr;
  NumpyVector vs = new_vector(steps, sigma), vc = new_vector(steps, c), vr = new_vector(steps, rr);
  try {
    nb::gil_scoped_release release;
    StasisDetector stasis(params.stasis, n, params.dt);
    CycleDetector cycle(params.cycle, n, params.dt);
    RecurrenceDetector recurrence(params.recurrence, n, params.dt);
    for (std::size_t k = 0; k < steps; ++k) {
      const std::span<const double> x{a.data() + k * n, n};
      sigma[k] = stasis.observe(x, r ? r[k] : 0.0);
      c[k] = cycle.observe(x);
      rr[k] = recurrence.observe(x);
    }
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
  return nb::make_tuple(vs, vc, vr);
}

}  // namespace

void bind_fit(nb::module_& m) {
  m.def("detector_levels", &detector_levels, "params"_a, "sensors"_a, "reward"_a = nb::none(),
        "The stasis level, the cyclic level and the recurrence level after each step of one\n"
        "recording (steps, n_sensors), from fresh StasisDetector, CycleDetector and\n"
        "RecurrenceDetector with params (fit_detectors' carry the fitted recurrence\n"
        "constants too): three arrays of one value per step.");

  fit_warning = PyErr_NewExceptionWithDoc(
      "unstuck._unstuck.FitWarning",
      "fit_detectors could not reach its false-alarm budget (the message has the figure).",
      PyExc_UserWarning, nullptr);
  m.attr("FitWarning") = nb::handle(fit_warning);

  nb::class_<PyFitReport>(m, "FitReport",
                          "What fit_detectors found: the false-alarm figures on the steps it "
                          "saw and on the held-out ones, and what its rules measured.")
      .def_prop_ro(
          "reached", [](const PyFitReport& r) { return r.report.reached; },
          "Whether every detector reached its target and the held-out rate is within "
          "the budget.")
      .def_prop_ro(
          "message", [](const PyFitReport& r) { return r.report.message; },
          "Which figure missed and by how much ('' when reached).")
      .def_prop_ro("budget", [](const PyFitReport& r) { return r.report.budget; })
      .def_prop_ro(
          "target", [](const PyFitReport& r) { return r.report.target; },
          "Each detector's aim on the training steps: margin * budget / 3.")
      .def_prop_ro(
          "training", [](const PyFitReport& r) { return flag_rates_dict(r.report.training); },
          "{'stasis'|'cycle'|'recurrence'|'any': {'flagged', 'steps', 'rate', 'low', "
          "'high'}} on the fitted steps.")
      .def_prop_ro(
          "held_out", [](const PyFitReport& r) { return flag_rates_dict(r.report.held_out); },
          "The same on the held-out steps; low and high bound the 95 % interval.")
      .def_prop_ro("still_share", [](const PyFitReport& r) { return r.report.still_share; })
      .def_prop_ro("event_interval", [](const PyFitReport& r) { return r.report.event_interval; })
      .def_prop_ro(
          "longest_cycle", [](const PyFitReport& r) { return r.report.longest_cycle; },
          "Longest lap [s] whose similar intervals still raise the cyclic level.")
      .def_prop_ro("chord_noise", [](const PyFitReport& r) { return r.report.chord_noise; })
      .def_prop_ro(
          "recurrence",
          [](const PyFitReport& r) {
            nb::dict d;
            d["slots"] = r.recurrence.slots;
            d["stride"] = r.recurrence.stride;
            d["lag"] = r.recurrence.lag;
            d["tolerance"] = r.recurrence.tolerance;
            d["excursion"] = r.recurrence.excursion;
            d["growth"] = r.recurrence.growth;
            d["decay"] = r.recurrence.decay;
            return d;
          },
          "The fitted recurrence detector's constants (docs/spec/recurrence.md), for the C++ "
          "library and unstuck detect; DetectorBank runs the stasis and cycle detectors.")
      .def("__repr__", [](const PyFitReport& r) {
        const FalseAlarms& a = r.report.held_out.any;
        return "FitReport(reached=" + std::string(r.report.reached ? "True" : "False") +
               ", held_out_rate=" + std::to_string(a.rate) + ", interval=(" +
               std::to_string(a.low) + ", " + std::to_string(a.high) +
               "), budget=" + std::to_string(r.report.budget) + ")";
      });

  m.def("fit_detectors", &fit, "sensors"_a, "reward"_a = nb::none(), nb::kw_only(), "dt"_a,
        "detection_time"_a = nb::none(), "false_alarm_rate"_a = 0.01, "flag_level"_a = 0.5,
        "holdout"_a = 0.3, "margin"_a = 0.5,
        "Fits the detectors to recordings of normal running (docs/spec/fitting.md).\n\n"
        "sensors: an array of shape (steps, n_sensors), or a list of them; reward: None, an\n"
        "array of one value per step, or a list of those per recording. dt: the step [s];\n"
        "detection_time: how soon [s] a stream that stops changing must be flagged (required).\n"
        "Returns (DetectorParams, FitReport): each detector flags at most false_alarm_rate of\n"
        "the steps (level above flag_level), checked on what it does not see: the last\n"
        "round(holdout * m) of m recordings, or the last `holdout` of a single one. Warns\n"
        "FitWarning, with the figure, when it cannot.");
}

}  // namespace unstuck::python
