#include "unstuck/detector_bank.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "unstuck/error.hpp"

namespace unstuck {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kLargest = std::numeric_limits<double>::max();

// The loops over agents below are written so that GCC vectorises them: each branch of the
// detectors becomes a select between the values its two sides compute, made with bit masks
// (GCC turns ?: on doubles back into branches, then gives up on the loop), and each loop is
// compiled for AVX-512, AVX2 and the baseline, the CPU choosing at load time. The operations per
// agent are the detectors' (detectors.hpp), with the same operands in the same order, so every
// width gives the same bits. libstdc++'s std::min(a, b) is b < a ? b : a, std::max(a, b) is
// a < b ? b : a and std::clamp(v, lo, hi) is v < lo ? lo : hi < v ? hi : v; the selects keep
// those forms.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define UNSTUCK_BANK_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define UNSTUCK_BANK_CLONES
#endif
#define UNSTUCK_BANK_INLINE [[gnu::always_inline]] inline

using Mask = std::uint64_t;  // all ones or all zeros
UNSTUCK_BANK_INLINE Mask mask_of(bool c) {
  return -static_cast<Mask>(c);
}
// m ? a : b, without a branch.
UNSTUCK_BANK_INLINE double pick(Mask m, double a, double b) {
  return std::bit_cast<double>((m & std::bit_cast<Mask>(a)) | (~m & std::bit_cast<Mask>(b)));
}
UNSTUCK_BANK_INLINE Mask not_finite(double x) {
  return mask_of(!(std::abs(x) <= kLargest));
}

// True if any of the n values is not finite (a read-only pass, before any state changes).
UNSTUCK_BANK_CLONES bool any_not_finite(std::size_t n, const double* __restrict x) {
  Mask bad = 0;
  for (std::size_t j = 0; j < n; ++j) bad |= not_finite(x[j]);
  return bad != 0;
}

struct Constants {
  double denominator;  // n_sensors · dt of the stasis detector
  double grow, fade;   // k2 · dt and k1 · dt
  double tau_s;
  double dt, adapt, window, k3, k4;  // of the cycle detector; adapt = α_τ · dt
  double w_max, tau_sigma, span;     // of the gate; span = 1 − τ_σ, as gate_weight() has it
};

// One sensor of one agent: its share of the stasis detector's summed change, and the cycle
// detector's event test, event times and threshold (CycleDetector::update). On an agent's first
// sample (fresh) there is no event and the threshold takes the sample. The last two event times
// are kept as e1 and the interval e1 − e0: the test's (e1 − e0) is the value stored at the
// event, which computed it as (t − e1) of that time, the same operation on the same operands.
UNSTUCK_BANK_INLINE void sensor_update(const Constants& q, Mask fresh, double t, double s,
                                       double& prev, double& tau, double& e1, double& interval,
                                       double& change, double& hits) {
  const double p = prev, th = tau, last = e1, since = t - last;
  change += std::abs(s - p);
  // An event: an upward crossing of the threshold. NaN compares false, so undefined event
  // times never count as similar.
  const Mask event = ~fresh & mask_of(p < th) & mask_of(s >= th);
  const Mask similar = mask_of(std::abs(since - interval) < q.window);
  hits += pick(event & similar, 1.0, 0.0);
  interval = pick(event, since, interval);
  e1 = pick(event, t, last);
  tau = pick(fresh, s, th + q.adapt * (s - th));
  prev = s;
}

// The rest of one agent's update: the stasis level (StasisDetector::update), the cyclic level
// (CycleDetector::update) and, for λ = 1 or 2, the gate (gate_weight's exact products; any
// other λ leaves the gate to the caller). Advances the agent's clock.
template <int Lambda>
UNSTUCK_BANK_INLINE void agent_update(const Constants& q, Mask fresh, double change, double hits,
                                      double reward, double& k, double& sigma, double& c,
                                      double& stasis, double& cyclic, double& gate) {
  const double rate = change / q.denominator;
  const double up = sigma + q.grow, down = sigma - q.fade;
  const double grown = pick(mask_of(up < 1.0), up, 1.0);      // std::min(1.0, σ + k2·dt)
  const double faded = pick(mask_of(0.0 < down), down, 0.0);  // std::max(0.0, σ − k1·dt)
  const double next =
      pick(mask_of(reward != 0.0), 0.0, pick(mask_of(rate < q.tau_s), grown, faded));
  const double level = pick(fresh, sigma, next);
  const double v = c + q.dt * (-q.k3 + q.k4 * hits);
  const double clamped = pick(mask_of(v < 0.0), 0.0, pick(mask_of(1.0 < v), 1.0, v));
  const double cyc = pick(fresh, c, clamped);
  sigma = level;
  c = cyc;
  k += 1.0;
  stasis = level;
  cyclic = cyc;
  if constexpr (Lambda != 0) {
    const double opened = cyc + (level - q.tau_sigma) / q.span;
    double base = pick(mask_of(level >= q.tau_sigma), opened, cyc);
    base = pick(mask_of(base < 1.0), base, 1.0);  // std::min(1.0, base)
    const double weight = Lambda == 1 ? q.w_max * base : q.w_max * (base * base);
    gate = pick(mask_of(base <= 0.0), 0.0, weight);
  }
}

// The whole update in one loop over agents, for a sensor count M known at compile time: every
// value of the state is read once and written once. Each sensor's row of the state comes as a
// pointer of its own, so that the compiler sees that the rows do not overlap.
template <int M, int Lambda>
UNSTUCK_BANK_CLONES void fused_pass(
    std::size_t n, const Constants& q, const double* __restrict s0, const double* __restrict s1,
    const double* __restrict s2,  // sensors 0, 1, 2, stride M
    const double* __restrict reward, double* __restrict k, double* __restrict sigma,
    double* __restrict c, double* __restrict prev0, double* __restrict tau0, double* __restrict e10,
    double* __restrict interval0, double* __restrict prev1, double* __restrict tau1,
    double* __restrict e11, double* __restrict interval1, double* __restrict prev2,
    double* __restrict tau2, double* __restrict e12, double* __restrict interval2,
    double* __restrict stasis, double* __restrict cyclic, double* __restrict gate) {
  for (std::size_t a = 0; a < n; ++a) {
    const Mask fresh = mask_of(k[a] == 0.0);
    const double t = k[a] * q.dt;  // static_cast<double>(k) · dt
    double change = 0.0, hits = 0.0;
    sensor_update(q, fresh, t, s0[a * M], prev0[a], tau0[a], e10[a], interval0[a], change, hits);
    if constexpr (M >= 2)
      sensor_update(q, fresh, t, s1[a * M], prev1[a], tau1[a], e11[a], interval1[a], change, hits);
    if constexpr (M >= 3)
      sensor_update(q, fresh, t, s2[a * M], prev2[a], tau2[a], e12[a], interval2[a], change, hits);
    agent_update<Lambda>(q, fresh, change, hits, reward[a], k[a], sigma[a], c[a], stasis[a],
                         cyclic[a], gate[a]);
  }
}

// Any other sensor count: one pass per sensor, then one over the agents.
UNSTUCK_BANK_CLONES void sensor_pass(std::size_t n, std::size_t m, std::size_t i,
                                     const Constants& q, const double* __restrict sensors,
                                     const double* __restrict k, double* __restrict prev,
                                     double* __restrict tau, double* __restrict e1,
                                     double* __restrict interval, double* __restrict change,
                                     double* __restrict hits) {
  for (std::size_t a = 0; a < n; ++a) {
    const Mask fresh = mask_of(k[a] == 0.0);
    const double t = k[a] * q.dt;  // static_cast<double>(k) · dt
    double sum = i == 0 ? 0.0 : change[a], count = i == 0 ? 0.0 : hits[a];
    sensor_update(q, fresh, t, sensors[a * m + i], prev[a], tau[a], e1[a], interval[a], sum, count);
    change[a] = sum;
    hits[a] = count;
  }
}

template <int Lambda>
UNSTUCK_BANK_CLONES void agent_pass(std::size_t n, const Constants& q,
                                    const double* __restrict reward,
                                    const double* __restrict change, const double* __restrict hits,
                                    double* __restrict k, double* __restrict sigma,
                                    double* __restrict c, double* __restrict stasis,
                                    double* __restrict cyclic, double* __restrict gate) {
  for (std::size_t a = 0; a < n; ++a) {
    agent_update<Lambda>(q, mask_of(k[a] == 0.0), change[a], hits[a], reward[a], k[a], sigma[a],
                         c[a], stasis[a], cyclic[a], gate[a]);
  }
}

}  // namespace

