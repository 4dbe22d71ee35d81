// Summary statistics, Welch's t-test, Student's t tail and the regularised incomplete beta.
#include "unstuck/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace unstuck {
namespace {

TEST(Stats, SummarizeMeanAndSampleSd) {
  const std::vector<double> x{2, 4, 4, 4, 5, 5, 7, 9};
  const Summary s = summarize(x);
  EXPECT_EQ(s.n, 8);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, std::sqrt(32.0 / 7.0), 1e-14);  // n - 1 in the denominator
  const Summary one = summarize(std::vector<double>{3.5});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.mean, 3.5);
  EXPECT_EQ(one.sd, 0.0);
  const Summary none = summarize(std::vector<double>{});
  EXPECT_EQ(none.n, 0);
  EXPECT_EQ(none.mean, 0.0);
}

TEST(Stats, WelchHandComputed) {
  // a: n 5, mean 10, sd 2; b: n 8, mean 12, sd 3.
  // se² = 4/5 + 9/8 = 1.925; t = -2 / sqrt(1.925) = -1.44149994...
  // df = 1.925² / ((4/5)²/4 + (9/8)²/7) = 10.8731988...
  const auto r = welch_t_test({5, 10.0, 2.0}, {8, 12.0, 3.0});
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->t, -2.0 / std::sqrt(1.925), 1e-14);
  EXPECT_NEAR(r->t, -1.4414999403128943, 1e-12);
  EXPECT_NEAR(r->df, 10.873198847262248, 1e-10);
  // Two-sided p by numerical integration of the t density (Simpson, independent code).
  EXPECT_NEAR(r->p, 0.1776178462470982, 1e-8);
  // Swapping the samples negates t and keeps df and p.
  const auto s = welch_t_test({8, 12.0, 3.0}, {5, 10.0, 2.0});
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->t, -r->t, 1e-14);
  EXPECT_NEAR(s->df, r->df, 1e-12);
  EXPECT_NEAR(s->p, r->p, 1e-14);
}

TEST(Stats, WelchEqualVariancesAndSizesGivesPooledDf) {
  // Equal n and sd: df = 2(n - 1), t = (ma - mb) / (sd sqrt(2/n)).
  const auto r = welch_t_test({10, 3.0, 1.5}, {10, 2.0, 1.5});
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->df, 18.0, 1e-12);
  EXPECT_NEAR(r->t, 1.0 / (1.5 * std::sqrt(0.2)), 1e-13);
  const auto same = welch_t_test({10, 3.0, 1.5}, {10, 3.0, 1.5});
  ASSERT_TRUE(same);
  EXPECT_EQ(same->t, 0.0);
  EXPECT_NEAR(same->p, 1.0, 1e-14);
}

TEST(Stats, WelchNeedsTwoValuesAndSomeVariance) {
  EXPECT_FALSE(welch_t_test({1, 3.0, 0.0}, {10, 2.0, 1.0}));
  EXPECT_FALSE(welch_t_test({10, 3.0, 1.0}, {0, 0.0, 0.0}));
  EXPECT_FALSE(welch_t_test({5, 3.0, 0.0}, {5, 2.0, 0.0}));
  EXPECT_TRUE(welch_t_test({5, 3.0, 0.0}, {5, 2.0, 1.0}));
}

TEST(Stats, WelchFromRawSamples) {
  const std::vector<double> a{19, 22, 16, 29, 24};
  const std::vector<double> b{20, 11, 17, 12};
  // Means 22 and 15; variances 98/4 = 24.5 and 54/3 = 18 (hand-computed).
  const Summary sa = summarize(a), sb = summarize(b);
  EXPECT_DOUBLE_EQ(sa.mean, 22.0);
  EXPECT_DOUBLE_EQ(sb.mean, 15.0);
  EXPECT_NEAR(sa.sd * sa.sd, 24.5, 1e-12);
  EXPECT_NEAR(sb.sd * sb.sd, 18.0, 1e-12);
  const auto r = welch_t_test(sa, sb);
  ASSERT_TRUE(r);
  const double se2 = 24.5 / 5 + 18.0 / 4;
  EXPECT_NEAR(r->t, 7.0 / std::sqrt(se2), 1e-12);
  EXPECT_NEAR(r->df, se2 * se2 / ((24.5 / 5) * (24.5 / 5) / 4 + (18.0 / 4) * (18.0 / 4) / 3),
              1e-10);
  EXPECT_GT(r->p, 0.0);
  EXPECT_LT(r->p, 1.0);
}

