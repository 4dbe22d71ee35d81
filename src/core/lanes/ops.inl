// Lane operations: Ops<1> on plain doubles (one agent), Ops<W> on GCC/Clang vectors of W lanes.
// Included, inside a namespace of its own, by every file that instantiates the step or the
// detector bank for an instruction set (step_scalar.cpp, step_avx2.cpp, step_avx512.cpp,
// step_portable.cpp, detector_bank.cpp) and by the width-1 users of its templates
// (detectors.cpp, ctrnn.cpp, geometry.cpp), inside the region lanes/isa_begin.inl opens, so that
// every function here is compiled for that instruction set; the namespace keeps the copies apart.
//
// UNSTUCK_LANES_ISA names the instruction set: 0 portable (vector extensions only, the compiler
// splits what the target lacks), 2 AVX2, 3 AVX-512 F/DQ/VL. Every operation gives each lane the
// bits the scalar operation gives: plain IEEE operations, no FMA contraction (-ffp-contract=off),
// std::min(a, b) as b < a ? b : a and std::max(a, b) as a < b ? b : a (libstdc++), and selects that
// keep those forms. Arithmetic (+ − × ÷) is the language's operators on either type.
//
// Bit casts are explicit (bits(), real()): a C-style cast converts a scalar, not its bits.
//
// UNSTUCK_LANES_DETECTORS_ONLY (defined by the detectors library's files) leaves out what only
// the forager's step uses (fire, sine and cosine, log1p, the random stream), so that the
// detectors compile from their own headers, with no core header.

#ifndef UNSTUCK_LANES_ISA
#error "define UNSTUCK_LANES_ISA before including ops.inl"
#endif

// The step's stages and their costly kernels: inlined, except in a profiling build
// (-DUNSTUCK_PROFILE_STAGES, bench/profile.sh), where each is a function of its own so that
// callgrind's inclusive counts give each stage's instructions.
#ifndef UNSTUCK_STAGE
#if defined(UNSTUCK_PROFILE_STAGES)
#define UNSTUCK_STAGE [[gnu::noinline]]
#else
#define UNSTUCK_STAGE [[gnu::always_inline]]
#endif
#endif

template <int W>
struct Ops;

/// One lane: plain doubles and 64-bit integers; masks are 0 or −1.
template <>
struct Ops<1> {
  static constexpr int kWidth = 1;
  using Real = double;
  using Int = std::int64_t;
  using Bits = std::uint64_t;
  [[gnu::always_inline]] static Real splat(double x) { return x; }
  [[gnu::always_inline]] static Int splat_int(std::int64_t x) { return x; }
  [[gnu::always_inline]] static Int mask(bool b) { return -static_cast<Int>(b); }
  [[gnu::always_inline]] static bool any(Int m) { return m != 0; }
  [[gnu::always_inline]] static Real select(Int m, Real a, Real b) { return m != 0 ? a : b; }
  [[gnu::always_inline]] static Int select(Int m, Int a, Int b) { return m != 0 ? a : b; }
  [[gnu::always_inline]] static Bits bits(Real x) { return std::bit_cast<Bits>(x); }
  [[gnu::always_inline]] static Real real(Bits b) { return std::bit_cast<Real>(b); }
  [[gnu::always_inline]] static Real to_real(Int i) { return static_cast<Real>(i); }
  [[gnu::always_inline]] static Real vabs(Real x) { return std::abs(x); }
  [[gnu::always_inline]] static Real sqrt(Real x) { return std::sqrt(x); }
  // All ones where x is finite.
  [[gnu::always_inline]] static Int finite(Real x) { return mask(std::isfinite(x)); }
  [[gnu::always_inline]] static Real pow(Real x, double e) { return std::pow(x, e); }
#if !defined(UNSTUCK_LANES_DETECTORS_ONLY)
  // fire() of ctrnn.hpp: maxsd(0, x) is exactly x < 0 ? 0 : x and minsd(1, y) is y > 1 ? 1 : y,
  // NaN and signed zeros included; the compiler would branch on x < 0, and for a neuron near
  // its threshold (the motor integrators, driven by random current) that branch is
  // unpredictable. (GCC's and Clang's builtins: no intrinsics header inside this namespace.)
  [[gnu::always_inline]] static Real fire(Real v, double threshold) {
    const double x = v - threshold;
#if defined(__SSE2__)
    using Pair = double __attribute__((vector_size(16)));
    const Pair y = __builtin_ia32_maxsd(Pair{0.0, 0.0}, Pair{x, 0.0});
    return __builtin_ia32_minsd(Pair{1.0, 0.0}, y)[0];
#else
    return unstuck::fire(v, threshold);
#endif
  }
  UNSTUCK_STAGE static SinCos sin_cos(Real x) { return portable_sin_cos(x); }
  UNSTUCK_STAGE static Real log1p(Real x) { return portable_log1p(x); }
  // Uniform in [lo, hi) from the stream `s`, advanced only where `draw` is set (Rng::uniform).
  [[gnu::always_inline]] static Real uniform(Bits (&s)[4], Int draw, double lo, double hi) {
    if (draw == 0) return lo;
    const Bits r = xoshiro256ss_next(s);
    return lo + (hi - lo) * (static_cast<double>(r >> 11) * 0x1.0p-53);
  }
#endif  // UNSTUCK_LANES_DETECTORS_ONLY
};

