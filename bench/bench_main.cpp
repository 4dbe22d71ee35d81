// Google Benchmark suite of the forager. Figures and how to read them:
// docs/performance.md. Build with -DUNSTUCK_BUILD_BENCH=ON (Release), then run e.g.
//   ./build-bench/bench/unstuck_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
//
// Every benchmark uses the built-in paper scenario. "Agent-step" benchmarks step one agent for
// as long as the benchmark runs, restarting from its initial state (a copy, no allocation) when a
// trial ends, so the time per iteration is the time of one step over a realistic mix of
// free motion, wall contact and feeding. The part benchmarks replay inputs recorded from a
// stasis+cyclic trial, so they see the same data the full step sees.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "unstuck/ctrnn.hpp"
#include "unstuck/detector_bank.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/experiment.hpp"
#include "unstuck/fit.hpp"
#include "unstuck/forager.hpp"
#include "forager_batch.hpp"
#include "unstuck/geometry.hpp"
#include "unstuck/random.hpp"
#include "unstuck/reachability.hpp"
#include "unstuck/trial.hpp"

namespace unstuck {
namespace {

const ForagerModel& model() {
  static const ForagerModel m(paper_scenario());
  return m;
}

constexpr std::uint64_t kSeed = 1;

// A row of the condition table by name (the benchmarks below name the ones they time).
Condition named(std::string_view name) {
  if (const std::optional<Condition> c = parse_condition(name)) return *c;
  throw std::invalid_argument("no condition named " + std::string(name));
}
// Longest stretch an agent-step benchmark runs one trial before restarting it: reactive trials
// would otherwise spend all their time pressed against a barrier, which is also what they do in
// `unstuck reproduce` (all 100 run to the 10^6-step cap).
constexpr long long kTrialCap = 1'000'000;

void agent_step(benchmark::State& st, Condition c) {
  const ForagerModel& m = model();
  const ForagerState start = m.make_state(trial_seed(kSeed, c, 0));
  ForagerState s = start;
  long long restarts = 0;
  for (auto _ : st) {
    m.step(c, s);
    if (s.patches_left == 0 || s.step >= kTrialCap || s.fault_step >= 0) {
      s = start;
      ++restarts;
    }
    benchmark::DoNotOptimize(s.position);
  }
  st.counters["restarts"] = static_cast<double>(restarts);
  st.SetItemsProcessed(st.iterations());
}

// BM_AgentStep_<condition>, e.g. BM_AgentStep_stasis_cyclic ("+" spelt "_").
std::string benchmark_name(const char* prefix, Condition c) {
  std::string name = prefix + std::string(c.name());
  for (char& ch : name)
    if (ch == '+') ch = '_';
  return name;
}
const bool agent_steps_registered = [] {
  for (const Condition c : all_conditions())
    benchmark::RegisterBenchmark(benchmark_name("BM_AgentStep_", c).c_str(),
                                 [c](benchmark::State& st) { agent_step(st, c); });
  return true;
}();

// The same in ForagerBatch<W> lanes (W = 4: AVX2, 8: AVX-512): trials 0 to W-1 of the
// condition side by side, each lane restarted from its start when its trial ends. One iteration
// is one batch step, i.e. W agent-steps; the per_agent_step counter is the time of one of them.
template <int W>
void batch_agent_step(benchmark::State& st, Condition c) {
  const ForagerModel& m = model();
  if (!ForagerBatch<W>::supports(m)) {
    st.SkipWithError("no SIMD batch of this width on this build or CPU");
    return;
  }
  constexpr int kLanes = W;
  std::vector<ForagerState> start;
  for (int lane = 0; lane < kLanes; ++lane)
    start.push_back(m.make_state(trial_seed(kSeed, c, lane)));
  ForagerBatch<W> batch(m);
  for (int lane = 0; lane < kLanes; ++lane)
    batch.load(lane, c, start[static_cast<std::size_t>(lane)]);
  long long restarts = 0;
  // As run_experiment does, a lane whose gate the recurrence detector feeds restarts on a batch
  // step that is a multiple of the detector's stride (idle until then), so that the lanes check
  // on the same steps.
  const long long stride = c.def().gate_recurrence ? m.scenario().detectors.recurrence.stride : 1;
  long long clock = 0;
  std::array<bool, kLanes> waiting{};
  for (auto _ : st) {
    if (clock % stride == 0) {
      for (int lane = 0; lane < kLanes; ++lane) {
        if (!waiting[static_cast<std::size_t>(lane)]) continue;
        waiting[static_cast<std::size_t>(lane)] = false;
        batch.load(lane, c, start[static_cast<std::size_t>(lane)]);
      }
    }
    batch.step();
    ++clock;
    for (int lane = 0; lane < kLanes; ++lane) {
      if (batch.busy(lane) && (batch.patches_left(lane) == 0 || batch.steps(lane) >= kTrialCap ||
                               batch.fault_step(lane) >= 0)) {
        if (clock % stride == 0) {
          batch.load(lane, c, start[static_cast<std::size_t>(lane)]);
        } else {
          batch.release(lane);
          waiting[static_cast<std::size_t>(lane)] = true;
        }
        ++restarts;
      }
    }
    benchmark::DoNotOptimize(batch);
  }
  st.counters["restarts"] = static_cast<double>(restarts);
  st.counters["per_agent_step"] =
      benchmark::Counter(static_cast<double>(kLanes) * static_cast<double>(st.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.SetItemsProcessed(kLanes * st.iterations());
}

// BM_BatchAgentStep_<condition><W>, e.g. BM_BatchAgentStep_stasis_cyclic<8>.
const bool batch_agent_steps_registered = [] {
  for (const Condition c : all_conditions()) {
    benchmark::RegisterBenchmark((benchmark_name("BM_BatchAgentStep_", c) + "<4>").c_str(),
                                 [c](benchmark::State& st) { batch_agent_step<4>(st, c); });
    benchmark::RegisterBenchmark((benchmark_name("BM_BatchAgentStep_", c) + "<8>").c_str(),
                                 [c](benchmark::State& st) { batch_agent_step<8>(st, c); });
  }
  return true;
}();

// Inputs of the parts, recorded step by step from one stasis+cyclic trial.
struct Recording {
  std::vector<ForagerState> snapshots;   // a few states, for the field benchmark
  std::vector<Vec2> sensor_points;       // left and right chemosensor positions
  std::vector<Vec2> from, displacement;  // each step's move before collision
  std::vector<std::array<double, 9>>
      inputs;  // external currents (LCS RCS TS LM RM LSI RSI LMI RMI)
  std::vector<double> gates;
  std::vector<std::array<double, 3>> watched;  // LSI, RSI, TS rates
  std::vector<double> reward;
};

const Recording& recording() {
  static const Recording rec = [] {
    Recording r;
    const ForagerModel& m = model();
    const Condition c = named("stasis+cyclic");
    const auto& w = m.wiring();
    ForagerState s = m.make_state(trial_seed(kSeed, c, 0));
    Rng injections(kSeed);
    while (s.patches_left > 0 && s.step < 200000) {
      r.sensor_points.push_back(m.left_sensor(s));
      r.sensor_points.push_back(m.right_sensor(s));
      if (s.step % 1000 == 0) r.snapshots.push_back(s);
      const Vec2 from = s.position;
      const double gate = s.gate;
      m.step(c, s);
      const double ml = s.network.rate[w.lm], mr = s.network.rate[w.rm];
      const double speed = m.scenario().body.k_v * 0.5 * (ml + mr);
      r.from.push_back(from);
      r.displacement.push_back((speed * m.scenario().dt) *
                               Vec2{std::cos(s.heading), std::sin(s.heading)});
      // The step's external currents: the sensors' as it computes them, the random ones drawn
      // as the condition draws them (from a stream of their own).
      const BodyDef& b = m.scenario().body;
      const double a = m.scenario().conditions.injection_amplitude;
      std::array<double, 9> in{};
      in[0] = b.chem_gain * portable_log1p(s.chem_left / b.chem_reference);
      in[1] = b.chem_gain * portable_log1p(s.chem_right / b.chem_reference);
      in[2] = s.taste;
      in[7] = injections.uniform(-a, a);
      in[8] = injections.uniform(-a, a);
      r.inputs.push_back(in);
      r.gates.push_back(gate);
      r.watched.push_back({s.network.rate[w.lsi], s.network.rate[w.rsi], s.network.rate[w.ts]});
      r.reward.push_back(s.taste);
    }
    return r;
  }();
  return rec;
}

// The field: concentration at one chemosensor (Σ p/d² over the live patches).
void BM_Field_concentration(benchmark::State& st) {
  const Recording& r = recording();
  const ForagerModel& m = model();
  std::size_t i = 0;
  for (auto _ : st) {
    const ForagerState& snap = r.snapshots[(i / 2000) % r.snapshots.size()];
    benchmark::DoNotOptimize(m.concentration(snap.patches, r.sensor_points[i]));
    if (++i == r.sensor_points.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Field_concentration);

// Collision: one swept-disc move among the walls and barriers, on the moves of a real trial,
// with the segments prepared once (PreparedSolids, what the forager uses).
void BM_Collision_prepared(benchmark::State& st) {
  const Recording& r = recording();
  const ForagerModel& m = model();
  const PreparedSolids solids(m.solids());
  const double radius = m.scenario().body.radius;
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(solids.move_disc(r.from[i], r.displacement[i], radius));
    if (++i == r.from.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Collision_prepared);

// The same pressed against a barrier: the pinned reactive agent's situation.
void BM_Collision_prepared_contact(benchmark::State& st) {
  const ForagerModel& m = model();
  const PreparedSolids solids(m.solids());
  const double radius = m.scenario().body.radius;
  const Vec2 from{40.0, 60.0 + radius + 3e-9};
  const Vec2 d{-1.8e-16, -0.48};
  for (auto _ : st) benchmark::DoNotOptimize(solids.move_disc(from, d, radius));
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Collision_prepared_contact);

// Collision through the span overload (segments prepared on every call), for comparison.
void BM_Collision_move_disc(benchmark::State& st) {
  const Recording& r = recording();
  const ForagerModel& m = model();
  const double radius = m.scenario().body.radius;
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(move_disc(r.from[i], r.displacement[i], radius, m.solids()));
    if (++i == r.from.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Collision_move_disc);

// Collision while pressed against a barrier: the reactive agent's usual situation.
void BM_Collision_move_disc_contact(benchmark::State& st) {
  const ForagerModel& m = model();
  const double radius = m.scenario().body.radius;
  // Touching the long horizontal barrier y = 60 from above, pushing down and to the right.
  const Vec2 from{40.0, 60.0 - radius - 1e-6};
  const Vec2 d{0.3, 0.8};
  for (auto _ : st) {
    benchmark::DoNotOptimize(move_disc(from, d, radius, m.solids()));
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Collision_move_disc_contact);

// The network: one Euler step of the paper's circuit with the trial's inputs and gate.
void BM_Network_step(benchmark::State& st) {
  const Recording& r = recording();
  const ForagerModel& m = model();
  const auto& w = m.wiring();
  const std::size_t idx[9] = {w.lcs, w.rcs, w.ts, w.lm, w.rm, w.lsi, w.rsi, w.lmi, w.rmi};
  CtrnnState net = m.network().make_state();
  std::vector<double> input(m.network().size(), 0.0);
  std::size_t i = 0;
  for (auto _ : st) {
    for (int k = 0; k < 9; ++k) input[idx[k]] = r.inputs[i][k];
    m.network().step(net, input, r.gates[i], m.scenario().dt);
    benchmark::DoNotOptimize(net.v.data());
    if (++i == r.inputs.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Network_step);

// The detectors and the gate: stasis and cycle detectors on LSI, RSI, TS, then gate_weight.
void BM_Detectors_observe_and_gate(benchmark::State& st) {
  const Recording& r = recording();
  const DetectorParams& d = model().scenario().detectors;
  StasisDetector stasis(d.stasis, 3, d.dt);
  CycleDetector cycle(d.cycle, 3, d.dt);
  std::size_t i = 0;
  for (auto _ : st) {
    const double sigma = stasis.observe(r.watched[i], r.reward[i]);
    const double c = cycle.observe(r.watched[i]);
    benchmark::DoNotOptimize(gate_weight(d.gate, sigma, c));
    if (++i == r.watched.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Detectors_observe_and_gate);

// The two cycle detectors alone, per observed sample (LSI, RSI, TS through the checked public
// API): the paper's interval test and the recurrence detector (its budget: at most 2x).
void BM_Detectors_cycle_interval(benchmark::State& st) {
  const Recording& r = recording();
  CycleDetector cycle(model().scenario().detectors.cycle, 3, model().scenario().detectors.dt);
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(cycle.observe(r.watched[i]));
    if (++i == r.watched.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Detectors_cycle_interval);

void BM_Detectors_cycle_recurrence(benchmark::State& st) {
  const Recording& r = recording();
  RecurrenceDetector recurrence(model().scenario().detectors.recurrence, 3,
                                model().scenario().detectors.dt);
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(recurrence.observe(r.watched[i]));
    if (++i == r.watched.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Detectors_cycle_recurrence);

// Random draws: the two uniform currents a gated condition draws per step.
void BM_Random_two_uniform(benchmark::State& st) {
  Rng rng(12345);
  for (auto _ : st) {
    benchmark::DoNotOptimize(rng.uniform(-1.0, 1.0));
    benchmark::DoNotOptimize(rng.uniform(-1.0, 1.0));
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Random_two_uniform);

// Transcendentals of one step: two sensor directions and the heading (sin, cos), two log1p.
void BM_Math_sincos_log1p(benchmark::State& st) {
  double h = 0.1;
  for (auto _ : st) {
    const double a = std::cos(h - 1.0) + std::sin(h - 1.0) + std::cos(h + 1.0) + std::sin(h + 1.0) +
                     std::cos(h) + std::sin(h);
    const double b = std::log1p(h * 1e4) + std::log1p(h * 2e4);
    benchmark::DoNotOptimize(a + b);
    h += 1e-3;
    if (h > 3.0) h = -3.0;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Math_sincos_log1p);

// The same with math = "portable": one sine-cosine pair (the sensor directions are rotations of
// the heading's) and two log1p, unstuck's own.
void BM_Math_portable_step(benchmark::State& st) {
  double h = 0.1;
  for (auto _ : st) {
    const SinCos sc = portable_sin_cos(h);
    const double b = portable_log1p(h * 1e4 + 31.0) + portable_log1p(h * 2e4 + 31.0);
    benchmark::DoNotOptimize(sc.sin + sc.cos + b);
    h += 1e-3;
    if (h > 3.0) h = -3.0;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Math_portable_step);

// One function at a time, on arguments from a table (independent calls: throughput).
const std::vector<double>& math_arguments() {
  static const std::vector<double> xs = [] {
    std::vector<double> v(1024);
    Rng rng(7);
    for (double& x : v) x = rng.uniform(-3.14, 3.14);
    return v;
  }();
  return xs;
}
template <class F>
void math_throughput(benchmark::State& st, F f) {
  const std::vector<double>& xs = math_arguments();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(f(xs[i]));
    i = (i + 1) & 1023;
  }
  st.SetItemsProcessed(st.iterations());
}
void BM_Math_libm_sin_and_cos(benchmark::State& st) {
  math_throughput(st, [](double x) { return std::sin(x) + std::cos(x); });
}
void BM_Math_portable_sin_cos(benchmark::State& st) {
  math_throughput(st, [](double x) {
    const SinCos sc = portable_sin_cos(x);
    return sc.sin + sc.cos;
  });
}
void BM_Math_libm_log1p(benchmark::State& st) {
  math_throughput(st, [](double x) { return std::log1p(x + 3.2); });
}
void BM_Math_portable_log1p(benchmark::State& st) {
  math_throughput(st, [](double x) { return portable_log1p(x + 3.2); });
}
BENCHMARK(BM_Math_libm_sin_and_cos);
BENCHMARK(BM_Math_portable_sin_cos);
BENCHMARK(BM_Math_libm_log1p);
BENCHMARK(BM_Math_portable_log1p);

// Whole trials, from make_state to the end (all food or the cap), one per iteration, cycling
// through the first 8 trial seeds. ns_per_step = wall time / steps simulated.
void whole_trial(benchmark::State& st, Condition c, long long max_steps) {
  const ForagerModel& m = model();
  long long steps = 0;
  int trial = 0;
  for (auto _ : st) {
    const TrialResult r = run_trial(m, c, trial_seed(kSeed, c, trial), max_steps);
    steps += r.steps;
    trial = (trial + 1) % 8;
    benchmark::DoNotOptimize(r.steps);
  }
  st.counters["steps"] = static_cast<double>(steps);
  // Seconds per step (printed with an SI prefix, e.g. 180n = 180 ns).
  st.counters["time_per_step"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_Trial_stasis_cyclic(benchmark::State& st) {
  whole_trial(st, named("stasis+cyclic"), 1'000'000);
}
void BM_Trial_reactive_100k(benchmark::State& st) {
  whole_trial(st, named("reactive"), 100'000);
}
BENCHMARK(BM_Trial_stasis_cyclic)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Trial_reactive_100k)->Unit(benchmark::kMillisecond);

// A small experiment (every condition x 10 trials, cap 100,000 steps) on 1 and 2 worker threads,
// one trial at a time or in SIMD lanes (args: threads, lanes): the thread scaling of
// run_experiment. Real (wall) time is what counts here.
void BM_Experiment_threads(benchmark::State& st) {
  ExperimentConfig config;
  config.trials = 10;
  config.max_steps = 100'000;
  config.threads = static_cast<int>(st.range(0));
  config.lanes = static_cast<int>(st.range(1));
  long long steps = 0;
  for (auto _ : st) {
    const ExperimentResult r = run_experiment(model(), config);
    steps += r.total_steps;
  }
  st.counters["steps"] = static_cast<double>(steps);
  st.counters["time_per_step"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Experiment_threads)
    ->ArgNames({"threads", "lanes"})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({1, 4})
    ->Args({2, 4})
    ->Args({1, 8})
    ->Args({2, 8})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Reachability of the patches (the flood fill at the body's radius that warns about sealed-off
// food when a scenario is loaded): the paper arena at the default cell, 500 x 500 cells.
void BM_Reachability_paper(benchmark::State& st) {
  const Scenario s = paper_scenario();
  for (auto _ : st) benchmark::DoNotOptimize(patch_reachability(s));
  st.counters["cells"] =
      static_cast<double>(patch_reachability(s).columns * patch_reachability(s).rows);
}
BENCHMARK(BM_Reachability_paper)->Unit(benchmark::kMillisecond);

// fit_detectors on 10^6 steps of 8 sensors (a random walk each, dt 0.1 s, detection time 60 s):
// the whole fit, held-out check included (target: under 2 s, docs/spec/fitting.md).
void BM_FitDetectors_1e6x8(benchmark::State& st) {
  constexpr std::size_t steps = 1'000'000, n = 8;
  std::vector<double> v(steps * n);
  Rng rng(7);
  for (std::size_t i = 0; i < n; ++i) {
    double x = 0.0;
    for (std::size_t k = 0; k < steps; ++k) v[k * n + i] = x += 0.01 * (rng.uniform01() - 0.5);
  }
  FitOptions o;
  o.detection_time = 60.0;
  const unstuck::Recording r{v, {}};  // fit.hpp's, not this file's trace recording
  for (auto _ : st) benchmark::DoNotOptimize(fit_detectors({&r, 1}, n, 0.1, o));
}
BENCHMARK(BM_FitDetectors_1e6x8)->Unit(benchmark::kMillisecond)->UseRealTime();

// The code the batch step runs at its widest here: "avx512" (8 lanes), "avx2" (4) or "baseline"
// (no native batch: every trial takes the width-1 step, compiled for the baseline instruction
// set), as run_experiment's batch_width() chooses it.
const char* step_kernel() {
  const int w = batch_width(0, model());
  return w == 8 ? "avx512" : w == 4 ? "avx2" : "baseline";
}

}  // namespace
}  // namespace unstuck

// Google Benchmark's main, with the code that runs in the context it prints first.
int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("step_kernel", unstuck::step_kernel());
  benchmark::AddCustomContext(
      "detector_bank_kernel",
      unstuck::DetectorBank(unstuck::DetectorParams{}, 1, 1).kernel_name());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