DetectorBank::DetectorBank(const DetectorParams& params, std::size_t n_agents,
                           std::size_t n_sensors)
    : params_(params), n_agents_(n_agents), n_sensors_(n_sensors) {
  params.stasis.validate(params.dt);
  params.cycle.validate(params.dt);
  params.gate.validate();
  require(n_agents >= 1, "agents", "at least 1 agent", static_cast<double>(n_agents));
  require(n_sensors >= 1, "sensors", "at least 1 sensor", static_cast<double>(n_sensors));
  constexpr std::size_t page = 4096 / sizeof(double), skew = 3 * 64 / sizeof(double);
  constexpr std::size_t limit = std::numeric_limits<std::size_t>::max() / sizeof(double) / 2;
  require(n_agents <= limit / (kPerSensor + kFields), "agents", "fewer agents",
          static_cast<double>(n_agents));
  row_stride_ = (n_agents + page - 1) / page * page + skew;
  const std::size_t rows = kPerSensor + kFields * n_sensors;
  require(n_sensors <= limit / row_stride_ / (kPerSensor + kFields), "sensors", "fewer sensors",
          static_cast<double>(n_sensors));
  storage_.assign(rows * row_stride_, 0.0);
  reset(nullptr);
}

void DetectorBank::reset(const bool* mask) {
  double* k = row(kK);
  double* sigma = row(kSigma);
  double* c = row(kC);
  for (std::size_t a = 0; a < n_agents_; ++a) {
    if (mask && !mask[a]) continue;
    k[a] = 0.0;
    sigma[a] = 0.0;
    c[a] = 0.0;
    for (std::size_t i = 0; i < n_sensors_; ++i) {
      sensor_row(kPrevious, i)[a] = 0.0;
      sensor_row(kTau, i)[a] = 0.0;
      sensor_row(kE1, i)[a] = kNaN;
      sensor_row(kInterval, i)[a] = kNaN;
    }
  }
}