/// W lanes in vector registers.
template <int W>
struct Ops {
  static constexpr int kWidth = W;
  using Real = typename LaneVectors<W>::Real;
  using Int = typename LaneVectors<W>::Int;
  using Bits = typename LaneVectors<W>::Bits;
  static constexpr bool kAvx512 = UNSTUCK_LANES_ISA == 3 && W == 8;
  static constexpr bool kAvx2 = UNSTUCK_LANES_ISA == 2 && W == 4;

  // Every lane x (a broadcast; spelt out, since GCC builds the loop form lane by lane).
  [[gnu::always_inline]] static Real splat(double x) {
    if constexpr (W == 8) return Real{x, x, x, x, x, x, x, x};
    else if constexpr (W == 4) return Real{x, x, x, x};
    else return Real{x, x};
  }
  [[gnu::always_inline]] static Int splat_int(std::int64_t x) {
    if constexpr (W == 8) return Int{x, x, x, x, x, x, x, x};
    else if constexpr (W == 4) return Int{x, x, x, x};
    else return Int{x, x};
  }
  [[gnu::always_inline]] static Int mask(Int m) { return m; }
  [[gnu::always_inline]] static Int mask(bool b) { return splat_int(b ? -1 : 0); }
  [[gnu::always_inline]] static bool any(Int m) {
#if UNSTUCK_LANES_ISA == 3
    if constexpr (kAvx512) return _mm512_test_epi64_mask((__m512i)m, (__m512i)m) != 0;
#endif
#if UNSTUCK_LANES_ISA == 2
    if constexpr (kAvx2) return _mm256_testz_si256((__m256i)m, (__m256i)m) == 0;
#endif
    std::int64_t a = 0;
    for (int i = 0; i < W; ++i) a |= m[i];
    return a != 0;
  }
  [[gnu::always_inline]] static Real select(Int m, Real a, Real b) { return m ? a : b; }
  [[gnu::always_inline]] static Int select(Int m, Int a, Int b) { return m ? a : b; }
  // Reinterpretations of a vector's bits (a vector cast, unlike a scalar one, converts nothing).
  [[gnu::always_inline]] static Bits bits(Real x) { return (Bits)x; }
  [[gnu::always_inline]] static Real real(Bits b) { return (Real)b; }
  // Each lane converted as static_cast<double> converts (rounded to nearest, once).
  [[gnu::always_inline]] static Real to_real(Int i) {
#if UNSTUCK_LANES_ISA == 2
    if constexpr (kAvx2) {
      // AVX2 has no vector int64 conversion (GCC converts lane by lane). With i = h·2^32 + l
      // (h signed, l unsigned, 32 bits each): the bits 0x4530000080000000 ^ (i >> 32) are the
      // double 2^84 + 2^63 + h·2^32, and those of l under 0x43300000 the double 2^52 + l. The
      // first minus 2^84 + 2^63 + 2^52 is h·2^32 − 2^52, exact (a multiple of 2^32 of at most
      // 33 significant bits); adding the second gives h·2^32 + l = i, rounded once.
      const __m256i x = (__m256i)i;
      const __m256i low = _mm256_blend_epi32(x, _mm256_set1_epi64x(0x4330000000000000), 0xaa);
      const __m256i high =
          _mm256_xor_si256(_mm256_srli_epi64(x, 32), _mm256_set1_epi64x(0x4530000080000000));
      return ((Real)high - splat(0x1.00000801p+84)) + (Real)low;
    }
#endif
    return __builtin_convertvector(i, Real);
  }
  [[gnu::always_inline]] static Real vabs(Real x) { return real(bits(x) & 0x7fffffffffffffffull); }
  // The correctly rounded square root (sqrtpd: lane by lane the sqrtsd of std::sqrt).
  [[gnu::always_inline]] static Real sqrt(Real x) {
#if UNSTUCK_LANES_ISA == 3
    if constexpr (kAvx512)  // maskz: GCC 12 warns on the plain one
      return (Real)_mm512_maskz_sqrt_pd(0xff, (__m512d)x);
#endif
#if UNSTUCK_LANES_ISA == 2
    if constexpr (kAvx2) return (Real)_mm256_sqrt_pd((__m256d)x);
#endif
    for (int i = 0; i < W; ++i) x[i] = std::sqrt(x[i]);
    return x;
  }
  // Lane i of the result is lane index[i] of v (indices taken modulo W): one vpermpd.
  [[gnu::always_inline]] static Real permute(Real v, Int index) {
#if defined(__GNUC__) && !defined(__clang__)
    return __builtin_shuffle(v, index);
#else
    Real r{};  // Clang has no __builtin_shuffle with a variable mask
    for (int i = 0; i < W; ++i) r[i] = v[index[i] & (W - 1)];
    return r;
#endif
  }
  // All ones where x is finite: x − x is 0 for a finite x and NaN for ±inf and NaN.
  [[gnu::always_inline]] static Int finite(Real x) { return (x - x) == 0.0; }
#if !defined(UNSTUCK_LANES_DETECTORS_ONLY)
  // fire(): maxsd(0, x) then minsd(1, y), lane by lane (see ctrnn.hpp).
  [[gnu::always_inline]] static Real fire(Real v, double threshold) {
    const Real x = v - threshold;
    const Real zero = splat(0.0), one = splat(1.0);
#if UNSTUCK_LANES_ISA == 3
    if constexpr (kAvx512) {
      // maxpd(a, b) is a > b ? a : b and minpd(a, b) a < b ? a : b, NaN and signed zeros
      // included; GCC writes the selects below as a compare and a masked move, one more each.
      const Real y = (Real)_mm512_maskz_max_pd(0xff, (__m512d)zero, (__m512d)x);
      return (Real)_mm512_maskz_min_pd(0xff, (__m512d)one, (__m512d)y);
    }
#endif
    const Real y = zero > x ? zero : x;
    return one < y ? one : y;
  }

