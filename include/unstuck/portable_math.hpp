// Sine, cosine and log1p written out in plain IEEE-754 double arithmetic, so that they give the
// same bits on every machine, compiler and C library (with no FMA contraction, which the build
// turns off: -ffp-contract=off). The C library's functions differ between glibc versions and
// between platforms in the last bit, and a last bit is enough to send a simulated trial down
// another path after a few thousand steps; these do not. They are branch-free in the data (no
// mispredicted quadrant or range tests) and about as fast as glibc's (bench/bench_main.cpp,
// BM_Math_portable_* against BM_Math_libm_*).
//
// Accuracy (tests/core/portable_math_test.cpp, against long-double references): sin and cos within
// 1.5 ulp on [−π, π] and 3 ulp for |x| <= kPortableTrigLimit; log1p within 1 ulp for every
// x > −1. Beyond kPortableTrigLimit the trig functions fall back to the C library's (never the
// case for the forager, whose heading stays in (−π, π]).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace unstuck {

struct SinCos {
  double sin = 0.0;
  double cos = 1.0;
};

/// Largest |x| for which portable_sin_cos is computed here rather than by the C library:
/// 2^19 · π/2, where the three-part reduction below is still exact enough.
inline constexpr double kPortableTrigLimit = 0x1.921fb54442d18p+19;

namespace portable_math_detail {

// π/2 in three parts of 33, 33 and 53 bits: k · kPio2Hi and k · kPio2Mid are exact for
// |k| < 2^20, so x − k π/2 loses nothing but the tail's rounding.
inline constexpr double kPio2Hi = 0x1.921fb54400000p+0;
inline constexpr double kPio2Mid = 0x1.0b4611a600000p-34;
inline constexpr double kPio2Lo = 0x1.3198a2e037073p-69;
inline constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
// Adding and subtracting 1.5 · 2^52 rounds a |v| < 2^51 to the nearest integer (ties to even).
inline constexpr double kRoundMagic = 0x1.8p52;

// ln 2 in two parts; e · kLn2Hi is exact for every binary exponent e of a double.
inline constexpr double kLn2Hi = 0x1.62e42fee00000p-1;
inline constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;

// Taylor coefficients ±1/n!; on |r| <= π/4 the first omitted terms are below 10^-19.
inline constexpr double f(int n) {
  return n <= 1 ? 1.0 : n * f(n - 1);
}

// The polynomials are evaluated by Estrin's scheme (pairs, then pairs of pairs) rather than
// Horner's: the same accuracy here, half the dependency chain. They are templates so that the
// batch step (forager_batch.cpp) runs the very same operations on vectors of lanes.

// sin r = r + r z P(z), z = r², |r| <= π/4.
template <class T>
[[gnu::always_inline]] inline T sin_kernel(T r, T z) {
  const T z2 = z * z, z4 = z2 * z2;
  const T a = -1.0 / f(3) + z * (1.0 / f(5));
  const T b = -1.0 / f(7) + z * (1.0 / f(9));
  const T c = -1.0 / f(11) + z * (1.0 / f(13));
  const T d = -1.0 / f(15) + z * (1.0 / f(17));
  const T p = (a + z2 * b) + z4 * (c + z2 * d);
  return r + r * (z * p);
}

// cos r = 1 − z/2 + z² Q(z); the rounding error of 1 − z/2 is added back.
template <class T>
[[gnu::always_inline]] inline T cos_kernel(T z) {
  const T z2 = z * z, z4 = z2 * z2;
  const T a = 1.0 / f(4) + z * (-1.0 / f(6));
  const T b = 1.0 / f(8) + z * (-1.0 / f(10));
  const T c = 1.0 / f(12) + z * (-1.0 / f(14));
  const T d = 1.0 / f(16) + z * (-1.0 / f(18));
  const T q = (a + z2 * b) + z4 * (c + z2 * d);
  const T hz = 0.5 * z;
  const T w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + z2 * q);
}

// 2 atanh(s)/s − 2 = 2z/3 + 2z²/5 + ... + 2z^11/23, z = s²; terms past z^11 are below 10^-18
// for |s| <= 0.1716.
template <class T>
[[gnu::always_inline]] inline T atanh_series(T z) {
  const T z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  const T a = 2.0 / 3 + z * (2.0 / 5);
  const T b = 2.0 / 7 + z * (2.0 / 9);
  const T c = 2.0 / 11 + z * (2.0 / 13);
  const T d = 2.0 / 15 + z * (2.0 / 17);
  const T e = 2.0 / 19 + z * (2.0 / 21);
  const double g = 2.0 / 23;
  const T low = (a + z2 * b) + z4 * (c + z2 * d);
  const T high = e + z2 * g;
  return z * (low + z8 * high);
}

