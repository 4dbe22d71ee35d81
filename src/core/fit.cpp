// fit_detectors: the rules of docs/spec/fitting.md. Each search below runs a cheap model of one
// detector's level on quantities measured once with the public detector classes (change rates,
// similar-interval hits) or the class itself (the recurrence detector); every figure in the
// report is then measured again by running the three classes with the fitted constants.
#include "unstuck/fit.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "unstuck/error.hpp"

namespace unstuck {
namespace {

// The fixed parts of the rules (docs/spec/fitting.md says why each is what it is).
constexpr double kStasisRiseShare = 0.9;        // a still stream flags after 0.9 D
constexpr double kStasisFallRatio = 2.0;        // k1 = 2 k2, the paper's ratio
constexpr double kStillShareCap = 0.5;          // τ_s at most the median change rate
constexpr double kThresholdRate = 2.0;          // α_τ = 2 / D
constexpr double kWindowQuantile = 0.05;        // w: 5 % of normal interval changes are below it
constexpr double kRisePerHit = 0.4;             // each similar interval raises c by 0.4 θ
constexpr double kCycleFloorTimes = 10.0;       // k3 >= θ / (10 D)
constexpr long long kRecurrenceSlots = 32;      // M
constexpr double kRecurrenceMemoryShare = 0.5;  // M S Δt ≈ D / 2
constexpr double kRecurrenceLagShare = 0.125;   // L = D / 8
constexpr double kRecurrenceRiseShare = 0.3;    // r rises to θ in 0.3 D of returning checks
constexpr double kChordNoiseQuantile = 0.9;
constexpr double kChordLengthShare = 0.05;  // ε0 >= 5 % of the median chord length
constexpr double kExcursionTimes = 2.0;     // η = max(2 ε, median chord length)

std::string text(double value) {
  char number[64];
  const auto end = std::to_chars(number, number + sizeof number, value).ptr;
  return std::string(number, end);
}

// A percentage with three significant digits, e.g. "1.23 %".
std::string percent(double share) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3g %%", 100.0 * share);
  return buffer;
}

// The q-quantile of values (nearest rank; values reordered; 0 if empty).
double quantile(std::vector<double>& values, double q) {
  if (values.empty()) return 0.0;
  auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  rank = std::clamp<std::size_t>(rank, 1, values.size()) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank),
                   values.end());
  return values[rank];
}

std::size_t steps_of(const Recording& r, std::size_t n) {
  return r.sensors.size() / n;
}

const double* row(const Recording& r, std::size_t n, std::size_t k) {
  return r.sensors.data() + k * n;
}

double reward_at(const Recording& r, std::size_t k) {
  return r.reward.empty() ? 0.0 : r.reward[k];
}

// Checks every recording, naming the first bad one.
void check_recordings(std::span<const Recording> recordings, std::size_t n) {
  require(n >= 1, "n_sensors", "at least 1", static_cast<double>(n));
  if (recordings.empty()) throw InvalidInput("recordings: expected at least one, got none");
  for (std::size_t j = 0; j < recordings.size(); ++j) {
    const Recording& r = recordings[j];
    const std::string name = "recording " + std::to_string(j);
    if (r.sensors.size() % n != 0)
      throw InvalidInput(name + ": expected a multiple of " + std::to_string(n) +
                         " sensor values (steps x n_sensors), got " +
                         std::to_string(r.sensors.size()));
    const std::size_t steps = steps_of(r, n);
    if (steps < 2)
      throw InvalidInput(name + ": expected at least 2 steps, got " + std::to_string(steps));
    if (!r.reward.empty() && r.reward.size() != steps)
      throw InvalidInput(name + ": expected no reward or one per step (" + std::to_string(steps) +
                         "), got " + std::to_string(r.reward.size()));
    for (std::size_t k = 0; k < steps; ++k) {
      for (std::size_t i = 0; i < n; ++i) {
        const double v = r.sensors[k * n + i];
        if (!std::isfinite(v))
          throw InvalidInput(name + ", step " + std::to_string(k) + ", sensor " +
                             std::to_string(i) + ": expected a finite value, got " + text(v));
      }
      if (!r.reward.empty() && !std::isfinite(r.reward[k]))
        throw InvalidInput(name + ", step " + std::to_string(k) +
                           ", reward: expected a finite value, got " + text(r.reward[k]));
    }
  }
}

