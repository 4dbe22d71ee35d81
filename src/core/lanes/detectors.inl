// The stasis detector, the cycle detector and the gate (../shared/spec/detectors.md), written
// once for every lane width: StasisDetector, CycleDetector and gate_weight (detectors.cpp) are
// their width-1 instances, and the forager's step runs them on one agent or on W lanes. Each
// update applies where `on` is set and leaves the other lanes as they were. Included after
// ops.inl, in the same namespace.

/// σ: one sample `in` of `count` sensors and its reward, where `on` is set.
template <int W, class Count>
[[gnu::always_inline]] inline void stasis_update(const StasisParams& p,
                                                 typename Ops<W>::Real* previous,
                                                 typename Ops<W>::Real& sigma,
                                                 typename Ops<W>::Real& rate,
                                                 typename Ops<W>::Int& started,
                                                 const typename Ops<W>::Real* in,
                                                 typename Ops<W>::Real reward,
                                                 typename Ops<W>::Int on, Count count) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const Int update = on & started;  // the first sample only becomes the previous one
  Real change = O::splat(0.0);
  for (std::size_t i = 0; i < count; ++i) change += O::vabs(in[i] - previous[i]);
  const Real r = change / (static_cast<double>(count) * p.dt);
  const Real up = sigma + p.k2 * p.dt;
  const Real down = sigma - p.k1 * p.dt;
  // reward ? 0 : rate < τ_s ? min(1, up) : max(0, down)
  Real s = O::select(O::mask(r < p.tau_s), O::select(O::mask(up < 1.0), up, O::splat(1.0)),
                     O::select(O::mask(0.0 < down), down, O::splat(0.0)));
  s = O::select(O::mask(reward != 0.0), O::splat(0.0), s);
  rate = O::select(update, r, rate);
  sigma = O::select(update, s, sigma);
  started |= on;
  for (std::size_t i = 0; i < count; ++i) previous[i] = O::select(on, in[i], previous[i]);
}

/// c: one sample `in` of `count` sensors, where `on` is set. k is the index of the last sample
/// (−1 before any); e0, e1 the times of each sensor's last two events (NaN: none).
template <int W, class Count>
[[gnu::always_inline]] inline void cycle_update(
    const CycleParams& p, typename Ops<W>::Real* previous, typename Ops<W>::Real* tau,
    typename Ops<W>::Real* e0, typename Ops<W>::Real* e1, typename Ops<W>::Real& c,
    typename Ops<W>::Int& k_last, typename Ops<W>::Int& last_hits, const typename Ops<W>::Real* in,
    typename Ops<W>::Int on, Count count) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const Int k = k_last + 1;
  k_last = O::select(on, k, k_last);
  const Int first = on & O::mask(k == 0);
  const Int update = on & ~O::mask(k == 0);
  const Real t = O::to_real(k) * p.dt;
  const double adapt = p.alpha_tau * p.dt;
  Int hits = O::splat_int(0);
  for (std::size_t i = 0; i < count; ++i) {
    const Real s = in[i];
    // An upward crossing of the adaptive threshold; NaN times (no event yet) never count.
    const Int event = update & O::mask(previous[i] < tau[i]) & O::mask(s >= tau[i]);
    hits -= event & O::mask(O::vabs((t - e1[i]) - (e1[i] - e0[i])) < p.window);
    e0[i] = O::select(event, e1[i], e0[i]);
    e1[i] = O::select(event, t, e1[i]);
    tau[i] = O::select(update, tau[i] + adapt * (s - tau[i]), O::select(first, s, tau[i]));
    previous[i] = O::select(on, s, previous[i]);
  }
  last_hits = O::select(on, hits, last_hits);
  // clamp(c + dt (−k3 + k4 hits), 0, 1)
  const Real raised = c + p.dt * (-p.k3 + p.k4 * O::to_real(hits));
  const Real at_least = O::select(O::mask(raised < 0.0), O::splat(0.0), raised);
  const Real clamped = O::select(O::mask(1.0 < at_least), O::splat(1.0), at_least);
  c = O::select(update, clamped, c);
}

/// The gate: w_max · min(1, base)^λ, base = c (+ (σ−τ_σ)/(1−τ_σ) once σ >= τ_σ); 0 for base <= 0.
template <int W>
[[gnu::always_inline]] inline typename Ops<W>::Real gate_lanes(const GateParams& p,
                                                               typename Ops<W>::Real sigma,
                                                               typename Ops<W>::Real c) {
  using O = Ops<W>;
  using Real = typename O::Real;
  Real base = c;
  base = O::select(O::mask(sigma >= p.tau_sigma),
                   base + (sigma - p.tau_sigma) / (1.0 - p.tau_sigma), base);
  base = O::select(O::mask(base < 1.0), base, O::splat(1.0));
  Real w;
  // Exact products for the common exponents; pow() otherwise.
  if (p.lambda == 1.0)
    w = p.w_max * base;
  else if (p.lambda == 2.0)
    w = p.w_max * (base * base);
  else
    w = p.w_max * O::pow(base, p.lambda);
  return O::select(O::mask(base <= 0.0), O::splat(0.0), w);
}
