#include "unstuck/stats.hpp"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/special_functions/beta.hpp>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace unstuck {

Summary summarize(std::span<const double> values) {
  Summary s;
  s.n = static_cast<long long>(values.size());
  if (s.n == 0) return s;
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n < 2) return s;
  double ss = 0.0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(s.n - 1));
  return s;
}

double incomplete_beta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return boost::math::ibeta(a, b, x);
}

double student_t_two_sided(double t, double df) {
  if (!std::isfinite(t)) return 0.0;
  // 2 P(T >= |t|), the complement taken by Boost so that a tiny p keeps its digits.
  const boost::math::students_t dist(df);
  return std::min(1.0, 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(t))));
}

double chi_squared_upper(double x, double df) {
  if (!(x > 0.0)) return 1.0;
  if (!std::isfinite(x)) return 0.0;
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(df), x));
}

double normal_two_sided(double z) {
  if (!std::isfinite(z)) return 0.0;
  const boost::math::normal dist;
  return std::min(1.0, 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(z))));
}

std::optional<WelchResult> welch_t_test(const Summary& a, const Summary& b) {
  if (a.n < 2 || b.n < 2) return std::nullopt;
  const double va = a.sd * a.sd / static_cast<double>(a.n);
  const double vb = b.sd * b.sd / static_cast<double>(b.n);
  if (va + vb == 0.0) return std::nullopt;
  WelchResult r;
  r.t = (a.mean - b.mean) / std::sqrt(va + vb);
  r.df = (va + vb) * (va + vb) /
         (va * va / static_cast<double>(a.n - 1) + vb * vb / static_cast<double>(b.n - 1));
  r.p = student_t_two_sided(r.t, r.df);
  return r;
}

std::vector<SurvivalStep> kaplan_meier(std::span<const SurvivalObservation> sample) {
  std::vector<SurvivalObservation> sorted(sample.begin(), sample.end());
  // By time; at one time, events before censorings (a subject censored at t was at risk at t).
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return a.time < b.time || (a.time == b.time && a.event && !b.event);
  });
  std::vector<SurvivalStep> curve;
  double survival = 1.0;
  std::size_t i = 0;
  while (i < sorted.size()) {
    const double t = sorted[i].time;
    const double at_risk = static_cast<double>(sorted.size() - i);
    std::size_t events = 0, j = i;
    for (; j < sorted.size() && sorted[j].time == t; ++j) events += sorted[j].event ? 1 : 0;
    if (events > 0) {
      survival *= 1.0 - static_cast<double>(events) / at_risk;
      curve.push_back({t, survival});
    }
    i = j;
  }
  return curve;
}

std::optional<double> kaplan_meier_median(std::span<const SurvivalObservation> sample) {
  for (const SurvivalStep& s : kaplan_meier(sample)) {
    if (s.survival <= 0.5) return s.time;
  }
  return std::nullopt;
}

LogRankResult stratified_log_rank(const std::vector<std::vector<SurvivalObservation>>& a,
                                  const std::vector<std::vector<SurvivalObservation>>& b) {
  if (a.size() != b.size())
    throw std::invalid_argument("stratified_log_rank: a and b have different numbers of strata");
  LogRankResult r;
  for (std::size_t k = 0; k < a.size(); ++k) {
    // The stratum's distinct event times, ascending.
    std::vector<double> times;
    for (const auto* sample : {&a[k], &b[k]}) {
      for (const SurvivalObservation& o : *sample) {
        if (o.event) times.push_back(o.time);
      }
    }
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());
    if (!times.empty()) ++r.strata;
    for (double t : times) {
      double na = 0, nb = 0, da = 0, db = 0;
      for (const SurvivalObservation& o : a[k]) {
        if (o.time >= t) ++na;
        if (o.time == t && o.event) ++da;
      }
      for (const SurvivalObservation& o : b[k]) {
        if (o.time >= t) ++nb;
        if (o.time == t && o.event) ++db;
      }
      const double n = na + nb, d = da + db;
      r.observed_a += da;
      r.expected_a += d * na / n;
      if (n > 1) r.variance += d * (na / n) * (nb / n) * (n - d) / (n - 1);
    }
  }
  if (r.variance > 0) {
    r.z = (r.observed_a - r.expected_a) / std::sqrt(r.variance);
    r.statistic = r.z * r.z;
    r.p = chi_squared_upper(r.statistic, 1.0);
  }
  return r;
}

std::vector<double> average_ranks(std::span<const double> values) {
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(values.size());
  std::size_t i = 0;
  while (i < order.size()) {
    std::size_t j = i;
    while (j + 1 < order.size() && values[order[j + 1]] == values[order[i]]) ++j;
    // Ranks i+1 .. j+1 (1-based) shared: their mean.
    const double mid = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) ranks[order[k]] = mid;
    i = j + 1;
  }
  return ranks;
}