// The Wilson score interval (95 %) on flagged / steps with both counted in runs of `run` steps.
void set_interval(FalseAlarms& f, double run) {
  f.rate = f.steps > 0 ? static_cast<double>(f.flagged) / static_cast<double>(f.steps) : 0.0;
  if (f.steps == 0) return;
  const double n = std::max(1.0, static_cast<double>(f.steps) / run);
  const double p = f.rate;
  const double z = 1.959963984540054;
  const double den = 1.0 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / den;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / den;
  f.low = std::max(0.0, centre - half);
  f.high = std::min(1.0, centre + half);
}

// ---- Stasis ---------------------------------------------------------------------------------

// The stasis level's flags on one sequence of change rates (the spec's update with τ_s, k1, k2):
// counts the steps with σ > level.
long long stasis_flags(const std::vector<double>& rates, const std::vector<char>& rewarded,
                       const std::vector<char>& first, double tau_s, double up, double down,
                       double level) {
  long long flagged = 0;
  double sigma = 0.0;
  for (std::size_t k = 0; k < rates.size(); ++k) {
    if (first[k])
      sigma = 0.0;
    else if (rewarded[k])
      sigma = 0.0;
    else if (rates[k] < tau_s)
      sigma = std::min(1.0, sigma + up);
    else
      sigma = std::max(0.0, sigma - down);
    flagged += sigma > level;
  }
  return flagged;
}

struct StasisFit {
  StasisParams params;
  double still_share = 0.0;
  bool reached = true;
  double best = 0.0;
};

StasisFit fit_stasis(std::span<const Recording> train, std::size_t n, double dt,
                     const FitOptions& o, double target) {
  // Change rates as the stasis detector computes them (its last_rate()).
  std::vector<double> rates;
  std::vector<char> rewarded, first;
  for (const Recording& r : train) {
    StasisDetector probe(StasisParams{}, n, dt);
    const std::size_t steps = steps_of(r, n);
    for (std::size_t k = 0; k < steps; ++k) {
      probe.observe({row(r, n, k), n}, reward_at(r, k));
      rates.push_back(probe.last_rate());
      rewarded.push_back(reward_at(r, k) != 0.0);
      first.push_back(k == 0);
    }
  }
  StasisFit fit;
  fit.params.k2 = o.flag_level / (kStasisRiseShare * o.detection_time);
  fit.params.k1 = kStasisFallRatio * fit.params.k2;
  const double up = fit.params.k2 * dt, down = fit.params.k1 * dt;
  const auto limit = static_cast<long long>(target * static_cast<double>(rates.size()));

  // Candidates: the distinct rates of the steps after the first of each recording, ascending;
  // τ_s = u[j] makes exactly the steps with rates below u[j] still. Flags grow with j.
  std::vector<double> u;
  for (std::size_t k = 0; k < rates.size(); ++k)
    if (!first[k]) u.push_back(rates[k]);
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end()), u.end());
  auto tau_at = [&](std::size_t j) {
    if (j < u.size()) return u[j];
    return u.empty() || u.back() == 0.0 ? std::numeric_limits<double>::min() : 2.0 * u.back();
  };
  auto flags_at = [&](std::size_t j) {
    return stasis_flags(rates, rewarded, first, tau_at(j), up, down, o.flag_level);
  };
  // τ_s must be above 0, so that a stream that stops changing is still.
  std::size_t lo = !u.empty() && u[0] == 0.0 ? 1 : 0;
  std::size_t best = lo;
  const long long at_lo = flags_at(lo);
  if (at_lo > limit) {
    fit.reached = false;
    fit.best = static_cast<double>(at_lo) / static_cast<double>(rates.size());
  } else {
    // The largest j: at most the median change rate of the training steps.
    std::vector<double> moving;
    for (std::size_t k = 0; k < rates.size(); ++k)
      if (!first[k]) moving.push_back(rates[k]);
    const double cap = quantile(moving, kStillShareCap);
    std::size_t hi = std::max<std::size_t>(
        lo, static_cast<std::size_t>(std::lower_bound(u.begin(), u.end(), cap) - u.begin()));
    if (flags_at(hi) <= limit) {
      best = hi;
    } else {
      // Invariant: flags(lo) <= limit < flags(hi).
      while (hi - lo > 1) {
        const std::size_t mid = lo + (hi - lo) / 2;
        (flags_at(mid) <= limit ? lo : hi) = mid;
      }
      best = lo;
    }
  }
  fit.params.tau_s = tau_at(best);
  std::size_t still = 0;
  for (std::size_t k = 0; k < rates.size(); ++k) still += !first[k] && rates[k] < fit.params.tau_s;
  fit.still_share = static_cast<double>(still) / static_cast<double>(rates.size());
  return fit;
}

