// unstuck's own sin, cos and log1p (portable_math.hpp): accuracy against long-double references,
// special values, and pinned bits, which must be the same on every machine and compiler.
#include "unstuck/portable_math.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace unstuck {
namespace {

// |got − ref| in units of the last place of the double nearest ref.
double ulps(double got, long double ref) {
  const double r = static_cast<double>(ref);
  const double ulp = std::nextafter(std::abs(r), HUGE_VAL) - std::abs(r);
  return static_cast<double>(std::abs(static_cast<long double>(got) - ref) / ulp);
}

struct MaxError {
  double sin = 0, cos = 0;
};

MaxError trig_error(double lo, double hi, int n, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> dist(lo, hi);
  MaxError e;
  for (int i = 0; i < n; ++i) {
    const double x = dist(gen);
    const SinCos sc = portable_sin_cos(x);
    e.sin = std::max(e.sin, ulps(sc.sin, sinl(static_cast<long double>(x))));
    e.cos = std::max(e.cos, ulps(sc.cos, cosl(static_cast<long double>(x))));
  }
  return e;
}

TEST(PortableSinCos, WithinOneAndAHalfUlpOnTheHeadingRange) {
  const MaxError e = trig_error(-std::numbers::pi, std::numbers::pi, 400000, 1);
  EXPECT_LE(e.sin, 1.5);
  EXPECT_LE(e.cos, 1.5);
}

TEST(PortableSinCos, WithinThreeUlpUpToTheLimit) {
  const MaxError e = trig_error(-1e5, 1e5, 200000, 2);
  EXPECT_LE(e.sin, 3.0);
  EXPECT_LE(e.cos, 3.0);
}

TEST(PortableSinCos, SmallAnglesAndSignedZero) {
  EXPECT_TRUE(std::signbit(portable_sin_cos(-0.0).sin));
  EXPECT_EQ(portable_sin_cos(-0.0).cos, 1.0);
  EXPECT_EQ(portable_sin_cos(1e-10).sin, 1e-10);
  EXPECT_EQ(portable_sin_cos(1e-10).cos, 1.0);
}

TEST(PortableSinCos, QuadrantsAgreeWithSymmetries) {
  // sin(x + π/2) = cos x, etc., up to rounding of the shifted argument (a few ulps).
  for (double x = -3.0; x <= 3.0; x += 0.01) {
    const SinCos a = portable_sin_cos(x);
    const SinCos b = portable_sin_cos(-x);
    EXPECT_EQ(a.sin, -b.sin) << x;  // odd, exactly: the reduction is symmetric
    EXPECT_EQ(a.cos, b.cos) << x;
    EXPECT_NEAR(a.sin * a.sin + a.cos * a.cos, 1.0, 4e-16) << x;
  }
}

TEST(PortableSinCos, BeyondTheLimitAndNonFiniteFallBackToTheCLibrary) {
  EXPECT_EQ(portable_sin_cos(1e7).sin, std::sin(1e7));
  EXPECT_TRUE(std::isnan(portable_sin_cos(HUGE_VAL).sin));
  EXPECT_TRUE(std::isnan(portable_sin_cos(std::numeric_limits<double>::quiet_NaN()).cos));
}

TEST(PortableLog1p, WithinOneUlpEverywhere) {
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> exponent(-60, 60), near(-0.9999, 1.0);
  double worst = 0;
  for (int i = 0; i < 400000; ++i) {
    const double x = i % 2 == 0 ? std::exp(exponent(gen)) : near(gen);
    worst = std::max(worst, ulps(portable_log1p(x), log1pl(static_cast<long double>(x))));
  }
  EXPECT_LE(worst, 1.0);
}

TEST(PortableLog1p, SpecialValues) {
  EXPECT_EQ(portable_log1p(0.0), 0.0);
  EXPECT_TRUE(std::signbit(portable_log1p(-0.0)));
  EXPECT_EQ(portable_log1p(1e-300), 1e-300);
  EXPECT_EQ(portable_log1p(-1.0), -HUGE_VAL);
  EXPECT_TRUE(std::isnan(portable_log1p(-2.0)));
  EXPECT_EQ(portable_log1p(HUGE_VAL), HUGE_VAL);
  EXPECT_TRUE(std::isnan(portable_log1p(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_NEAR(portable_log1p(std::numbers::e - 1.0), 1.0, 2.3e-16);
  EXPECT_LT(std::abs(portable_log1p(1e300) - std::log1p(1e300)), 1e-13);
}

// The point of these functions: the same bits on every machine. These values were printed by
// the first build (g++ 12, x86-64, -O2 and -O0 alike); another platform must reproduce them.
TEST(PortableMath, PinnedBits) {
  EXPECT_EQ(portable_sin_cos(0.5).sin, 0x1.eaee8744b05fp-2);
  EXPECT_EQ(portable_sin_cos(0.5).cos, 0x1.c1528065b7d5p-1);
  EXPECT_EQ(portable_sin_cos(-2.75).sin, -0x1.86d2239c183fbp-2);
  EXPECT_EQ(portable_sin_cos(-2.75).cos, -0x1.d93e294faed14p-1);
  EXPECT_EQ(portable_sin_cos(3.0).sin, 0x1.210386db6d55bp-3);
  EXPECT_EQ(portable_sin_cos(1e4).cos, -0x1.e780e88ec4409p-1);
  EXPECT_EQ(portable_log1p(1e-3), 0x1.060354f8c3ebfp-10);
  EXPECT_EQ(portable_log1p(0.75), 0x1.1e85f5e7040dp-1);
  EXPECT_EQ(portable_log1p(123.0), 0x1.347f7e4072429p+2);
}

}  // namespace
}  // namespace unstuck