void DetectorBank::bad_value(const double* sensors, const double* reward) const {
  for (std::size_t a = 0; a < n_agents_; ++a) {
    for (std::size_t i = 0; i < n_sensors_; ++i) {
      const double x = sensors[a * n_sensors_ + i];
      if (!std::isfinite(x))
        require(false, "sensors[" + std::to_string(a) + ", " + std::to_string(i) + "]",
                "a finite value", x);
    }
    if (!std::isfinite(reward[a]))
      require(false, "reward[" + std::to_string(a) + "]", "a finite value", reward[a]);
  }
  throw InvalidInput("sensors: invalid");  // not reached
}

void DetectorBank::observe(const double* sensors, const double* reward, double* stasis,
                           double* cyclic, double* gate) {
  const std::size_t n = n_agents_, m = n_sensors_;
  // The sample is checked before any state changes.
  if (any_not_finite(n * m, sensors) || any_not_finite(n, reward)) bad_value(sensors, reward);

  const StasisParams& sp = params_.stasis;
  const CycleParams& cp = params_.cycle;
  const GateParams& gp = params_.gate;
  const double dt = params_.dt;
  const Constants q{static_cast<double>(m) * dt,
                    sp.k2 * dt,
                    sp.k1 * dt,
                    sp.tau_s,
                    dt,
                    cp.alpha_tau * dt,
                    cp.window,
                    cp.k3,
                    cp.k4,
                    gp.w_max,
                    gp.tau_sigma,
                    1.0 - gp.tau_sigma};
  const int lambda = gp.lambda == 1.0 ? 1 : gp.lambda == 2.0 ? 2 : 0;
  double* const k = row(kK);
  double* const sigma = row(kSigma);
  double* const c = row(kC);
  if (m <= 3) {
    // Sensor rows past the m-th are never touched; they stand for the first.
    auto field = [&](std::size_t f, std::size_t i) { return sensor_row(f, i < m ? i : 0); };
    const double* s0 = sensors;
    const double* s1 = sensors + (m > 1 ? 1 : 0);
    const double* s2 = sensors + (m > 2 ? 2 : 0);
    auto pass = [&](auto kernel) {
      kernel(n, q, s0, s1, s2, reward, k, sigma, c, field(kPrevious, 0), field(kTau, 0),
             field(kE1, 0), field(kInterval, 0), field(kPrevious, 1), field(kTau, 1), field(kE1, 1),
             field(kInterval, 1), field(kPrevious, 2), field(kTau, 2), field(kE1, 2),
             field(kInterval, 2), stasis, cyclic, gate);
    };
    auto fused = [&]<int M>() {
      if (lambda == 1)
        pass(fused_pass<M, 1>);
      else if (lambda == 2)
        pass(fused_pass<M, 2>);
      else
        pass(fused_pass<M, 0>);
    };
    if (m == 1)
      fused.template operator()<1>();
    else if (m == 2)
      fused.template operator()<2>();
    else
      fused.template operator()<3>();
  } else {
    double* const change = row(kChange);
    double* const hits = row(kHits);
    for (std::size_t i = 0; i < m; ++i) {
      sensor_pass(n, m, i, q, sensors, k, sensor_row(kPrevious, i), sensor_row(kTau, i),
                  sensor_row(kE1, i), sensor_row(kInterval, i), change, hits);
    }
    if (lambda == 1)
      agent_pass<1>(n, q, reward, change, hits, k, sigma, c, stasis, cyclic, gate);
    else if (lambda == 2)
      agent_pass<2>(n, q, reward, change, hits, k, sigma, c, stasis, cyclic, gate);
    else
      agent_pass<0>(n, q, reward, change, hits, k, sigma, c, stasis, cyclic, gate);
  }
  if (lambda == 0) {
    for (std::size_t a = 0; a < n; ++a) gate[a] = gate_weight(gp, sigma[a], c[a]);
  }
}

}  // namespace unstuck