// ---- Cycle ------------------------------------------------------------------------------------

// The steps with similar-interval hits (and each recording's first step, where c starts at 0):
// between them c only decays, and once it is 0 it stays 0, so the model skips those steps.
struct HitSteps {
  std::vector<std::size_t> step;  // ascending
  std::vector<int> hits;          // hits at that step; -1 marks a recording's first step
  std::size_t total = 0;          // steps in all
};

// The cycle level's flags (the spec's update of c with k3, k4) on the hits.
long long cycle_flags(const HitSteps& h, double dt, double k3, double k4, double level) {
  long long flagged = 0;
  double c = 0.0;
  for (std::size_t e = 0; e < h.step.size(); ++e) {
    c = h.hits[e] < 0 ? 0.0 : std::clamp(c + dt * (-k3 + k4 * h.hits[e]), 0.0, 1.0);
    flagged += c > level;
    const std::size_t end = e + 1 < h.step.size() ? h.step[e + 1] : h.total;
    for (std::size_t k = h.step[e] + 1; k < end && c > 0.0; ++k) {
      c = std::clamp(c + dt * -k3, 0.0, 1.0);
      flagged += c > level;
    }
  }
  return flagged;
}

struct CycleFit {
  CycleParams params;
  double event_interval = 0.0;
  bool reached = true;
  double best = 0.0;
};

