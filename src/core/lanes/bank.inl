// DetectorBank::observe on SIMD lanes: blocks of W agents, each block stepped by the detectors'
// lane templates (detectors.inl: stasis_update, cycle_update, gate_lanes), the same code the
// forager's step runs. Included by detector_bank.cpp once per instruction set, after ops.inl
// and detectors.inl, in the same namespace. The state's layout is DetectorBank's (its header):
// per block, the real vectors σ, c, then per sensor the previous sample, τ, e0 and e1; and the
// integer vector k. The stasis and the cycle detector take the same previous sample (each sets
// it to the sample it observes), so the bank keeps one; what the bank does not report (the
// last rate, the last hits) stays in registers.

/// Block sample: in[i] lane l = sensor i of the block's agent l (s: W agents' rows of count
/// sensors, contiguous). Two-vector shuffles for 2 and 3 sensors (vpermt2pd under AVX-512).
template <int W, class Count>
[[gnu::always_inline]] inline void bank_gather(const double* s, typename Ops<W>::Real* in,
                                               Count count) {
  using Real = typename Ops<W>::Real;
  using Int = typename Ops<W>::Int;
  const std::size_t m = count;
#if defined(__GNUC__) && !defined(__clang__)
  if constexpr (std::is_same_v<Count, std::integral_constant<std::size_t, 1>>) {
    std::memcpy(&in[0], s, sizeof(Real));
    return;
  } else if constexpr (std::is_same_v<Count, std::integral_constant<std::size_t, 2>> ||
                       std::is_same_v<Count, std::integral_constant<std::size_t, 3>>) {
    constexpr std::size_t M = Count::value;
    Real v[M];
    std::memcpy(v, s, sizeof v);
    for (std::size_t i = 0; i < M; ++i) {
      Int first{}, second{};
      for (int l = 0; l < W; ++l) {
        const std::int64_t e = static_cast<std::int64_t>(static_cast<std::size_t>(l) * M + i);
        first[l] = e < 2 * W ? e : 0;
        second[l] = e < 2 * W ? l : e - 2 * W + W;
      }
      const Real t = __builtin_shuffle(v[0], v[1], first);
      if constexpr (M == 2)
        in[i] = t;
      else
        in[i] = __builtin_shuffle(t, v[M - 1], second);
    }
    return;
  }
#endif
  for (std::size_t i = 0; i < m; ++i)
    for (int l = 0; l < W; ++l) in[i][l] = s[static_cast<std::size_t>(l) * m + i];
}

/// One sample of every agent: sensors n × count row-major, reward n; the levels and gate out.
/// `in`: room for 2 · count lane vectors (the block's sample, and the cycle detector's copy of
/// the previous one).
template <int W, class Count>
[[gnu::always_inline]] inline void bank_observe_lanes(
    const DetectorParams& p, std::size_t n, Count count, const double* sensors,
    const double* reward, double* reals, std::int64_t* ks, typename Ops<W>::Real* in,
    double* stasis, double* cyclic, double* gate) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const std::size_t m = count;
  const std::size_t real_block = (2 + 4 * m) * W;
  // A sensor count known at compile time keeps the block's sample in registers.
  constexpr std::size_t kFixed = [] {
    if constexpr (std::is_integral_v<Count>)
      return std::size_t{0};
    else
      return std::size_t{Count::value};
  }();
  Real local[kFixed == 0 ? 1 : 2 * kFixed]{};
  if constexpr (kFixed != 0) in = local;
  Real* previous_copy = in + m;
  for (std::size_t b = 0, a0 = 0; a0 < n; ++b, a0 += W) {
    const std::size_t valid = n - a0 < static_cast<std::size_t>(W) ? n - a0 : W;
    Real* r = reinterpret_cast<Real*>(reals + b * real_block);
    Int* k = reinterpret_cast<Int*>(ks + b * W);
    const double* s = sensors + a0 * m;
    Real rw;
    Int on;
    if (valid == static_cast<std::size_t>(W)) {
      bank_gather<W>(s, in, count);
      std::memcpy(&rw, reward + a0, sizeof rw);
      on = O::splat_int(-1);
    } else {  // the last, part-filled block: the lanes past n observe nothing
      for (std::size_t i = 0; i < m; ++i)
        for (int l = 0; l < W; ++l)
          in[i][l] =
              static_cast<std::size_t>(l) < valid ? s[static_cast<std::size_t>(l) * m + i] : 0.0;
      for (int l = 0; l < W; ++l) {
        const bool here = static_cast<std::size_t>(l) < valid;
        rw[l] = here ? reward[a0 + static_cast<std::size_t>(l)] : 0.0;
        on[l] = here ? -1 : 0;
      }
    }
    Real* previous = r + 2;
    Real* tau = previous + m;
    Real* e0 = tau + m;
    Real* e1 = e0 + m;
    for (std::size_t i = 0; i < m; ++i) previous_copy[i] = previous[i];
    Int started = O::mask(k[0] >= 0);  // a sample seen since the last reset
    Real rate = O::splat(0.0);
    Int hits = O::splat_int(0);
    stasis_update<W>(p.stasis, p.dt, previous, r[0], rate, started, in, rw, on, count);
    cycle_update<W>(p.cycle, p.dt, previous_copy, tau, e0, e1, r[1], k[0], hits, in, on, count);
    const Real g = gate_lanes<W>(p.gate, r[0], r[1]);
    if (valid == static_cast<std::size_t>(W)) {
      std::memcpy(stasis + a0, &r[0], sizeof(Real));
      std::memcpy(cyclic + a0, &r[1], sizeof(Real));
      std::memcpy(gate + a0, &g, sizeof(Real));
    } else {
      for (std::size_t l = 0; l < valid; ++l) {
        stasis[a0 + l] = r[0][l];
        cyclic[a0 + l] = r[1][l];
        gate[a0 + l] = g[l];
      }
    }
  }
}

/// The kernel of one code: the sensor count as a compile-time constant for 1, 2 and 3.
template <int W>
void bank_observe(const DetectorParams& p, std::size_t n, std::size_t m, const double* sensors,
                  const double* reward, double* reals, std::int64_t* ks, double* scratch,
                  double* stasis, double* cyclic, double* gate) {
  auto* in = reinterpret_cast<typename Ops<W>::Real*>(scratch);
  auto run = [&](auto count) {
    bank_observe_lanes<W>(p, n, count, sensors, reward, reals, ks, in, stasis, cyclic, gate);
  };
  if (m == 1)
    run(std::integral_constant<std::size_t, 1>{});
  else if (m == 2)
    run(std::integral_constant<std::size_t, 2>{});
  else if (m == 3)
    run(std::integral_constant<std::size_t, 3>{});
  else
    run(m);
}
