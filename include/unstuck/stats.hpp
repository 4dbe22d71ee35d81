// Summary statistics and Welch's unequal-variance t-test.
#pragma once

#include <optional>
#include <span>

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

/// Regularised incomplete beta function I_x(a, b), a, b > 0, x in [0, 1].
double incomplete_beta(double a, double b, double x);

/// Two-sided tail probability P(|T| >= |t|) of Student's t with df degrees of freedom.
double student_t_two_sided(double t, double df);

}  // namespace unstuck