std::optional<FriedmanResult> friedman_test(const std::vector<std::vector<double>>& data) {
  if (data.size() < 2) return std::nullopt;
  const std::size_t k = data.front().size();
  if (k < 2) return std::nullopt;
  for (const auto& block : data) {
    if (block.size() != k) return std::nullopt;
  }
  const double n = static_cast<double>(data.size()), kd = static_cast<double>(k);
  std::vector<double> rank_sums(k, 0.0);
  double squares = 0.0;  // Σ r_ij²
  for (const auto& block : data) {
    const std::vector<double> r = average_ranks(block);
    for (std::size_t j = 0; j < k; ++j) {
      rank_sums[j] += r[j];
      squares += r[j] * r[j];
    }
  }
  FriedmanResult out;
  out.blocks = static_cast<int>(data.size());
  out.treatments = static_cast<int>(k);
  out.df = kd - 1.0;
  for (double r : rank_sums) out.mean_ranks.push_back(r / n);
  const double expected = n * (kd + 1.0) / 2.0;
  double spread = 0.0;
  for (double r : rank_sums) spread += (r - expected) * (r - expected);
  const double denominator = squares - n * kd * (kd + 1.0) * (kd + 1.0) / 4.0;
  if (denominator <= 0.0) return out;  // every block tied throughout: Q = 0, p = 1
  out.statistic = (kd - 1.0) * spread / denominator;
  out.p = chi_squared_upper(out.statistic, out.df);
  return out;
}

WilcoxonResult wilcoxon_signed_rank(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size())
    throw std::invalid_argument("wilcoxon_signed_rank: x and y differ in length");
  std::vector<double> magnitude;
  std::vector<bool> positive;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = x[i] - y[i];
    if (d == 0.0) continue;
    magnitude.push_back(std::abs(d));
    positive.push_back(d > 0.0);
  }
  WilcoxonResult out;
  out.n = static_cast<int>(magnitude.size());
  if (out.n == 0) return out;
  const std::vector<double> ranks = average_ranks(magnitude);
  for (std::size_t i = 0; i < ranks.size(); ++i)
    (positive[i] ? out.w_plus : out.w_minus) += ranks[i];
  // Tie groups of |d|, for the exactness rule and the variance correction.
  std::vector<double> sorted = magnitude;
  std::sort(sorted.begin(), sorted.end());
  double tie_term = 0.0;  // Σ (t³ − t)
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i;
    while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
    const double t = static_cast<double>(j - i);
    tie_term += t * t * t - t;
    i = j;
  }
  const int n = out.n;
  const double nd = static_cast<double>(n);
  if (n <= 50 && tie_term == 0.0) {
    // Integer ranks 1..n: count[s] = the number of subsets of {1..n} whose sum is s, each of the
    // 2^n sign assignments equally likely under the null. Counts up to 2^50 are exact doubles.
    const int top = n * (n + 1) / 2;
    std::vector<double> count(static_cast<std::size_t>(top) + 1, 0.0);
    count[0] = 1.0;
    for (int r = 1; r <= n; ++r) {
      for (int s = top; s >= r; --s)
        count[static_cast<std::size_t>(s)] += count[static_cast<std::size_t>(s - r)];
    }
    const int w = static_cast<int>(std::lround(out.w_plus));
    double below = 0.0, above = 0.0;  // P(W+ <= w), P(W+ >= w), as counts
    for (int s = 0; s <= top; ++s) {
      if (s <= w) below += count[static_cast<std::size_t>(s)];
      if (s >= w) above += count[static_cast<std::size_t>(s)];
    }
    const double total = std::ldexp(1.0, n);
    out.exact = true;
    out.p = std::min(1.0, 2.0 * std::min(below, above) / total);
    return out;
  }
  const double mean = nd * (nd + 1.0) / 4.0;
  const double variance = nd * (nd + 1.0) * (2.0 * nd + 1.0) / 24.0 - tie_term / 48.0;
  out.z = variance > 0.0 ? (out.w_plus - mean) / std::sqrt(variance) : 0.0;
  out.p = variance > 0.0 ? normal_two_sided(out.z) : 1.0;
  return out;
}

std::vector<double> holm_adjust(std::span<const double> p) {
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> adjusted(m);
  double running = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - i) * p[order[i]]));
    adjusted[order[i]] = running;
  }
  return adjusted;
}

double quantile_sorted(std::span<const double> sorted, double q) {
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace unstuck