// Flips the sign of x when the mask's top bit is set, without a branch.
inline double flip_sign(double x, std::uint64_t mask) {
  return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) ^ (mask & 0x8000000000000000ull));
}
// a where mask is all ones, b where it is zero.
inline double select(std::uint64_t mask, double a, double b) {
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & mask) |
                               (std::bit_cast<std::uint64_t>(b) & ~mask));
}

[[gnu::cold, gnu::noinline]] inline SinCos sin_cos_libm(double x) {
  return {std::sin(x), std::cos(x)};
}

[[gnu::cold, gnu::noinline]] inline double log1p_special(double x) {
  if (x == -1.0) return -HUGE_VAL;
  if (x < -1.0) return std::numeric_limits<double>::quiet_NaN();
  return x;  // +inf or NaN
}

}  // namespace portable_math_detail

/// sin x and cos x (within 1.5 ulp on [−π, π]), the same bits everywhere for |x| <=
/// kPortableTrigLimit.
inline SinCos portable_sin_cos(double x) {
  namespace d = portable_math_detail;
  if (!(std::abs(x) <= kPortableTrigLimit)) return d::sin_cos_libm(x);
  if (std::abs(x) < 0x1p-27) return {x, 1.0};  // x³/6 and x²/2 are below half an ulp; keeps −0
  const double k = (x * d::kTwoOverPi + d::kRoundMagic) - d::kRoundMagic;
  const double r = ((x - k * d::kPio2Hi) - k * d::kPio2Mid) - k * d::kPio2Lo;
  const double z = r * r;
  const double s = d::sin_kernel(r, z);
  const double c = d::cos_kernel(z);
  // Quadrant q = k mod 4: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s), chosen without a
  // branch (the quadrant of a turning agent's heading is not predictable).
  const std::uint64_t q = static_cast<std::uint64_t>(static_cast<std::int64_t>(k));
  const std::uint64_t odd = 0 - (q & 1);              // all ones for q = 1, 3
  const std::uint64_t sin_neg = (q & 2) << 62;        // q = 2, 3
  const std::uint64_t cos_neg = ((q + 1) & 2) << 62;  // q = 1, 2
  return {d::flip_sign(d::select(odd, c, s), sin_neg), d::flip_sign(d::select(odd, s, c), cos_neg)};
}

/// log(1 + x), within 1 ulp, the same bits everywhere; −inf at −1, NaN below −1.
inline double portable_log1p(double x) {
  namespace d = portable_math_detail;
  if (!(x > -1.0 && x < HUGE_VAL)) return d::log1p_special(x);
  const double u = 1.0 + x;
  if (u == 1.0) return x;  // |x| < 2^-53: log1p(x) = x − x²/2 rounds to x
  // c: what rounding 1 + x lost, relative to u (u − 1 is exact for u < 2, u − x for u >= 2).
  const std::uint64_t small = 0 - static_cast<std::uint64_t>(u < 2.0);
  const double c = d::select(small, x - (u - 1.0), 1.0 - (u - x)) / u;
  // u = 2^e · m with m in [√2/2, √2) (no branch: whether m is halved depends on the data).
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(u);
  const double m1 = std::bit_cast<double>((bits & 0x000fffffffffffffull) | 0x3ff0000000000000ull);
  const std::uint64_t high = 0 - static_cast<std::uint64_t>(m1 >= 0x1.6a09e667f3bcdp+0);  // √2
  const double m = d::select(high, 0.5 * m1, m1);
  const int e = static_cast<int>((bits >> 52) & 0x7ff) - 1023 + static_cast<int>(high & 1);
  // log m = 2 atanh s, s = f / (2 + f), f = m − 1 (exact); |s| <= 0.1716.
  const double fm = m - 1.0;
  const double s = fm / (2.0 + fm);
  const double z = s * s;
  const double rz = d::atanh_series(z);
  const double hfsq = 0.5 * fm * fm;
  const double ed = static_cast<double>(e);
  return ed * d::kLn2Hi - ((hfsq - (s * (hfsq + rz) + (ed * d::kLn2Lo + c))) - fm);
}

}  // namespace unstuck