CycleFit fit_cycle(std::span<const Recording> train, std::size_t n, double dt, const FitOptions& o,
                   double target) {
  CycleFit fit;
  const double d = o.detection_time;
  fit.params.alpha_tau = kThresholdRate / d;

  // The events (upward crossings of each sensor's adaptive threshold) as the detector sees them:
  // its threshold before the update against the previous and the new sample.
  std::vector<double> intervals, changes;  // in steps
  std::size_t total = 0;
  for (const Recording& r : train) {
    CycleDetector probe(fit.params, n, dt);
    const std::size_t steps = steps_of(r, n);
    total += steps;
    std::vector<long long> last(n, -1);
    std::vector<double> previous(n, 0.0);
    for (std::size_t k = 0; k < steps; ++k) {
      if (k > 0) {
        for (std::size_t i = 0; i < n; ++i) {
          const double tau = probe.threshold(i);
          if (row(r, n, k - 1)[i] < tau && row(r, n, k)[i] >= tau) {
            if (last[i] >= 0) {
              const double interval = static_cast<double>(k - static_cast<std::size_t>(last[i]));
              if (previous[i] > 0) changes.push_back(std::fabs(interval - previous[i]));
              intervals.push_back(interval);
              previous[i] = interval;
            }
            last[i] = static_cast<long long>(k);
          }
        }
      }
      probe.observe({row(r, n, k), n});
    }
  }
  // w halfway between two whole numbers of steps: intervals are whole numbers of steps, so a
  // difference of intervals is never within rounding of w.
  if (!intervals.empty()) fit.event_interval = quantile(intervals, 0.5) * dt;
  if (!changes.empty()) {
    const double q = quantile(changes, kWindowQuantile);
    fit.params.window = (std::floor(q) + 0.5) * dt;
  } else {
    fit.params.window = (std::floor(0.25 * d / dt) + 0.5) * dt;
  }

  // Similar-interval hits per step: they depend on α_τ and w only, not on k3 and k4.
  HitSteps hits;
  hits.total = total;
  std::size_t offset = 0;
  for (const Recording& r : train) {
    CycleDetector probe(fit.params, n, dt);
    const std::size_t steps = steps_of(r, n);
    for (std::size_t k = 0; k < steps; ++k) {
      probe.observe({row(r, n, k), n});
      if (k == 0 || probe.last_hits() > 0) {
        hits.step.push_back(offset + k);
        hits.hits.push_back(k == 0 ? -1 : probe.last_hits());
      }
    }
    offset += steps;
  }
  fit.params.k4 = kRisePerHit * o.flag_level / dt;
  const double floor = o.flag_level / (kCycleFloorTimes * d);
  const auto limit = static_cast<long long>(target * static_cast<double>(total));
  auto flags_at = [&](double k3) { return cycle_flags(hits, dt, k3, fit.params.k4, o.flag_level); };
  if (flags_at(floor) <= limit) {
    fit.params.k3 = floor;
  } else {
    // At k3 = n k4 no step can raise c. Bisection on log k3 between the floor and there.
    double lo = std::log(floor), hi = std::log(fit.params.k4 * static_cast<double>(n));
    if (flags_at(std::exp(hi)) > limit) {  // not reached (c cannot rise here: not expected)
      fit.reached = false;
      fit.best = static_cast<double>(flags_at(std::exp(hi))) / static_cast<double>(total);
    }
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (flags_at(std::exp(mid)) <= limit ? hi : lo) = mid;
    }
    fit.params.k3 = std::exp(hi);
  }
  return fit;
}

// ---- Recurrence -------------------------------------------------------------------------------

struct RecurrenceFit {
  RecurrenceParams params;
  double chord_noise = 0.0;
  bool reached = true;
  double best = 0.0;
};

long long recurrence_flags(const RecurrenceParams& p, std::span<const Recording> train,
                           std::size_t n, double dt, double level) {
  long long flagged = 0;
  for (const Recording& r : train) {
    RecurrenceDetector det(p, n, dt);
    const std::size_t steps = steps_of(r, n);
    for (std::size_t k = 0; k < steps; ++k) flagged += det.observe({row(r, n, k), n}) > level;
  }
  return flagged;
}

