// DetectorBank::observe on SIMD lanes: blocks of W agents, each block's BasicStasisState and
// BasicCycleState stepped by the detectors' lane templates (detectors.inl: stasis_update,
// cycle_update, gate_lanes), the same code on the same structs as the forager's step and the
// one-agent detectors. Included by detector_bank.cpp once per instruction set, after ops.inl
// and detectors.inl, in the same namespace (BankBlock, DetectorBank::Blocks: detector_bank.cpp).

/// Block sample: in[i] lane l = sensor i of the block's agent l (s: W agents' rows of count
/// sensors, contiguous). Two-vector shuffles for 2 and 3 sensors (vpermt2pd under AVX-512).
template <int W, class Count>
[[gnu::always_inline]] inline void bank_gather(const double* s, typename Ops<W>::Real* in,
                                               Count count) {
  using Real = typename Ops<W>::Real;
  using Int = typename Ops<W>::Int;
  const std::size_t m = count;
#if defined(__GNUC__) && !defined(__clang__)
  // Vector loads through unaligned vector pointers (a vector type aliases its element type;
  // memcpy here went through the stack, in halves).
  if constexpr (std::is_same_v<Count, std::integral_constant<std::size_t, 1>>) {
    in[0] = *reinterpret_cast<const Real*>(s);
    return;
  } else if constexpr (std::is_same_v<Count, std::integral_constant<std::size_t, 2>> ||
                       std::is_same_v<Count, std::integral_constant<std::size_t, 3>>) {
    constexpr std::size_t M = Count::value;
    Real v[M];
    for (std::size_t i = 0; i < M; ++i) v[i] = reinterpret_cast<const Real*>(s)[i];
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
/// `blocks`: ⌈n / W⌉ blocks of state; `in`: room for count lane vectors (the block's sample).
template <int W, class Count, class Block>
[[gnu::always_inline]] inline void bank_observe_lanes(const DetectorParams& params, std::size_t n,
                                                      Count count, const double* sensors,
                                                      const double* reward, Block* blocks,
                                                      typename Ops<W>::Real* in, double* stasis,
                                                      double* cyclic, double* gate) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const std::size_t m = count;
  // The constants as a local copy, which no store of the loop can alias: their products
  // (k2·dt, α_τ·dt ...) are then computed once, not once a block.
  const DetectorParams p = params;
  // A sensor count known at compile time keeps the block's sample in registers.
  constexpr std::size_t kFixed = [] {
    if constexpr (std::is_integral_v<Count>)
      return std::size_t{0};
    else
      return std::size_t{Count::value};
  }();
  Real local[kFixed == 0 ? 1 : kFixed]{};
  if constexpr (kFixed != 0) in = local;
  // One block's update from its sample `in`, rewards and lanes `on`: its levels and gate.
  struct Levels {
    Real sigma, c, g;
  };
  const auto update = [&](Block& block, Real rw, Int on) __attribute__((always_inline)) {
    stasis_update<W>(p.stasis, p.dt, block.stasis, in, rw, on, count);
    cycle_update<W>(p.cycle, p.dt, block.cycle, in, on, count);
    const Real sigma = block.stasis.sigma, c = block.cycle.c;
    return Levels{sigma, c, gate_lanes<W>(p.gate, sigma, c)};
  };
  // The full blocks. (Vector loads and stores through unaligned vector pointers: a vector type
  // aliases its element type. memcpy here went through the stack, in halves.)
  const std::size_t full = n / W;
  for (std::size_t b = 0; b < full; ++b) {
    const std::size_t a0 = b * W;
    bank_gather<W>(sensors + a0 * m, in, count);
    const Levels out = update(blocks[b], *reinterpret_cast<const Real*>(reward + a0),
                              O::splat_int(-1));
    *reinterpret_cast<Real*>(stasis + a0) = out.sigma;
    *reinterpret_cast<Real*>(cyclic + a0) = out.c;
    *reinterpret_cast<Real*>(gate + a0) = out.g;
  }
  // The last, part-filled block: the lanes past n observe nothing.
  if (const std::size_t a0 = full * W; a0 < n) {
    const std::size_t valid = n - a0;
    const double* s = sensors + a0 * m;
    Real rw;
    Int on;
    for (std::size_t i = 0; i < m; ++i)
      for (int l = 0; l < W; ++l)
        in[i][l] =
            static_cast<std::size_t>(l) < valid ? s[static_cast<std::size_t>(l) * m + i] : 0.0;
    for (int l = 0; l < W; ++l) {
      const bool here = static_cast<std::size_t>(l) < valid;
      rw[l] = here ? reward[a0 + static_cast<std::size_t>(l)] : 0.0;
      on[l] = here ? -1 : 0;
    }
    const Levels out = update(blocks[full], rw, on);
    for (std::size_t l = 0; l < valid; ++l) {
      stasis[a0 + l] = out.sigma[l];
      cyclic[a0 + l] = out.c[l];
      gate[a0 + l] = out.g[l];
    }
  }
}

/// The kernel of one code: the sensor count as a compile-time constant for 1, 2 and 3, each with
/// its blocks of inline state (BankBlock<W, M>, detector_bank.cpp).
template <int W>
void bank_observe(const DetectorParams& p, std::size_t n, std::size_t m, const double* sensors,
                  const double* reward, DetectorBank::Blocks& b, typename Ops<W>::Real* scratch,
                  double* stasis, double* cyclic, double* gate) {
  auto run = [&](auto count, auto block) {
    using Block = typename decltype(block)::type;
    bank_observe_lanes<W>(p, n, count, sensors, reward, std::get<std::vector<Block>>(b.blocks).data(),
                          scratch, stasis, cyclic, gate);
  };
  if (m == 1)
    run(std::integral_constant<std::size_t, 1>{}, std::type_identity<BankBlock<W, 1>>{});
  else if (m == 2)
    run(std::integral_constant<std::size_t, 2>{}, std::type_identity<BankBlock<W, 2>>{});
  else if (m == 3)
    run(std::integral_constant<std::size_t, 3>{}, std::type_identity<BankBlock<W, 3>>{});
  else
    run(m, std::type_identity<BankBlock<W, 0>>{});
}
