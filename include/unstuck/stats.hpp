// Summary statistics and the tests the outputs report: Welch's unequal-variance t-test
// (`reproduce`), and for `unstuck benchmark` the Kaplan–Meier estimate, average ranks, the
// Friedman test, the Wilcoxon signed-rank test, Holm's correction and a percentile bootstrap.
// Tail probabilities come from Boost.Math's distributions.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace unstuck {

struct Summary {
  long long n = 0;
  double mean = 0.0;
  double sd = 0.0;  ///< sample standard deviation (n − 1 in the denominator); 0 if n < 2
};
Summary summarize(std::span<const double> values);

struct WelchResult {
  double t = 0.0;   ///< (mean_a − mean_b) / sqrt(sd_a²/n_a + sd_b²/n_b)
  double df = 0.0;  ///< Welch–Satterthwaite degrees of freedom
  double p = 1.0;   ///< two-sided p-value
};
/// Welch's t-test; nullopt if either sample has fewer than 2 values or both have zero variance.
std::optional<WelchResult> welch_t_test(const Summary& a, const Summary& b);

/// Regularised incomplete beta function I_x(a, b), a, b > 0, x in [0, 1] (boost::math::ibeta).
double incomplete_beta(double a, double b, double x);

/// Two-sided tail probability P(|T| >= |t|) of Student's t with df degrees of freedom.
double student_t_two_sided(double t, double df);

/// Upper tail P(X >= x) of the chi-squared distribution with df degrees of freedom.
double chi_squared_upper(double x, double df);

/// Two-sided tail probability P(|Z| >= |z|) of the standard normal distribution.
double normal_two_sided(double z);

/// One subject of a survival sample: the time it was last seen, and whether the event (for a
/// trial: finding all food) happened then (true) or the subject was censored (false).
struct SurvivalObservation {
  double time = 0.0;
  bool event = false;
};

/// One drop of a Kaplan–Meier curve: from `time` on, the estimated survival is `survival`.
struct SurvivalStep {
  double time = 0.0;
  double survival = 1.0;
};

/// The Kaplan–Meier product-limit estimate (Kaplan and Meier 1958): at each distinct event time
/// t, S falls by the factor 1 − d/n, d the events at t and n the subjects still at risk (time
/// >= t; a subject censored at t counts as at risk at t). One step per distinct event time, in
/// increasing order; S is 1 before the first.
std::vector<SurvivalStep> kaplan_meier(std::span<const SurvivalObservation> sample);

/// The Kaplan–Meier median: the first event time at which S drops to 0.5 or below; nullopt if
/// it never does (more than half the sample is censored before the curve gets there).
std::optional<double> kaplan_meier_median(std::span<const SurvivalObservation> sample);

/// The log-rank test of two survival samples stratified over blocks (Mantel 1966; Collett,
/// Modelling Survival Data in Medical Research, 3rd ed., 2015, §2.6 and §3.9 for strata): in
/// each stratum, at each distinct event time t of the pooled sample, with n_a and n at risk in a
/// and in both (time >= t), d_a and d events in a and in both, a's excess of events is
/// d_a − d n_a / n and its hypergeometric variance d (n_a / n)(1 − n_a / n)(n − d)/(n − 1);
/// both are summed over the times and the strata. chi² = U² / V with 1 degree of freedom.
/// Without ties and with one stratum, this is scipy.stats.logrank's statistic.
struct LogRankResult {
  int strata = 0;          ///< strata with at least one event
  double observed_a = 0;   ///< events in a
  double expected_a = 0;   ///< their expectation under the null
  double variance = 0;     ///< V
  double z = 0;            ///< (observed_a − expected_a) / sqrt(V); > 0: a's events come sooner
  double statistic = 0;    ///< z², chi-squared with 1 df
  double p = 1;            ///< two-sided; 1 when V = 0
};
/// a[k] and b[k] are stratum k's samples; throws std::invalid_argument if their counts differ.
LogRankResult stratified_log_rank(const std::vector<std::vector<SurvivalObservation>>& a,
                                  const std::vector<std::vector<SurvivalObservation>>& b);

/// The ranks of `values` from 1 (the smallest) to n, tied values sharing the mean of the ranks
/// they span ("midranks").
std::vector<double> average_ranks(std::span<const double> values);

struct FriedmanResult {
  int blocks = 0;                  ///< n
  int treatments = 0;              ///< k
  double statistic = 0;            ///< Friedman's chi-squared, corrected for ties
  double df = 0;                   ///< k − 1
  double p = 1;                    ///< upper chi-squared tail at df
  std::vector<double> mean_ranks;  ///< per treatment, rank 1 the smallest value of a block
};
/// The Friedman test (Friedman 1937) of `data[block][treatment]`: the values are ranked within
/// each block (midranks for ties), and with R_j the rank sum of treatment j,
///   Q = (k − 1) Σ_j (R_j − n(k + 1)/2)² / (Σ_ij r_ij² − n k (k + 1)² / 4),
/// which is 12/(n k (k + 1)) Σ_j R_j² − 3 n (k + 1) without ties (Conover, Practical
/// Nonparametric Statistics, 3rd ed., 1999, §5.8). p from the chi-squared distribution with
/// k − 1 degrees of freedom. A sample every block of which is tied throughout has Q = 0, p = 1.
/// nullopt with fewer than 2 blocks or 2 treatments, or blocks of unequal lengths.
std::optional<FriedmanResult> friedman_test(const std::vector<std::vector<double>>& data);

struct WilcoxonResult {
  int n = 0;           ///< pairs with a non-zero difference (the others are dropped)
  double w_plus = 0;   ///< sum of the ranks of |x − y| over the pairs with x > y
  double w_minus = 0;  ///< over the pairs with x < y
  bool exact = false;  ///< p from the exact null distribution (else the normal approximation)
  double z = 0;        ///< (W+ − n(n + 1)/4) / sd, for the normal approximation (0 if exact)
  double p = 1;        ///< two-sided
};
/// The Wilcoxon signed-rank test (Wilcoxon 1945) of the pairs (x[i], y[i]), two-sided. Zero
/// differences are dropped (Wilcoxon's own treatment); the absolute differences are ranked with
/// midranks. With n <= 50 and no tied absolute differences, p is exact: 2 min(P(W+ <= w),
/// P(W+ >= w)), capped at 1, from the count of the 2^n sign assignments; otherwise the normal
/// approximation with the tie-corrected variance n(n + 1)(2n + 1)/24 − Σ(t³ − t)/48 and no
/// continuity correction (Hollander, Wolfe and Chicken, Nonparametric Statistical Methods,
/// 3rd ed., 2014, §3.1; scipy.stats.wilcoxon's defaults). n = 0 gives p = 1.
/// Throws std::invalid_argument if x and y differ in length.
WilcoxonResult wilcoxon_signed_rank(std::span<const double> x, std::span<const double> y);

/// Holm's step-down adjustment (Holm 1979) of m p-values, in their order: with p_(1) <= ... <=
/// p_(m), the adjusted p_(i) is max over j <= i of min(1, (m − j + 1) p_(j)).
std::vector<double> holm_adjust(std::span<const double> p);

/// A (1 − alpha) percentile bootstrap interval (Efron and Tibshirani, An Introduction to the
/// Bootstrap, 1993, ch. 13).
struct Interval {
  double low = 0;
  double high = 0;
};

/// The `q` quantile (0 <= q <= 1) of sorted values, interpolated linearly between order
/// statistics (Hyndman and Fan's type 7, R's default). values must not be empty.
double quantile_sorted(std::span<const double> sorted, double q);

}  // namespace unstuck