TEST(Stats, StudentTAgainstTableValues) {
  // Critical values from t tables: two-sided 5%.
  EXPECT_NEAR(student_t_two_sided(2.228, 10), 0.05, 2e-5);
  EXPECT_NEAR(student_t_two_sided(2.228, 10), 0.050011771817, 1e-9);
  EXPECT_NEAR(student_t_two_sided(1.96, 1e6), 0.05, 1e-4);
  EXPECT_NEAR(student_t_two_sided(1.96, 1e6), 0.04999606810, 1e-8);
  EXPECT_NEAR(student_t_two_sided(12.706, 1), 0.05, 1e-4);
  EXPECT_NEAR(student_t_two_sided(2.776, 4), 0.05, 1e-4);
  EXPECT_NEAR(student_t_two_sided(3.169, 10), 0.01, 1e-4);  // two-sided 1%
  EXPECT_NEAR(student_t_two_sided(2.0, 5), 0.1019394788, 1e-8);
}

TEST(Stats, StudentTClosedForms) {
  for (const double t : {0.0, 0.3, 1.0, 2.5, 10.0, 100.0}) {
    // df = 1 is the Cauchy distribution; df = 2 has p = 1 - |t| / sqrt(t² + 2).
    EXPECT_NEAR(student_t_two_sided(t, 1), 1.0 - 2.0 / std::numbers::pi * std::atan(t), 1e-12)
        << "t " << t;
    EXPECT_NEAR(student_t_two_sided(t, 2), 1.0 - t / std::sqrt(t * t + 2.0), 1e-12) << "t " << t;
    EXPECT_NEAR(student_t_two_sided(-t, 7), student_t_two_sided(t, 7), 1e-15);  // symmetric
  }
  EXPECT_NEAR(student_t_two_sided(0.0, 30), 1.0, 1e-14);
  EXPECT_EQ(student_t_two_sided(INFINITY, 5), 0.0);
  // Large df tends to the normal: P(|Z| >= z) = erfc(z / sqrt 2).
  for (const double z : {0.5, 1.0, 2.0, 3.0}) {
    EXPECT_NEAR(student_t_two_sided(z, 1e8), std::erfc(z / std::sqrt(2.0)), 1e-7) << "z " << z;
  }
  // Decreasing in |t|, increasing in df for fixed t.
  double previous = 1.0;
  for (int i = 1; i <= 50; ++i) {
    const double p = student_t_two_sided(0.2 * i, 6);
    EXPECT_LT(p, previous);
    previous = p;
  }
  EXPECT_GT(student_t_two_sided(2.0, 3), student_t_two_sided(2.0, 30));
}

