// The forager's scenarios, trials and experiment for Python: unstuck.Scenario (paper, load, set:
// the command line's scenario files and --set, src/app/scenario_toml.cpp), unstuck.run (one
// trial with its trace, as `unstuck run --trace`) and the extension's _reproduce (the experiment,
// as results.json of `unstuck reproduce`, written by src/app/results_json.cpp); the Python side
// (python/unstuck/simulation.py) wraps _reproduce's JSON text as a dict.
#include "simulation_binding.hpp"

#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <future>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "benchmark_json.hpp"
#include "benchmark_setup.hpp"
#include "evaluation_json.hpp"
#include "experiment_options.hpp"
#include "results_json.hpp"
#include "scenario_toml.hpp"
#include "trace_columns.hpp"
#include "unstuck/arena_families.hpp"
#include "unstuck/benchmark.hpp"
#include "unstuck/conditions.hpp"
#include "unstuck/error.hpp"
#include "unstuck/evaluation.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/limits.hpp"
#include "unstuck/trial.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace unstuck::python {
namespace {

// A scenario with where it came from: the built-in paper scenario or a file, and the settings
// applied to it since, in order (so that a command line can say how to make it again).
struct PyScenario {
  Scenario scenario;
  std::string source;  // "" for the built-in scenario, else the file's path
  std::vector<std::string> settings;
  std::string family;  // a generated arena's family ("" for none) and seed
  std::uint64_t arena_seed = 0;
};

std::string type_name_of(nb::handle h) {
  return nb::type_name(h.type()).c_str();
}

// A str argument, or a TypeError naming it.
std::string text_arg(nb::handle h, const char* name) {
  if (!nb::isinstance<nb::str>(h))
    throw nb::type_error((std::string(name) + ": expected a str, got " + type_name_of(h)).c_str());
  return nb::cast<std::string>(h);
}

// A seed argument: an int in [0, 2**64), or a TypeError / ValueError naming it.
std::uint64_t seed_arg(nb::handle h, const char* name) {
  if (nb::isinstance<nb::bool_>(h) || nb::isinstance<nb::float_>(h) || !nb::hasattr(h, "__index__"))
    throw nb::type_error(
        (std::string(name) + ": expected an int in [0, 2**64), got " + type_name_of(h)).c_str());
  const nb::object index = nb::steal(PyNumber_Index(h.ptr()));
  const unsigned long long v = PyLong_AsUnsignedLongLong(index.ptr());
  if (v == static_cast<unsigned long long>(-1) && PyErr_Occurred()) {
    PyErr_Clear();
    throw nb::value_error((std::string(name) + ": expected an int in [0, 2**64), got " +
                           std::string(nb::str(index).c_str()))
                              .c_str());
  }
  return v;
}

Condition condition_arg(const std::string& name, const std::string& what) {
  if (auto c = parse_condition(name)) return *c;
  throw nb::value_error(
      (what + ": unknown condition '" + name + "' (expected " + condition_choices() + ")").c_str());
}

Starts starts_arg(const std::string& name) {
  if (auto s = parse_starts(name)) return *s;
  throw nb::value_error(
      ("starts: unknown start mode '" + name + "' (expected independent or shared)").c_str());
}

// The TOML text of a setting's value, as `--set KEY=VALUE` takes it: a str is that text (a
// number, true, "a string", [1, 2], or a bare word read as a string); a bool, int or float is
// written as TOML; a list or tuple of them as a TOML list.
std::string toml_value(nb::handle value, const std::string& key) {
  if (nb::isinstance<nb::str>(value)) return nb::cast<std::string>(value);
  if (nb::isinstance<nb::bool_>(value)) return nb::cast<bool>(value) ? "true" : "false";
  if (nb::isinstance<nb::int_>(value)) return nb::str(value).c_str();
  if (nb::isinstance<nb::float_>(value)) {
    const double v = nb::cast<double>(value);
    if (!std::isfinite(v))
      throw nb::value_error((key + ": expected a finite number, got " +
                             std::string(nb::repr(value).c_str()))
                                .c_str());
    return format_double(v);
  }
  if (nb::isinstance<nb::list>(value) || nb::isinstance<nb::tuple>(value)) {
    std::string out = "[";
    bool first = true;
    for (nb::handle item : value) {
      out += (first ? "" : ", ") + toml_value(item, key);
      first = false;
    }
    return out + "]";
  }
  throw nb::type_error((key + ": expected a str (TOML text), bool, int, float or a list of them, "
                               "got " +
                        std::string(nb::inst_name(value).c_str()))
                           .c_str());
}

void scenario_set(PyScenario& s, const std::string& key, nb::handle value) {
  if (key.find('=') != std::string::npos)
    throw nb::value_error(("key: expected a dotted scenario key, got '" + key + "'").c_str());
  const std::string setting = key + "=" + toml_value(value, key);
  try {
    const std::vector<std::string> one{setting};
    s.scenario = apply_settings(s.scenario, one, "set");
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
  s.settings.push_back(setting);
}

// A scenario file: path is a str or an os.PathLike. A file that is not there is Python's
// FileNotFoundError (errno ENOENT, the path as its filename); anything else wrong with it
// (unreadable, a syntax error, a bad key) a ValueError naming the file, line and key.
PyScenario scenario_load(nb::handle path_arg) {
  if (!nb::isinstance<nb::str>(path_arg) && !nb::hasattr(path_arg, "__fspath__"))
    throw nb::type_error(("path: expected a str or os.PathLike, got " +
                          std::string(nb::type_name(path_arg.type()).c_str()))
                             .c_str());
  const nb::object fspath = nb::module_::import_("os").attr("fspath")(path_arg);
  if (!nb::isinstance<nb::str>(fspath))
    throw nb::type_error("path: expected a str or os.PathLike of str, got bytes");
  const std::string path = nb::cast<std::string>(fspath);
  if (path.empty()) throw nb::value_error("path: expected a file name, got ''");
  std::error_code ec;
  if (path != "-" && path != "/dev/stdin" && !std::filesystem::exists(path, ec) && !ec) {
    const nb::object error = nb::module_::import_("builtins").attr("FileNotFoundError")(
        ENOENT, "path: no such scenario file", fspath);
    PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error.ptr())), error.ptr());
    throw nb::python_error();
  }
  try {
    return PyScenario{load_scenario(path), path, {}};
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
}

