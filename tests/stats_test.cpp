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