TEST(Stats, IncompleteBetaIdentities) {
  for (const double x : {0.0, 0.01, 0.2, 0.5, 0.77, 0.99, 1.0}) {
    EXPECT_NEAR(incomplete_beta(1, 1, x), x, 1e-14) << "x " << x;
    EXPECT_NEAR(incomplete_beta(3, 1, x), x * x * x, 1e-13) << "x " << x;
    EXPECT_NEAR(incomplete_beta(1, 4, x), 1.0 - std::pow(1.0 - x, 4), 1e-13) << "x " << x;
    for (const double a : {0.5, 2.0, 7.5}) {
      for (const double b : {0.5, 3.0, 40.0}) {
        // Reflection: I_x(a, b) = 1 - I_{1-x}(b, a).
        EXPECT_NEAR(incomplete_beta(a, b, x), 1.0 - incomplete_beta(b, a, 1.0 - x), 1e-12)
            << "a " << a << " b " << b << " x " << x;
        // Recurrence: I_x(a+1, b) = I_x(a, b) - x^a (1-x)^b / (a B(a, b)).
        if (x > 0.0 && x < 1.0) {
          const double log_beta = std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b);
          const double term = std::exp(a * std::log(x) + b * std::log1p(-x) - log_beta) / a;
          EXPECT_NEAR(incomplete_beta(a + 1, b, x), incomplete_beta(a, b, x) - term, 1e-12)
              << "a " << a << " b " << b << " x " << x;
        }
      }
    }
  }
  // Symmetric case at one half.
  for (const double a : {0.5, 1.0, 3.0, 50.0, 500.0}) {
    EXPECT_NEAR(incomplete_beta(a, a, 0.5), 0.5, 1e-12) << "a " << a;
  }
  // I_x(1/2, 1/2) = (2/π) asin(sqrt x).
  for (const double x : {0.1, 0.3, 0.6, 0.9}) {
    EXPECT_NEAR(incomplete_beta(0.5, 0.5, x), 2.0 / std::numbers::pi * std::asin(std::sqrt(x)),
                1e-12);
  }
  // Monotone in x, within [0, 1].
  double previous = 0.0;
  for (int i = 0; i <= 100; ++i) {
    const double v = incomplete_beta(2.5, 6.0, i / 100.0);
    EXPECT_GE(v, previous);
    EXPECT_LE(v, 1.0);
    previous = v;
  }
}

}  // namespace
}  // namespace unstuck