// The paper scenario with an arena of a family, as `unstuck arena --family F --seed S` writes.
PyScenario scenario_arena(nb::handle family_arg, nb::handle seed_h) {
  const std::string family = text_arg(family_arg, "family");
  const std::uint64_t seed = seed_arg(seed_h, "seed");
  const std::optional<ArenaFamily> f = parse_arena_family(family);
  if (!f)
    throw nb::value_error(("family: unknown arena family '" + family + "' (expected " +
                           arena_family_choices() + ")")
                              .c_str());
  return PyScenario{generate_arena(*f, seed), "", {}, family, *f == ArenaFamily::paper ? 0 : seed};
}

const Scenario& scenario_or_paper(const PyScenario* s) {
  static const Scenario paper = paper_scenario();
  return s != nullptr ? s->scenario : paper;
}

// Runs work() on another thread while this one, holding the GIL only briefly, checks for
// Python signals every 50 ms: Ctrl-C sets stop, waits for the work to wind down, and raises
// KeyboardInterrupt.
template <class Work>
auto interruptible(std::atomic<bool>& stop, Work work) {
  auto future = std::async(std::launch::async, work);
  for (;;) {
    bool ready = false;
    {
      nb::gil_scoped_release release;
      ready = future.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready;
    }
    if (ready) break;
    if (PyErr_CheckSignals() != 0) {
      stop.store(true);
      {
        nb::gil_scoped_release release;
        future.wait();
      }
      throw nb::python_error();
    }
  }
  try {
    return future.get();
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
}

// A column of the trace as a numpy array that owns its data.
template <class T>
nb::object column(std::vector<T>&& values) {
  auto* owned = new std::vector<T>(std::move(values));
  nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  const std::size_t shape[1] = {owned->size()};
  return nb::cast(nb::ndarray<nb::numpy, T, nb::ndim<1>>(owned->data(), 1, shape, owner));
}

// The columns of `unstuck run --trace` (src/app/trace_columns.hpp), one row per step from the
// start (step 0): whole-number columns as int64 arrays, the others as float64.
struct Trace {
  std::array<std::vector<double>, kTraceColumns> values;
  void add(const ForagerState& s, const ForagerModel::Wiring& w) {
    for (std::size_t c = 0; c < kTraceColumns; ++c)
      values[c].push_back(trace_columns()[c].value(s, w));
  }
  nb::dict arrays() && {
    nb::dict d;
    for (std::size_t c = 0; c < kTraceColumns; ++c) {
      const TraceColumn& col = trace_columns()[c];
      if (col.kind == TraceKind::count) {
        std::vector<std::int64_t> whole(values[c].begin(), values[c].end());
        d[col.name] = column(std::move(whole));
      } else {
        d[col.name] = column(std::move(values[c]));
      }
    }
    return d;
  }
};

nb::tuple run_py(const std::string& condition_name_arg, std::uint64_t seed, int trial,
                 const PyScenario* scenario, long long max_steps, const std::string& starts_arg_,
                 bool trace_on) {
  const Condition condition = condition_arg(condition_name_arg, "condition");
  const Starts starts = starts_arg(starts_arg_);
  if (trial < 0)
    throw nb::value_error(("trial: expected a value >= 0, got " + std::to_string(trial)).c_str());
  if (max_steps < 1 || max_steps > limits::kMaxSteps)
    throw nb::value_error(
        ("max_steps: expected a value in [1, 10^12], got " + std::to_string(max_steps)).c_str());
  // The trace is held in memory, a row per step: one that could outgrow it is refused.
  if (trace_on && max_steps > limits::kMaxTraceSteps)
    throw nb::value_error(
        ("max_steps: expected at most " + std::to_string(limits::kMaxTraceSteps) +
         " with trace=True (a trace row per step, " + std::to_string(limits::kTraceRowBytes) +
         " bytes each, is held in memory), got " + std::to_string(max_steps) +
         "; pass trace=False, or write the trace to a file with `unstuck run --trace FILE`")
            .c_str());
  std::optional<ForagerModel> model;
  try {
    model.emplace(scenario_or_paper(scenario));
  } catch (const InvalidInput& e) {
    throw nb::value_error(("scenario: " + std::string(e.what())).c_str());
  }
  struct Done {
    TrialResult result;
    ForagerState state;
    Vec2 start;
    double start_heading;
  };
  std::atomic<bool> stop{false};
  Trace trace;
  Done done = interruptible(stop, [&] {
    struct Stopped {};
    ForagerState state = make_trial_state(*model, seed, condition, trial, starts);
    const Vec2 start = state.position;
    const double start_heading = state.heading;
    const int patches = state.patches_left;
    FailureClassifier classifier(model->scenario().classify);
    const auto& w = model->wiring();
    try {
      if (trace_on) {
        trace.add(state, w);
        advance_trial(*model, condition, state, max_steps, classifier,
                      [&](const ForagerState& s) {
                        if ((s.step & 0x3FF) == 0 && stop.load(std::memory_order_relaxed))
                          throw Stopped{};
                        trace.add(s, w);
                      });
      } else {
        advance_trial(*model, condition, state, max_steps, classifier, [&](const ForagerState& s) {
          if ((s.step & 0x3FF) == 0 && stop.load(std::memory_order_relaxed)) throw Stopped{};
        });
      }
    } catch (const Stopped&) {
    }
    TrialResult r = trial_result(state, patches, classifier);
    r.seed = trial_seed(seed, condition, trial);
    return Done{r, std::move(state), start, start_heading};
  });
  const TrialResult& r = done.result;
  nb::dict summary;
  summary["condition"] = std::string(condition.name());
  summary["trial"] = trial;
  summary["seed"] = r.seed;
  summary["start_seed"] = start_seed(seed, condition, trial, starts);
  summary["found_all"] = r.found_all;
  summary["steps"] = r.steps;
  summary["patches_eaten"] = r.patches_eaten;
  if (r.failure == Failure::none)
    summary["failure"] = nb::none();
  else
    summary["failure"] = std::string(failure_name(r.failure));
  if (r.failure == Failure::numerical) summary["fault_step"] = r.fault_step;
  summary["start"] = nb::make_tuple(done.start.x, done.start.y, done.start_heading);
  summary["end"] = nb::make_tuple(done.state.position.x, done.state.position.y, done.state.heading);
  nb::object arrays = trace_on ? nb::object(std::move(trace).arrays()) : nb::object(nb::none());
  return nb::make_tuple(arrays, summary);
}

// The experiment as results.json's text (src/app/results_json.cpp), for Python's json.loads.
std::string reproduce_json(const std::optional<std::vector<std::string>>& conditions,
                           std::uint64_t seed, int trials, long long max_steps,
                           const PyScenario* scenario, int lanes, int threads,
                           const std::string& starts_name_arg, const std::string& command) {
  ExperimentConfig config;
  try {
    // An empty list names no condition (None gives the default ones).
    if (conditions && conditions->empty())
      throw InvalidInput("conditions: expected at least one condition");
    config = experiment_config({trials, seed, threads, lanes, max_steps,
                                conditions.value_or(std::vector<std::string>{}), starts_name_arg},
                               paper_conditions(), "");
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
  const Scenario& s = scenario_or_paper(scenario);
  std::optional<ForagerModel> model;
  try {
    model.emplace(s);
  } catch (const InvalidInput& e) {
    throw nb::value_error(("scenario: " + std::string(e.what())).c_str());
  }
  std::atomic<bool> stop{false};
  ExperimentHooks hooks;
  hooks.stop = &stop;
  return interruptible(stop, [&] {
    const ExperimentResult result = run_experiment(*model, config, hooks);
    return results_to_json(result, command, scenario_hash(scenario_to_toml(s))).dump(2);
  });
}

// The benchmark as the text of benchmark.json (src/app/benchmark_json.cpp): the arenas drawn and
// run as `unstuck benchmark` runs them (src/app/benchmark_setup.hpp, run_benchmark_arenas), with
// no journal and no files.
std::string benchmark_json(const std::vector<std::string>& families, int arenas, int trials,
                           long long max_steps, std::uint64_t seed,
                           const std::optional<std::vector<std::string>>& conditions,
                           const std::vector<std::string>& settings,
                           const std::string& settings_file, const std::string& starts, int lanes,
                           int threads, const std::string& command) {
  std::optional<PreparedBenchmark> prepared;
  try {
    if (conditions && conditions->empty())
      throw InvalidInput("conditions: expected at least one condition");
    require(threads >= 0, "threads", "0 (all cores) or more", threads);
    BenchmarkSettings b;
    b.families = families;
    b.arenas = arenas;
    b.trials = trials;
    b.max_steps = max_steps;
    b.seed = seed;
    b.conditions = conditions.value_or(std::vector<std::string>{});
    b.settings = settings;
    b.settings_file = settings_file;
    b.starts = starts;
    b.lanes = lanes;
    prepared.emplace(prepare_benchmark(b, ""));
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
  std::atomic<bool> stop{false};
  return interruptible(stop, [&] {
    const auto started = std::chrono::steady_clock::now();
    BenchmarkHooks hooks;
    hooks.stop = &stop;
    const std::vector<BenchmarkRunArena> run = prepared->run_arenas();
    const std::vector<ExperimentResult> results =
        run_benchmark_arenas(run, prepared->config, threads, hooks);
    if (!benchmark_complete(results)) return std::string();  // stopped: KeyboardInterrupt
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    BenchmarkOutcome outcome =
        benchmark_outcome(run, results, prepared->config, prepared->families, arenas, wall);
    outcome.condition_settings = prepared->condition_settings;
    return benchmark_to_json(outcome, command).dump(2);
  });
}

// The detectors' evaluation as the text of detectors.json (src/app/evaluation_json.cpp), as
// `unstuck evaluate` computes it.
std::string evaluate_json(const std::optional<std::vector<std::string>>& conditions, int trials,
                          std::uint64_t seed, long long max_steps,
                          const std::vector<std::string>& families, int arenas,
                          const std::vector<double>& horizons, int bootstrap,
                          const PyScenario* scenario, int threads, const std::string& command) {
  Scenario base;
  try {
    base = scenario_or_paper(scenario);
  } catch (const InvalidInput& e) {
    throw nb::value_error(("scenario: " + std::string(e.what())).c_str());
  }
  PreparedEvaluation prepared;
  try {
    if (conditions && conditions->empty())
      throw InvalidInput("conditions: expected at least one condition");
    EvaluationSettings s;
    s.trials = trials;
    s.seed = seed;
    s.threads = threads;
    s.max_steps = max_steps;
    s.conditions = conditions.value_or(std::vector<std::string>{});
    s.families = families;
    s.arenas = arenas;
    s.horizons = horizons;
    s.bootstrap = bootstrap;
    prepared = prepare_evaluation(s, base, "", scenario != nullptr ? "scenario" : "");
  } catch (const InvalidInput& e) {
    throw nb::value_error(e.what());
  }
  std::atomic<bool> stop{false};  // the evaluation runs to its end; Ctrl-C is seen then
  return interruptible(stop, [&] {
    return evaluation_to_json(evaluate_detectors(prepared.config), command).dump(2);
  });
}

}  // namespace

void bind_simulation(nb::module_& m) {
  // The limits every front end shares (unstuck/limits.hpp), for the Python-side checks.
  nb::dict shared_limits;
  shared_limits["threads"] = limits::kMaxThreads;
  shared_limits["trials"] = limits::kMaxTrials;
  shared_limits["max_steps"] = limits::kMaxSteps;
  shared_limits["trace_steps"] = limits::kMaxTraceSteps;
  shared_limits["toml_nesting"] = limits::kMaxTomlNesting;
  shared_limits["lanes"] = limits::kMaxLanes;
  shared_limits["sweep_jobs"] = limits::kMaxSweepJobs;
  m.attr("_limits") = shared_limits;
  nb::class_<PyScenario>(
      m, "Scenario",
      "A world and forager: the arena, food, body, network, detectors and conditions of a\n"
      "scenario file (`unstuck scenario --write` writes one, every key commented; docs/model.md\n"
      "says what each means). Scenario.paper() is the built-in one, Scenario.load(path)\n"
      "reads a file, set(key, value) changes one key as `--set KEY=VALUE` does.")
      .def_static(
          "paper", [] { return PyScenario{paper_scenario(), "", {}}; },
          "The built-in scenario, calibrated to the paper (`unstuck scenario --write`).")
      .def_static("arena", &scenario_arena, "family"_a.none(), nb::kw_only(), "seed"_a.none() = 1,
                  nb::sig("@staticmethod\ndef arena(family: str, *, seed: int = 1) -> Scenario"),
                  "The paper scenario with an arena drawn from a family (docs/arenas.md):\n"
                  "'paper', 'box-canyon', 'maze', 'clutter' or 'rooms', from `seed` (ignored by\n"
                  "'paper'): what `unstuck arena --family FAMILY --seed SEED` writes. An unknown\n"
                  "family raises ValueError naming it.")
      .def_static("load", &scenario_load, "path"_a.none(),
                  nb::sig("@staticmethod\ndef load(path: str | os.PathLike[str]) -> Scenario"),
                  "Reads a scenario file (a str or os.PathLike path), as `--scenario PATH` does:\n"
                  "keys left out take the paper scenario's values. A missing file raises\n"
                  "FileNotFoundError; an unreadable one, a syntax error or a bad key ValueError\n"
                  "naming the file, line and key.")
      .def(
          "set",
          [](PyScenario& s, nb::handle key, nb::handle value) -> PyScenario& {
            scenario_set(s, text_arg(key, "key"), value);
            return s;
          },
          "key"_a.none(), "value"_a.none(), nb::rv_policy::reference_internal,
          nb::sig("def set(self, key: str, value: bool | int | float | str | "
                  "collections.abc.Sequence[bool | int | float]) -> Scenario"),
          "Sets one key, as `--set KEY=VALUE`: the same dotted keys (dt, body.k_v,\n"
          "detectors.gate.tau_sigma, arena.patches[0].size) and the same checks. value: a bool,\n"
          "int or float (or a list of them), or a str holding the TOML text --set takes ('0.5',\n"
          "'[]', '\"text\"'; a bare word is a string). An unknown key or a bad value raises\n"
          "ValueError naming the key, with the scenario unchanged. Returns the scenario itself.")
      .def("to_toml", [](const PyScenario& s) { return scenario_to_toml(s.scenario); },
           "The scenario as a TOML file (what `unstuck scenario --write` writes).")
      .def_prop_ro(
          "source",
          [](const PyScenario& s) -> std::optional<std::string> {
            if (s.source.empty()) return std::nullopt;
            return s.source;
          },
          "The file it was loaded from, or None for the built-in scenario.")
      .def_prop_ro(
          "family",
          [](const PyScenario& s) -> std::optional<std::string> {
            if (s.family.empty()) return std::nullopt;
            return s.family;
          },
          "The arena family of a scenario made by Scenario.arena(), else None.")
      .def_prop_ro(
          "arena_seed",
          [](const PyScenario& s) -> std::optional<std::uint64_t> {
            if (s.family.empty()) return std::nullopt;
            return s.arena_seed;
          },
          "The arena seed of a scenario made by Scenario.arena() (0 for 'paper'), else None.")
      .def_prop_ro(
          "settings", [](const PyScenario& s) { return s.settings; },
          "The settings applied by set(), in order, as KEY=VALUE texts for --set.")
      .def(
          "copy", [](const PyScenario& s) { return s; }, "An independent copy.")
      .def("__copy__", [](const PyScenario& s) { return s; })
      .def("__deepcopy__", [](const PyScenario& s, nb::handle) { return s; }, "memo"_a)
      .def("__eq__",
           [](const PyScenario& a, nb::handle b) {
             return nb::isinstance<PyScenario>(b) && a.scenario == nb::cast<const PyScenario&>(b).scenario;
           })
      .def("__getstate__",
           [](const PyScenario& s) {
             return nb::make_tuple(scenario_to_toml(s.scenario), s.source, s.settings, s.family,
                                   s.arena_seed);
           })
      .def("__setstate__",
           [](PyScenario& s, const std::tuple<std::string, std::string, std::vector<std::string>,
                                              std::string, std::uint64_t>& st) {
             new (&s) PyScenario{scenario_from_toml(std::get<0>(st), "pickled scenario"),
                                 std::get<1>(st), std::get<2>(st), std::get<3>(st),
                                 std::get<4>(st)};
           })
      .def("__repr__", [](const PyScenario& s) {
        std::string out =
            !s.family.empty()
                ? "Scenario.arena(" + std::string(nb::repr(nb::str(s.family.c_str())).c_str()) +
                      ", seed=" + std::to_string(s.arena_seed) + ")"
            : s.source.empty()
                ? "Scenario.paper()"
                : "Scenario.load(" + std::string(nb::repr(nb::str(s.source.c_str())).c_str()) + ")";
        for (const std::string& setting : s.settings) {
          const std::size_t eq = setting.find('=');
          out += ".set(" + std::string(nb::repr(nb::str(setting.substr(0, eq).c_str())).c_str()) +
                 ", " + std::string(nb::repr(nb::str(setting.substr(eq + 1).c_str())).c_str()) + ")";
        }
        return out;
      });
  m.attr("Scenario").attr("__hash__") = nb::none();

  m.def("run", &run_py, "condition"_a, nb::kw_only(), "seed"_a = 1, "trial"_a = 0,
        "scenario"_a = nb::none(), "max_steps"_a = 1'000'000, "starts"_a = "independent",
        "trace"_a = true,
        "One trial of the foraging task: exactly trial `trial` of `unstuck reproduce --seed SEED`\n"
        "for that condition, and `unstuck run` with the same arguments.\n"
        "condition: a name of the condition table (unstuck conditions lists them); scenario: a\n"
        "Scenario (default: the paper's); starts: independent or shared.\n"
        "Returns (trace, summary). trace: a dict of numpy arrays, one entry per step from step 0,\n"
        "with the columns of `unstuck run --trace` (step, x, y, heading, stasis, cyclic, gate,\n"
        "patches_left, taste, lsi, rsi, ts, lm, rm, chem_left, chem_right); None with\n"
        "trace=False. summary: a dict with the keys of a run in results.json (trial, seed,\n"
        "start_seed, found_all, steps, patches_eaten, failure, and fault_step after a numerical\n"
        "fault) and condition, start and end (x, y, heading).\n"
        "Runs without the GIL; Ctrl-C stops it (KeyboardInterrupt).");
  m.def(
      "_conditions_json", [] { return conditions_to_json().dump(); },
      "The condition table as `unstuck conditions --json` prints it (unstuck.conditions parses\n"
      "it).");
  m.def("_reproduce_json", &reproduce_json, nb::kw_only(), "conditions"_a = nb::none(),
        "seed"_a = 1, "trials"_a = 100, "max_steps"_a = 1'000'000, "scenario"_a = nb::none(),
        "lanes"_a = 0, "threads"_a = 0, "starts"_a = "independent", "command"_a = "",
        "The experiment as the text of results.json (unstuck.reproduce parses it). Runs without\n"
        "the GIL; Ctrl-C stops it (KeyboardInterrupt).");
  m.def("_benchmark_json", &benchmark_json, nb::kw_only(), "families"_a, "arenas"_a, "trials"_a,
        "max_steps"_a, "seed"_a, "conditions"_a = nb::none(), "settings"_a,
        "settings_file"_a = "", "starts"_a = "shared", "lanes"_a, "threads"_a, "command"_a,
        "The benchmark as the text of benchmark.json (unstuck.benchmark parses it). Runs without\n"
        "the GIL; Ctrl-C stops it (KeyboardInterrupt).");
  m.def("_evaluate_json", &evaluate_json, nb::kw_only(), "conditions"_a = nb::none(), "trials"_a,
        "seed"_a, "max_steps"_a, "families"_a, "arenas"_a, "horizons"_a, "bootstrap"_a,
        "scenario"_a = nb::none(), "threads"_a, "command"_a,
        "The detectors' evaluation as the text of detectors.json (unstuck.evaluate parses it).\n"
        "Runs without the GIL.");
}

}  // namespace unstuck::python
