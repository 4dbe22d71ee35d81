// Would a cheaper portable log1p or sin_cos keep the bits? Each kernel's series one term shorter
// (the cheapest cut that keeps its form), against the kernel itself, on the inputs the step gives
// it: log1p of the sensor currents' ratios (10^-12 to 10^3, log-uniform) and sin_cos of headings
// in [-pi, pi]. Prints how many of N inputs give other bits (docs/performance.md, "log1p and
// sin_cos"). Any such input changes a trial's trajectory from that step on.
//   unstuck_math_bits [N]     default 10^7
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>

#include "unstuck/portable_math.hpp"

namespace {

namespace d = unstuck::portable_math_detail;

// atanh_series without its last term (2/23 z^11).
double atanh_shorter(double z) {
  const double z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  const double a = 2.0 / 3 + z * (2.0 / 5), b = 2.0 / 7 + z * (2.0 / 9);
  const double c = 2.0 / 11 + z * (2.0 / 13), e = 2.0 / 15 + z * (2.0 / 17);
  const double f = 2.0 / 19 + z * (2.0 / 21);
  return z * (((a + z2 * b) + z4 * (c + z2 * e)) + z8 * f);
}

// portable_log1p's arithmetic (x > -1, finite) with the series given.
template <class Series>
double log1p_with(double x, Series series) {
  const double u = 1.0 + x;
  if (u == 1.0) return x;
  const std::uint64_t small = 0 - static_cast<std::uint64_t>(u < 2.0);
  const double c = d::select(small, x - (u - 1.0), 1.0 - (u - x)) / u;
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(u);
  const double m1 = std::bit_cast<double>((bits & 0x000fffffffffffffull) | 0x3ff0000000000000ull);
  const std::uint64_t high = 0 - static_cast<std::uint64_t>(m1 >= 0x1.6a09e667f3bcdp+0);
  const double m = d::select(high, 0.5 * m1, m1);
  const int e = static_cast<int>((bits >> 52) & 0x7ff) - 1023 + static_cast<int>(high & 1);
  const double fm = m - 1.0;
  const double s = fm / (2.0 + fm);
  const double rz = series(s * s);
  const double hfsq = 0.5 * fm * fm;
  const double ed = static_cast<double>(e);
  return ed * d::kLn2Hi - ((hfsq - (s * (hfsq + rz) + (ed * d::kLn2Lo + c))) - fm);
}

// sin_kernel and cos_kernel without their last term (z^8 / 17!, z^8 / 18!).
double sin_shorter(double r, double z) {
  const double z2 = z * z, z4 = z2 * z2;
  const double a = -1.0 / d::f(3) + z * (1.0 / d::f(5)), b = -1.0 / d::f(7) + z * (1.0 / d::f(9));
  const double c = -1.0 / d::f(11) + z * (1.0 / d::f(13)), e = -1.0 / d::f(15);
  return r + r * (z * ((a + z2 * b) + z4 * (c + z2 * e)));
}
double cos_shorter(double z) {
  const double z2 = z * z, z4 = z2 * z2;
  const double a = 1.0 / d::f(4) + z * (-1.0 / d::f(6)), b = 1.0 / d::f(8) + z * (-1.0 / d::f(10));
  const double c = 1.0 / d::f(12) + z * (-1.0 / d::f(14)), e = 1.0 / d::f(16);
  const double q = (a + z2 * b) + z4 * (c + z2 * e);
  const double hz = 0.5 * z, w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + z2 * q);
}

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

}  // namespace

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 10'000'000;
  if (n < 1) {
    std::fprintf(stderr, "N: expected a count >= 1\n");
    return 2;
  }
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> exponent(-12.0, 3.0), heading(-std::numbers::pi, std::numbers::pi);
  long log1p_diff = 0, sin_diff = 0, cos_diff = 0;
  for (long i = 0; i < n; ++i) {
    const double x = std::pow(10.0, exponent(rng));
    log1p_diff += !same(unstuck::portable_log1p(x), log1p_with(x, atanh_shorter));
    const double h = heading(rng);
    const double k = (h * d::kTwoOverPi + d::kRoundMagic) - d::kRoundMagic;
    const double r = ((h - k * d::kPio2Hi) - k * d::kPio2Mid) - k * d::kPio2Lo;
    const double z = r * r;
    sin_diff += !same(d::sin_kernel(r, z), sin_shorter(r, z));
    cos_diff += !same(d::cos_kernel(z), cos_shorter(z));
  }
  std::printf("| kernel, series one term shorter | inputs | other bits |\n| --- | ---: | ---: |\n");
  std::printf("| log1p (x in 1e-12 .. 1e3) | %ld | %ld |\n", n, log1p_diff);
  std::printf("| sin kernel (heading in [-pi, pi]) | %ld | %ld |\n", n, sin_diff);
  std::printf("| cos kernel (heading in [-pi, pi]) | %ld | %ld |\n", n, cos_diff);
  return 0;
}