RecurrenceFit fit_recurrence(std::span<const Recording> train, std::size_t n, double dt,
                             const FitOptions& o, double target) {
  RecurrenceFit fit;
  RecurrenceParams& p = fit.params;
  const double d = o.detection_time;
  p.slots = kRecurrenceSlots;
  const double stride =
      std::round(kRecurrenceMemoryShare * d / (static_cast<double>(p.slots) * dt));
  p.stride = static_cast<long long>(std::clamp(stride, 1.0, 1e6));
  p.lag = kRecurrenceLagShare * d;
  p.growth = o.flag_level / (kRecurrenceRiseShare * d);
  p.decay = p.growth;

  // The chords between successive checks (samples S−1, 2S−1, ...): each sample's RMS distance
  // to the chord it lies in, and each chord's RMS length.
  const auto S = static_cast<std::size_t>(p.stride);
  std::vector<double> deviations, lengths;
  std::vector<double> v(n), w(n);
  const double nn = static_cast<double>(n);
  for (const Recording& r : train) {
    const std::size_t steps = steps_of(r, n);
    for (std::size_t b = 2 * S - 1; b < steps; b += S) {
      const double* a = row(r, n, b - S);
      const double* e = row(r, n, b);
      double V = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        v[i] = e[i] - a[i];
        V += v[i] * v[i];
      }
      lengths.push_back(std::sqrt(V / nn));
      const double u = V > 0 ? 1.0 / V : 0.0;
      for (std::size_t k = b - S + 1; k < b; ++k) {
        const double* s = row(r, n, k);
        double dot = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          w[i] = s[i] - a[i];
          dot += w[i] * v[i];
        }
        const double t = std::clamp(dot * u, 0.0, 1.0);
        double dist = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          const double rest = w[i] - t * v[i];
          dist += rest * rest;
        }
        deviations.push_back(std::sqrt(dist / nn));
      }
    }
  }
  fit.chord_noise = quantile(deviations, kChordNoiseQuantile);
  const double chord = quantile(lengths, 0.5);
  double eps = std::max(fit.chord_noise, kChordLengthShare * chord);
  if (!(eps > 0.0)) eps = std::numeric_limits<double>::min();  // a stream that never moves
  auto with = [&](double e) {
    RecurrenceParams q = p;
    q.tolerance = e;
    q.excursion = std::max(kExcursionTimes * e, chord);
    return q;
  };
  std::size_t total = 0;
  for (const Recording& r : train) total += steps_of(r, n);
  const auto limit = static_cast<long long>(target * static_cast<double>(total));
  // Halve ε until the flags are within the target, then try the midpoint (in log) above.
  long long flags = recurrence_flags(with(eps), train, n, dt, o.flag_level);
  int halvings = 0;
  while (flags > limit && halvings < 40) {
    eps *= 0.5;
    ++halvings;
    flags = recurrence_flags(with(eps), train, n, dt, o.flag_level);
  }
  if (flags > limit) {
    fit.reached = false;
    fit.best = static_cast<double>(flags) / static_cast<double>(total);
  } else if (halvings > 0) {
    const double up = eps * std::sqrt(2.0);
    if (recurrence_flags(with(up), train, n, dt, o.flag_level) <= limit) eps = up;
  }
  p = with(eps);
  return fit;
}

}  // namespace

void FitOptions::validate(double dt) const {
  require(std::isfinite(dt) && dt > 0.0, "dt", "a finite value > 0", dt);
  require(std::isfinite(false_alarm_rate) && false_alarm_rate > 0.0 && false_alarm_rate < 1.0,
          "false_alarm_rate", "a value in (0, 1)", false_alarm_rate);
  require(std::isfinite(detection_time) && detection_time >= 10.0 * dt, "detection_time",
          "a stated time in seconds of at least 10 steps (10*dt = " + text(10.0 * dt) + " s)",
          detection_time);
  require(std::isfinite(flag_level) && flag_level > 0.0 && flag_level < 1.0, "flag_level",
          "a value in (0, 1)", flag_level);
  require(std::isfinite(holdout) && holdout >= 0.0 && holdout <= 0.9, "holdout",
          "a value in [0, 0.9]", holdout);
  require(std::isfinite(margin) && margin > 0.0 && margin <= 1.0, "margin", "a value in (0, 1]",
          margin);
}

FlagRates flag_rates(const DetectorParams& params, std::span<const Recording> recordings,
                     std::size_t n, double flag_level, double detection_time) {
  check_recordings(recordings, n);
  FlagRates f;
  for (const Recording& r : recordings) {
    StasisDetector stasis(params.stasis, n, params.dt);
    CycleDetector cycle(params.cycle, n, params.dt);
    RecurrenceDetector recurrence(params.recurrence, n, params.dt);
    const std::size_t steps = steps_of(r, n);
    for (std::size_t k = 0; k < steps; ++k) {
      const std::span<const double> s{row(r, n, k), n};
      const bool a = stasis.observe(s, reward_at(r, k)) > flag_level;
      const bool b = cycle.observe(s) > flag_level;
      const bool c = recurrence.observe(s) > flag_level;
      f.stasis.flagged += a;
      f.cycle.flagged += b;
      f.recurrence.flagged += c;
      f.any.flagged += a || b || c;
    }
    for (FalseAlarms* x : {&f.stasis, &f.cycle, &f.recurrence, &f.any})
      x->steps += static_cast<long long>(steps);
  }
  const double run = std::max(1.0, std::round(detection_time / params.dt));
  for (FalseAlarms* x : {&f.stasis, &f.cycle, &f.recurrence, &f.any}) set_interval(*x, run);
  return f;
}