namespace unstuck {
namespace {

TEST(Stats, TailsOfTheChiSquaredAndNormal) {
  // df = 2: P(X >= x) = exp(-x/2), in closed form.
  for (const double x : {0.1, 1.0, 5.991464547, 20.0})
    EXPECT_NEAR(chi_squared_upper(x, 2), std::exp(-x / 2), 1e-14) << x;
  EXPECT_NEAR(chi_squared_upper(3.841458821, 1), 0.05, 1e-9);  // the 5 % point of df 1
  EXPECT_EQ(chi_squared_upper(0.0, 3), 1.0);
  for (const double z : {0.0, 0.5, 1.959963985, 3.0})
    EXPECT_NEAR(normal_two_sided(z), std::erfc(z / std::sqrt(2.0)), 1e-15) << z;
  EXPECT_NEAR(normal_two_sided(-1.959963985), 0.05, 1e-9);
}

TEST(Stats, KaplanMeierByHand) {
  // Events at 3, 7, 7, 11; censored at 5 and 9. At 3: 6 at risk, S = 5/6; at 7: 4 at risk
  // (7, 7, 9, 11), two events, S = 5/6 · 2/4 = 5/12; at 11: one at risk, S = 0.
  const std::vector<SurvivalObservation> s = {{7, true}, {3, true}, {9, false},
                                              {11, true}, {5, false}, {7, true}};
  const std::vector<SurvivalStep> km = kaplan_meier(s);
  ASSERT_EQ(km.size(), 3u);
  EXPECT_EQ(km[0].time, 3);
  EXPECT_DOUBLE_EQ(km[0].survival, 5.0 / 6.0);
  EXPECT_EQ(km[1].time, 7);
  EXPECT_DOUBLE_EQ(km[1].survival, 5.0 / 12.0);
  EXPECT_EQ(km[2].time, 11);
  EXPECT_EQ(km[2].survival, 0.0);
  EXPECT_EQ(kaplan_meier_median(s), 7.0);
  // A subject censored at an event time is at risk at it: at 2, 3 at risk, S = 2/3.
  const std::vector<SurvivalObservation> tie = {{2, false}, {2, true}, {4, true}};
  EXPECT_DOUBLE_EQ(kaplan_meier(tie)[0].survival, 2.0 / 3.0);
  EXPECT_EQ(kaplan_meier_median(tie), 4.0);
  // Exactly one half at 2 (3/4 · 2/3): the median is 2.
  const std::vector<SurvivalObservation> half = {{1, true}, {2, true}, {3, false}, {4, false}};
  EXPECT_EQ(kaplan_meier_median(half), 2.0);
  // Nine of ten censored at the step limit: S stays at 0.9, no median.
  std::vector<SurvivalObservation> most(9, {10, false});
  most.push_back({1, true});
  EXPECT_DOUBLE_EQ(kaplan_meier(most).back().survival, 0.9);
  EXPECT_FALSE(kaplan_meier_median(most));
  EXPECT_TRUE(kaplan_meier(std::vector<SurvivalObservation>{}).empty());
}

TEST(Stats, AverageRanksShareTies) {
  EXPECT_EQ(average_ranks(std::vector<double>{10, 20, 10, 30}),
            (std::vector<double>{1.5, 3, 1.5, 4}));
  EXPECT_EQ(average_ranks(std::vector<double>{5, 5, 5}), (std::vector<double>{2, 2, 2}));
  EXPECT_EQ(average_ranks(std::vector<double>{3, 1, 2}), (std::vector<double>{3, 1, 2}));
}

TEST(Stats, FriedmanByHand) {
  // Three blocks ranking three treatments alike: R = 3, 6, 9 and
  // Q = 12/(3·3·4) (9 + 36 + 81) − 3·3·4 = 42 − 36 = 6; df 2, p = exp(−3).
  const auto same = friedman_test({{1, 2, 3}, {10, 20, 30}, {0.1, 0.2, 0.3}});
  ASSERT_TRUE(same);
  EXPECT_NEAR(same->statistic, 6.0, 1e-12);
  EXPECT_EQ(same->df, 2.0);
  EXPECT_NEAR(same->p, std::exp(-3.0), 1e-14);
  EXPECT_EQ(same->mean_ranks, (std::vector<double>{1, 2, 3}));
  // A tie in the third block: ranks 1.5, 1.5, 3; R = 3.5, 5.5, 9; Σ(R − 6)² = 15.5;
  // Σr² = 14 + 14 + 13.5 = 41.5, less n k (k + 1)²/4 = 36: Q = 2 · 15.5 / 5.5.
  const auto tied = friedman_test({{1, 2, 3}, {1, 2, 3}, {1, 1, 3}});
  ASSERT_TRUE(tied);
  EXPECT_NEAR(tied->statistic, 31.0 / 5.5, 1e-12);
  EXPECT_NEAR(tied->p, std::exp(-31.0 / 11.0), 1e-14);
  // Four blocks alike, k = 4: R = 4, 8, 12, 16, Q = 12/(4·4·5) (16+64+144+256) − 3·4·5 = 12.
  const auto four = friedman_test({{1, 2, 3, 4}, {1, 2, 3, 4}, {1, 2, 3, 4}, {1, 2, 3, 4}});
  ASSERT_TRUE(four);
  EXPECT_NEAR(four->statistic, 12.0, 1e-12);
  EXPECT_NEAR(four->p, chi_squared_upper(12.0, 3), 1e-15);
  // Every block tied throughout: nothing to test.
  const auto flat = friedman_test({{1, 1}, {2, 2}});
  ASSERT_TRUE(flat);
  EXPECT_EQ(flat->statistic, 0.0);
  EXPECT_EQ(flat->p, 1.0);
  EXPECT_FALSE(friedman_test({{1, 2, 3}}));         // one block
  EXPECT_FALSE(friedman_test({{1}, {2}}));          // one treatment
  EXPECT_FALSE(friedman_test({{1, 2}, {1, 2, 3}}));  // ragged
}

TEST(Stats, WilcoxonExactByHand) {
  // Five positive differences 1..5: W+ = 15, the largest of the 2^5 sums: p = 2/32.
  const std::vector<double> x5{2, 4, 6, 8, 10}, y5{1, 2, 3, 4, 5};
  const WilcoxonResult five = wilcoxon_signed_rank(x5, y5);
  EXPECT_TRUE(five.exact);
  EXPECT_EQ(five.n, 5);
  EXPECT_EQ(five.w_plus, 15);
  EXPECT_EQ(five.w_minus, 0);
  EXPECT_DOUBLE_EQ(five.p, 2.0 / 32.0);
  EXPECT_DOUBLE_EQ(wilcoxon_signed_rank(y5, x5).p, 2.0 / 32.0);  // symmetric
  // Hollander and Wolfe's Hamilton depression scale (Nonparametric Statistical Methods,
  // Example 3.1): y − x has T+ = 5 over n = 9; subsets of {1..9} summing to at most 5 number
  // 1 + 1 + 1 + 2 + 2 + 3 = 10, so p = 2 · 10/512 (R's wilcox.test: 0.03906).
  const std::vector<double> x{1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y{0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  const WilcoxonResult hw = wilcoxon_signed_rank(y, x);
  EXPECT_TRUE(hw.exact);
  EXPECT_EQ(hw.w_plus, 5);
  EXPECT_EQ(hw.w_minus, 40);
  EXPECT_DOUBLE_EQ(hw.p, 20.0 / 512.0);
  // Zero differences are dropped.
  const std::vector<double> xz{2, 4, 6, 8, 10, 7}, yz{1, 2, 3, 4, 5, 7};
  EXPECT_EQ(wilcoxon_signed_rank(xz, yz).n, 5);
  EXPECT_DOUBLE_EQ(wilcoxon_signed_rank(xz, yz).p, 2.0 / 32.0);
  const std::vector<double> none{1, 2};
  EXPECT_EQ(wilcoxon_signed_rank(none, none).n, 0);
  EXPECT_EQ(wilcoxon_signed_rank(none, none).p, 1.0);
  EXPECT_THROW(wilcoxon_signed_rank(x5, none), std::invalid_argument);
}

TEST(Stats, WilcoxonNormalApproximationWithTies) {
  // d = 1, 1, 1, −2: the three 1s share rank 2, the 2 has rank 4; W+ = 6, W− = 4. Variance
  // 4·5·9/24 − (3³ − 3)/48 = 7.5 − 0.5 = 7; z = (6 − 5)/√7.
  const std::vector<double> x{1, 1, 1, 0}, y{0, 0, 0, 2};
  const WilcoxonResult r = wilcoxon_signed_rank(x, y);
  EXPECT_FALSE(r.exact);
  EXPECT_EQ(r.w_plus, 6);
  EXPECT_EQ(r.w_minus, 4);
  EXPECT_NEAR(r.z, 1.0 / std::sqrt(7.0), 1e-15);
  EXPECT_NEAR(r.p, std::erfc(1.0 / std::sqrt(14.0)), 1e-15);
}

TEST(Stats, HolmByHand) {
  // Sorted: 0.005·4 = 0.02, 0.01·3 = 0.03, 0.03·2 = 0.06, 0.04·1 = 0.04 → max(0.06, 0.04).
  const std::vector<double> p{0.01, 0.04, 0.03, 0.005};
  const std::vector<double> h = holm_adjust(p);
  ASSERT_EQ(h.size(), 4u);
  EXPECT_DOUBLE_EQ(h[0], 0.03);
  EXPECT_DOUBLE_EQ(h[1], 0.06);
  EXPECT_DOUBLE_EQ(h[2], 0.06);
  EXPECT_DOUBLE_EQ(h[3], 0.02);
  EXPECT_EQ(holm_adjust(std::vector<double>{0.5, 0.9}), (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(holm_adjust(std::vector<double>{0.2}), (std::vector<double>{0.2}));
}

TEST(Stats, QuantileInterpolatesBetweenOrderStatistics) {
  const std::vector<double> v{1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 0.025), 1.075);  // h = 0.075
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile_sorted(v, 1.0), 4.0);
}

// Stratum 1 has tied event times and censorings; stratum 2 a tie across the samples with a
// censoring at the same time. References: scipy 1.17's stats.logrank (one stratum, statistic z,
// two-sided p) and, for the two strata, the sums of the per-time terms in Python.
const std::vector<SurvivalObservation> kLrA1{{3, true}, {5, true}, {5, false},
                                             {8, true}, {12, false}, {15, true}};
const std::vector<SurvivalObservation> kLrB1{{2, true}, {4, true}, {5, true}, {6, false},
                                             {7, true}, {9, true}, {10, false}};
const std::vector<SurvivalObservation> kLrA2{{1, true}, {6, true}, {6, true}, {11, false}};
const std::vector<SurvivalObservation> kLrB2{{4, true}, {6, false}, {13, true}};

TEST(Stats, LogRankOneStratumMatchesScipy) {
  const LogRankResult r = stratified_log_rank({kLrA1}, {kLrB1});
  EXPECT_EQ(r.strata, 1);
  EXPECT_EQ(r.observed_a, 4.0);
  EXPECT_NEAR(r.expected_a, 5.016083916083916, 1e-12);
  EXPECT_NEAR(r.variance, 1.9308990388011367, 1e-12);
  EXPECT_NEAR(r.z, -0.7312229164044447, 1e-12);  // scipy.stats.logrank(...).statistic
  EXPECT_NEAR(r.p, 0.46464300480547627, 1e-12);  // .pvalue
  const LogRankResult r2 = stratified_log_rank({kLrA2}, {kLrB2});
  EXPECT_NEAR(r2.z, 0.7879796394265981, 1e-12);
  EXPECT_NEAR(r2.p, 0.430708615486593, 1e-12);
}

TEST(Stats, LogRankStratifiedSumsTheStrata) {
  const LogRankResult r = stratified_log_rank({kLrA1, kLrA2}, {kLrB1, kLrB2});
  EXPECT_EQ(r.strata, 2);
  EXPECT_EQ(r.observed_a, 7.0);
  EXPECT_NEAR(r.expected_a, 7.287512487512488, 1e-12);
  EXPECT_NEAR(r.variance, 2.78579699798481, 1e-12);
  EXPECT_NEAR(r.z, -0.1722590227597701, 1e-12);
  EXPECT_NEAR(r.p, 0.8632338978433255, 1e-12);
  // Not the pooled test: pooling the strata compares arenas, not conditions.
  std::vector<SurvivalObservation> pa = kLrA1, pb = kLrB1;
  pa.insert(pa.end(), kLrA2.begin(), kLrA2.end());
  pb.insert(pb.end(), kLrB2.begin(), kLrB2.end());
  EXPECT_GT(std::abs(stratified_log_rank({pa}, {pb}).z - r.z), 1e-3);
}

TEST(Stats, LogRankProperties) {
  // Swapping the samples negates z and keeps p; a stratum repeated doubles U and V, so z
  // grows by sqrt(2); identical samples give O = E.
  const LogRankResult r = stratified_log_rank({kLrA1, kLrA2}, {kLrB1, kLrB2});
  const LogRankResult s = stratified_log_rank({kLrB1, kLrB2}, {kLrA1, kLrA2});
  EXPECT_NEAR(s.z, -r.z, 1e-12);
  EXPECT_NEAR(s.p, r.p, 1e-12);
  const LogRankResult one = stratified_log_rank({kLrA1}, {kLrB1});
  const LogRankResult twice = stratified_log_rank({kLrA1, kLrA1}, {kLrB1, kLrB1});
  EXPECT_NEAR(twice.z, std::sqrt(2.0) * one.z, 1e-12);
  EXPECT_NEAR(twice.statistic, 2.0 * one.statistic, 1e-12);
  const LogRankResult same = stratified_log_rank({kLrA1}, {kLrA1});
  EXPECT_NEAR(same.observed_a, same.expected_a, 1e-12);
  EXPECT_NEAR(same.z, 0.0, 1e-12);
  EXPECT_NEAR(same.p, 1.0, 1e-12);
  // Everything censored: no event, V = 0, p = 1; a faster sample has z > 0 (its events sooner).
  const LogRankResult none =
      stratified_log_rank({{{5, false}, {6, false}}}, {{{7, false}}});
  EXPECT_EQ(none.strata, 0);
  EXPECT_EQ(none.p, 1.0);
  const std::vector<SurvivalObservation> fast{{1, true}, {2, true}, {3, true}, {4, true}};
  const std::vector<SurvivalObservation> slow{{10, true}, {11, true}, {12, true}, {13, false}};
  EXPECT_GT(stratified_log_rank({fast}, {slow}).z, 2.0);
  EXPECT_THROW(stratified_log_rank({fast}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace unstuck