  struct LaneSinCos {
    Real sin, cos;
  };
  // portable_sin_cos on every lane: the same reduction and kernels for the lanes with 2^-27 <=
  // |x| <= kPortableTrigLimit, the scalar function for the others.
  UNSTUCK_STAGE static LaneSinCos sin_cos(Real x) {
    namespace d = portable_math_detail;
    const Real t = x * d::kTwoOverPi + d::kRoundMagic;
    const Real k = t - d::kRoundMagic;
    const Real r = ((x - k * d::kPio2Hi) - k * d::kPio2Mid) - k * d::kPio2Lo;
    const Real z = r * r;
    const Real s = d::sin_kernel(r, z);
    const Real c = d::cos_kernel(z);
    // t = 1.5 · 2^52 + k has ulp 1, so its significand's low bits are k's two's complement: the
    // quadrant k mod 4 the scalar function takes from the integer k.
    const Bits q = bits(t);
    const Bits odd = 0 - (q & 1);
    const Bits sin_neg = (q & 2) << 62;
    const Bits cos_neg = ((q + 1) & 2) << 62;
    const Bits sb = bits(s), cb = bits(c);
    LaneSinCos out{real(((cb & odd) | (sb & ~odd)) ^ (sin_neg & 0x8000000000000000ull)),
                   real(((sb & odd) | (cb & ~odd)) ^ (cos_neg & 0x8000000000000000ull))};
    const Real ax = vabs(x);
    const Int special = ~(ax <= kPortableTrigLimit) | (ax < 0x1p-27);
    if (any(special)) {
      for (int i = 0; i < W; ++i) {
        if (special[i] == 0) continue;
        const SinCos sc = portable_sin_cos(x[i]);
        out.sin[i] = sc.sin;
        out.cos[i] = sc.cos;
      }
    }
    return out;
  }