FitResult fit_detectors(std::span<const Recording> recordings, std::size_t n, double dt,
                        const FitOptions& o) {
  o.validate(dt);
  check_recordings(recordings, n);

  // Several recordings: the last round(holdout · m) of them (at least one, when holdout > 0)
  // are held out whole, so that the check sees what differs from one recording to the next.
  // One recording: its last ⌊holdout · N⌋ steps are.
  std::vector<Recording> train, held;
  const std::size_t m = recordings.size();
  if (m >= 2) {
    std::size_t kept = o.holdout > 0.0 ? static_cast<std::size_t>(std::max(
                                             1.0, std::round(o.holdout * static_cast<double>(m))))
                                       : 0;
    kept = std::min(kept, m - 1);
    train.assign(recordings.begin(), recordings.end() - static_cast<std::ptrdiff_t>(kept));
    held.assign(recordings.end() - static_cast<std::ptrdiff_t>(kept), recordings.end());
  } else {
    const Recording& r = recordings[0];
    const std::size_t steps = steps_of(r, n);
    auto kept = static_cast<std::size_t>(std::floor(o.holdout * static_cast<double>(steps)));
    if (steps - kept < 2 || kept < 2) kept = 0;
    const std::size_t fitted = steps - kept;
    train.push_back(
        {r.sensors.first(fitted * n), r.reward.empty() ? r.reward : r.reward.first(fitted)});
    if (kept > 0)
      held.push_back(
          {r.sensors.subspan(fitted * n), r.reward.empty() ? r.reward : r.reward.subspan(fitted)});
  }

  FitResult result;
  FitReport& report = result.report;
  report.budget = o.false_alarm_rate;
  report.target = o.margin * o.false_alarm_rate / 3.0;

  DetectorParams& p = result.params;
  p.dt = dt;
  p.gate.tau_sigma = o.flag_level;
  const StasisFit stasis = fit_stasis(train, n, dt, o, report.target);
  const CycleFit cycle = fit_cycle(train, n, dt, o, report.target);
  const RecurrenceFit recurrence = fit_recurrence(train, n, dt, o, report.target);
  p.stasis = stasis.params;
  p.cycle = cycle.params;
  p.recurrence = recurrence.params;
  report.still_share = stasis.still_share;
  report.event_interval = cycle.event_interval;
  report.longest_cycle = p.cycle.k3 > 0 ? p.cycle.k4 * dt / p.cycle.k3 : 0.0;
  report.chord_noise = recurrence.chord_noise;

  report.training = flag_rates(p, train, n, o.flag_level, o.detection_time);
  if (!held.empty()) report.held_out = flag_rates(p, held, n, o.flag_level, o.detection_time);

  std::vector<std::string> misses;
  if (!stasis.reached)
    misses.push_back("the stasis detector flags " + percent(stasis.best) +
                     " of the training steps even at the smallest change-rate threshold (the "
                     "recording stays still for longer than the detection time)");
  if (!cycle.reached)
    misses.push_back("the cycle detector flags " + percent(cycle.best) + " of the training steps");
  if (!recurrence.reached)
    misses.push_back("the recurrence detector flags " + percent(recurrence.best) +
                     " of the training steps at the smallest tolerance tried (the recording "
                     "repeats itself)");
  if (held.empty()) {
    misses.push_back("no held-out steps to check the fit on (holdout " + text(o.holdout) + ")");
  } else if (report.held_out.any.rate > o.false_alarm_rate) {
    misses.push_back("on the held-out steps the detectors flag " +
                     percent(report.held_out.any.rate) + " (95 % interval " +
                     percent(report.held_out.any.low) + " to " + percent(report.held_out.any.high) +
                     "), above the budget of " + percent(o.false_alarm_rate));
  }
  report.reached = misses.empty();
  for (std::size_t i = 0; i < misses.size(); ++i) report.message += (i ? "; " : "") + misses[i];
  return result;
}

}  // namespace unstuck
