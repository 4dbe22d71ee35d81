// The stasis detector, the cycle detector and the gate (../shared/spec/detectors.md) and the
// recurrence detector (docs/spec/recurrence.md), written once for every lane width:
// StasisDetector, CycleDetector, RecurrenceDetector and gate_weight (detectors.cpp) are their
// width-1 instances, and the forager's step runs them on one agent or on W lanes. Each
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

/// a: the fewest checks a ring sample must be older than the present check for a return to it to
/// count, ⌈L / (S·Δt)⌉ (docs/spec/recurrence.md).
inline std::int64_t recurrence_lag_checks(const RecurrenceParams& p) {
  return static_cast<std::int64_t>(std::ceil(p.lag / (static_cast<double>(p.stride) * p.dt)));
}

/// r: one sample `in` of `count` sensors, where `on` is set. phase: samples since the last check
/// (a check is every stride-th sample); checks: the checks so far; pos: the slot the next check's
/// sample goes to (checks mod slots); last: the last check's sample; chord: room for `count`
/// values (working space, no state). The ring's p.slots slots,
/// sensor-major (slot j, sensor i at i·slots + j): ring the samples, ring_check the check each
/// was taken at (−1: empty), ring_away all ones once the stream has been farther than η from it
/// at a check. last_return: all ones if the last check found a return.
template <int W, class Count>
[[gnu::always_inline]] inline void recurrence_update(
    const RecurrenceParams& p, typename Ops<W>::Real* last, typename Ops<W>::Real* chord,
    typename Ops<W>::Real* ring,
    typename Ops<W>::Int* ring_check, typename Ops<W>::Int* ring_away, typename Ops<W>::Real& r,
    typename Ops<W>::Int& phase, typename Ops<W>::Int& checks, typename Ops<W>::Int& pos,
    typename Ops<W>::Int& last_return, const typename Ops<W>::Real* in, typename Ops<W>::Int on,
    Count count) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const Int check = on & O::mask(phase == p.stride - 1);
  phase = O::select(on, O::select(check, O::splat_int(0), phase + 1), phase);
  if (!O::any(check)) return;

  // The check: the stream's path since the last check, the chord from `last` to the present
  // sample, against every sample in the ring.
  const auto slots = static_cast<std::size_t>(p.slots);
  const double n = static_cast<double>(count);
  const double tol2 = n * p.tolerance * p.tolerance;
  const double exc2 = n * p.excursion * p.excursion;
  const std::int64_t lag = recurrence_lag_checks(p);
  Real vv = O::splat(0.0);
  for (std::size_t i = 0; i < count; ++i) {
    chord[i] = in[i] - last[i];
    vv += chord[i] * chord[i];
  }
  const Int moved = O::mask(vv > 0.0);
  const Real inv = O::select(moved, 1.0 / O::select(moved, vv, O::splat(1.0)), O::splat(0.0));
  Int found = O::splat_int(0);
  for (std::size_t j = 0; j < slots; ++j) {
    // The squared distance d² from ring sample q to the chord: q − last projected on the chord,
    // the projection's parameter t clamped to [0, 1], then the squared length of the rest.
    Real dot = O::splat(0.0);
    for (std::size_t i = 0; i < count; ++i) dot += (ring[i * slots + j] - last[i]) * chord[i];
    Real t = dot * inv;
    t = O::select(O::mask(0.0 < t), t, O::splat(0.0));
    t = O::select(O::mask(t < 1.0), t, O::splat(1.0));
    Real d2 = O::splat(0.0);
    for (std::size_t i = 0; i < count; ++i) {
      const Real rest = (ring[i * slots + j] - last[i]) - t * chord[i];
      d2 += rest * rest;
    }
    const Int filled = O::mask(ring_check[j] >= 0);
    const Int old_enough = O::mask(checks - ring_check[j] >= lag);
    const Int returns = check & filled & old_enough & ring_away[j] & O::mask(d2 <= tol2);
    found |= returns;
    const Int away = (ring_away[j] & ~returns) | (filled & O::mask(d2 > exc2));
    ring_away[j] = O::select(check, away, ring_away[j]);
  }
  // The present sample into the ring, over the oldest one.
  if constexpr (W == 1) {
    const auto j = static_cast<std::size_t>(pos);
    for (std::size_t i = 0; i < count; ++i) ring[i * slots + j] = in[i];
    ring_check[j] = checks;
    ring_away[j] = 0;
  } else {
    for (std::size_t j = 0; j < slots; ++j) {
      const Int write = check & O::mask(pos == static_cast<std::int64_t>(j));
      for (std::size_t i = 0; i < count; ++i)
        ring[i * slots + j] = O::select(write, in[i], ring[i * slots + j]);
      ring_check[j] = O::select(write, checks, ring_check[j]);
      ring_away[j] = O::select(write, O::splat_int(0), ring_away[j]);
    }
  }
  for (std::size_t i = 0; i < count; ++i) last[i] = O::select(check, in[i], last[i]);
  // A return raises r by (S·Δt)·growth, none lowers it by (S·Δt)·decay, within [0, 1].
  const double check_time = static_cast<double>(p.stride) * p.dt;
  const Real up = r + check_time * p.growth;
  const Real down = r - check_time * p.decay;
  const Real next = O::select(found, O::select(O::mask(up < 1.0), up, O::splat(1.0)),
                              O::select(O::mask(0.0 < down), down, O::splat(0.0)));
  r = O::select(check, next, r);
  last_return = O::select(check, found, last_return);
  checks = O::select(check, checks + 1, checks);
  const Int next_pos = pos + 1;
  pos = O::select(check, O::select(O::mask(next_pos == p.slots), O::splat_int(0), next_pos), pos);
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