  // portable_log1p on every lane.
  UNSTUCK_STAGE static Real log1p(Real x) {
    namespace d = portable_math_detail;
    const Real u = 1.0 + x;
    const Int small = u < 2.0;
    const Real c = select(small, x - (u - 1.0), 1.0 - (u - x)) / u;
    const Bits b = bits(u);
    const Real m1 = real((b & 0x000fffffffffffffull) | 0x3ff0000000000000ull);
    const Int high = m1 >= 0x1.6a09e667f3bcdp+0;
    const Real m = select(high, 0.5 * m1, m1);
    const Int e = (Int)((b >> 52) & 0x7ff) - 1023 + (high & 1);
    const Real fm = m - 1.0;
    const Real s = fm / (2.0 + fm);
    const Real z = s * s;
    const Real rz = d::atanh_series(z);
    const Real hfsq = 0.5 * fm * fm;
    const Real ed = to_real(e);
    Real y = ed * d::kLn2Hi - ((hfsq - (s * (hfsq + rz) + (ed * d::kLn2Lo + c))) - fm);
    y = select(u == 1.0, x, y);
    const Int special = ~((x > -1.0) & (x < HUGE_VAL));
    if (any(special)) {
      for (int i = 0; i < W; ++i)
        if (special[i] != 0) y[i] = portable_log1p(x[i]);
    }
    return y;
  }

#endif  // UNSTUCK_LANES_DETECTORS_ONLY
  [[gnu::always_inline]] static Real pow(Real x, double e) {
    for (int i = 0; i < W; ++i) x[i] = std::pow(x[i], e);
    return x;
  }

#if !defined(UNSTUCK_LANES_DETECTORS_ONLY)
  // xoshiro256** (random.hpp), advanced only in the lanes of `draw`; Rng::uniform lane by lane.
  [[gnu::always_inline]] static Real uniform(Bits (&s)[4], Int draw, double lo, double hi) {
    Bits n[4] = {s[0], s[1], s[2], s[3]};
    const Bits result = xoshiro256ss_next(n);
    const Bits keep = (Bits)draw;
    for (int j = 0; j < 4; ++j) s[j] = (n[j] & keep) | (s[j] & ~keep);
    // (result >> 11) < 2^53 converts exactly, as static_cast<double> does.
    const Real u01 = to_real((Int)(result >> 11)) * 0x1.0p-53;
    return lo + (hi - lo) * u01;
  }
#endif  // UNSTUCK_LANES_DETECTORS_ONLY
};
