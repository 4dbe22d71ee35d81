// The stasis detector, the cycle detector and the gate (../shared/spec/detectors.md) and the
// recurrence detector (docs/spec/recurrence.md), written once for every lane width:
// StasisDetector, CycleDetector, RecurrenceDetector and gate_weight (detectors.cpp) are their
// width-1 instances, and the forager's step runs them on one agent or on W lanes. Each
// update applies where `on` is set and leaves the other lanes as they were. Included after
// ops.inl, in the same namespace.

/// σ: one sample `in` of `count` sensors and its reward, where `on` is set; dt is the step. `st`:
/// the stasis detector's state over lane types whose Real and Int are Ops<W>'s.
template <int W, class T, class Count>
UNSTUCK_STAGE inline void stasis_update(const StasisParams& p, double dt,
                                        BasicStasisState<T>& st,
                                        const typename Ops<W>::Real* in,
                                        typename Ops<W>::Real reward,
                                        typename Ops<W>::Int on, Count count) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  Real* previous = std::data(st.previous);
  Real& sigma = st.sigma;
  Real& rate = st.rate;
  Int& started = st.started;
  const Int update = on & started;  // the first sample only becomes the previous one
  if constexpr (W == 1) {
    // One lane: plain branches, each computing only what its side needs (the selects below
    // compute both sides), the same operations on the path taken.
    if (on == 0) return;
    if (update != 0) {
      double change = 0.0;
      for (std::size_t i = 0; i < count; ++i) change += std::abs(in[i] - previous[i]);
      const double r = change / (static_cast<double>(count) * dt);
      double next = 0.0;
      if (!(reward != 0.0)) {
        if (r < p.tau_s) {
          const double up = sigma + p.k2 * dt;
          next = up < 1.0 ? up : 1.0;
        } else {
          const double down = sigma - p.k1 * dt;
          next = 0.0 < down ? down : 0.0;
        }
      }
      rate = r;
      sigma = next;
    }
    started |= on;
    for (std::size_t i = 0; i < count; ++i) previous[i] = in[i];
    return;
  }
  Real change = O::splat(0.0);
  for (std::size_t i = 0; i < count; ++i) change += O::vabs(in[i] - previous[i]);
  const Real r = change / (static_cast<double>(count) * dt);
  const Real up = sigma + p.k2 * dt;
  const Real down = sigma - p.k1 * dt;
  // reward ? 0 : rate < τ_s ? min(1, up) : max(0, down)
  Real s = O::select(O::mask(r < p.tau_s), O::select(O::mask(up < 1.0), up, O::splat(1.0)),
                     O::select(O::mask(0.0 < down), down, O::splat(0.0)));
  s = O::select(O::mask(reward != 0.0), O::splat(0.0), s);
  rate = O::select(update, r, rate);
  sigma = O::select(update, s, sigma);
  started |= on;
  for (std::size_t i = 0; i < count; ++i) previous[i] = O::select(on, in[i], previous[i]);
}

/// c: one sample `in` of `count` sensors, where `on` is set; dt is the step. `st`: the cycle
/// detector's state (k the index of the last sample, −1 before any; e0, e1 the times of each
/// sensor's last two events, NaN: none), over lane types whose Real and Int are Ops<W>'s.
template <int W, class T, class Count>
UNSTUCK_STAGE inline void cycle_update(const CycleParams& p, double dt,
                                       BasicCycleState<T>& st,
                                       const typename Ops<W>::Real* in,
                                       typename Ops<W>::Int on, Count count) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  Real* previous = std::data(st.previous);
  Real* tau = std::data(st.tau);
  Real* e0 = std::data(st.e0);
  Real* e1 = std::data(st.e1);
  Real& c = st.c;
  Int& k_last = st.k;
  Int& last_hits = st.hits;
  const Int k = k_last + 1;
  if constexpr (W == 1) {
    // One lane: plain branches (as stasis_update's); an event, rare, is the only path that
    // needs the time, the interval test and the event times.
    if (on == 0) return;
    k_last = k;
    if (k == 0) {  // the first sample: the thresholds start at it
      for (std::size_t i = 0; i < count; ++i) tau[i] = previous[i] = in[i];
      last_hits = 0;
      return;
    }
    const double adapt = p.alpha_tau * dt;
    std::int64_t hits = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const double s = in[i], threshold = tau[i];
      if (previous[i] < threshold && s >= threshold) {
        const double t = static_cast<double>(k) * dt, t0 = e0[i], t1 = e1[i];
        hits += std::abs((t - t1) - (t1 - t0)) < p.window ? 1 : 0;
        e0[i] = t1;
        e1[i] = t;
      }
      tau[i] = threshold + adapt * (s - threshold);
      previous[i] = s;
    }
    last_hits = hits;
    const double raised = c + dt * (-p.k3 + p.k4 * static_cast<double>(hits));
    const double at_least = raised < 0.0 ? 0.0 : raised;
    c = 1.0 < at_least ? 1.0 : at_least;
    return;
  }
  k_last = O::select(on, k, k_last);
  const Int first = on & O::mask(k == 0);
  const Int update = on & ~O::mask(k == 0);
  const Real t = O::to_real(k) * dt;
  const double adapt = p.alpha_tau * dt;
  Int hits = O::splat_int(0);
  for (std::size_t i = 0; i < count; ++i) {
    // Each field read once (a store to one array could alias the others' loads).
    const Real s = in[i], before = previous[i], threshold = tau[i], t0 = e0[i], t1 = e1[i];
    // An upward crossing of the adaptive threshold; NaN times (no event yet) never count.
    const Int event = update & O::mask(before < threshold) & O::mask(s >= threshold);
    hits -= event & O::mask(O::vabs((t - t1) - (t1 - t0)) < p.window);
    e0[i] = O::select(event, t1, t0);
    e1[i] = O::select(event, t, t1);
    tau[i] = O::select(update, threshold + adapt * (s - threshold), O::select(first, s, threshold));
    previous[i] = O::select(on, s, before);
  }
  last_hits = O::select(on, hits, last_hits);
  // clamp(c + dt (−k3 + k4 hits), 0, 1)
  const Real raised = c + dt * (-p.k3 + p.k4 * O::to_real(hits));
  const Real at_least = O::select(O::mask(raised < 0.0), O::splat(0.0), raised);
  const Real clamped = O::select(O::mask(1.0 < at_least), O::splat(1.0), at_least);
  c = O::select(update, clamped, c);
}

/// `times` (>= 1) more updates of one agent's cycle detector with the sample it saw last
/// (st.previous holds it, st.k >= 0): the bits of `times` cycle_update calls. A sample seen
/// again crosses no threshold (no event, no hit), so each τ_i and c is a function of itself
/// alone, and each runs on by itself until it changes no bit (after which no later update
/// changes it either) or the updates are made. Stopping there matters beyond speed: a threshold
/// decaying towards a zero input stalls among the subnormal numbers, where every further update
/// is slow arithmetic.
template <class T>
inline void cycle_repeat(const CycleParams& p, double dt, BasicCycleState<T>& st,
                         std::size_t count, long long times) {
  const double* previous = std::data(st.previous);
  double* tau = std::data(st.tau);
  double& c = st.c;
  std::int64_t& k_last = st.k;
  std::int64_t& last_hits = st.hits;
  const double adapt = p.alpha_tau * dt;
  for (std::size_t i = 0; i < count; ++i) {
    const double s = previous[i];
    double t = tau[i];
    for (long long k = 0; k < times; ++k) {
      const double next = t + adapt * (s - t);
      if (std::bit_cast<std::uint64_t>(next) == std::bit_cast<std::uint64_t>(t)) break;
      t = next;
    }
    tau[i] = t;
  }
  const double fall = dt * (-p.k3 + p.k4 * 0.0);  // cycle_update's step of c with no hit
  double level = c;
  for (long long k = 0; k < times; ++k) {
    const double raised = level + fall;
    const double at_least = raised < 0.0 ? 0.0 : raised;
    const double next = 1.0 < at_least ? 1.0 : at_least;
    if (std::bit_cast<std::uint64_t>(next) == std::bit_cast<std::uint64_t>(level)) break;
    level = next;
  }
  c = level;
  k_last += times;
  last_hits = 0;
}

/// a: how many checks old a ring sample must be for a return to it to count, ⌈L / (S·Δt)⌉
/// (docs/spec/recurrence.md).
inline std::int64_t recurrence_lag_checks(const RecurrenceParams& p, double dt) {
  return static_cast<std::int64_t>(std::ceil(p.lag / (static_cast<double>(p.stride) * dt)));
}

/// The squared distance d² from a ring sample q (q(i): sensor i, of R, a lane vector or a pair
/// of slots) to the chord from `last` along `chord`, inv = 1 / |chord|² (0 for no chord): q − last
/// projected on the chord, the projection's parameter t clamped to [0, 1], then the squared
/// length of the rest.
template <class R, class Sample, class Scalar, class Count>
[[gnu::always_inline]] inline R recurrence_chord_distance2(Sample q, const Scalar* last,
                                                           const Scalar* chord, Scalar inv,
                                                           Count count) {
  R dot{};
  for (std::size_t i = 0; i < count; ++i) dot += (q(i) - last[i]) * chord[i];
  R t = dot * inv;
  t = 0.0 < t ? t : R{};        // max(0, t)
  t = t < 1.0 ? t : R{} + 1.0;  // min(1, t)
  R d2{};
  for (std::size_t i = 0; i < count; ++i) {
    const R rest = (q(i) - last[i]) - t * chord[i];
    d2 += rest * rest;
  }
  return d2;
}

/// The test of one ring slot (or of two, or of W lanes' slots: M the mask type of D) at a check:
/// a return if the slot is old enough (`ready`), the stream has been away from it and d² <= ε²·n;
/// then away once d² > η²·n, no longer after a return. Returns the return mask.
template <class M, class D>
[[gnu::always_inline]] inline M recurrence_slot_test(D d2, double tol2, double exc2, M ready,
                                                     M& away, M check) {
  M near, far;
  if constexpr (std::is_arithmetic_v<D>) {  // one slot: masks 0 or −1
    near = -static_cast<M>(d2 <= tol2);
    far = -static_cast<M>(d2 > exc2);
  } else {  // vector comparisons give 0 or −1 per element
    near = d2 <= tol2;
    far = d2 > exc2;
  }
  const M returns = check & ready & away & near;
  away = (check & ((away & ~returns) | far)) | (~check & away);
  return returns;
}

/// r: one sample `in` of `count` sensors, where `on` is set; dt is the step. `st`: the
/// recurrence detector's state (UNSTUCK_RECURRENCE_FIELDS, detectors.hpp) over lane types whose
/// Real and Int are Ops<W>'s: phase the samples since the last check (a check is every
/// stride-th sample), checks the checks so far, pos the slot the next check's sample goes to
/// (checks mod slots), last the last check's sample; the ring's p.slots slots, sensor-major
/// (slot j, sensor i at i·slots + j): ring the samples, ring_ready all ones once a slot's
/// sample is a checks old, ring_away all ones once the stream has been farther than η from it
/// at a check; last_return all ones if the last check found a return. `work`: room for count
/// values (working space, no state).
template <int W, class T, class Count>
UNSTUCK_STAGE inline void recurrence_update(const RecurrenceParams& p, double dt,
                                            BasicRecurrenceState<T>& st,
                                            typename Ops<W>::Real* work,
                                            const typename Ops<W>::Real* in,
                                            typename Ops<W>::Int on, Count count) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  Real* last = std::data(st.last);
  Real* ring = std::data(st.ring);
  Int* ring_ready = std::data(st.ring_ready);
  Int* ring_away = std::data(st.ring_away);
  Real& r = st.r;
  Int& phase = st.phase;
  Int& checks = st.checks;
  Int& pos = st.pos;
  Int& last_return = st.last_return;
  const std::int64_t last_phase = p.stride - 1, slot_count = p.slots;  // int64_t, as Int's lanes
  const Int check = on & O::mask(phase == last_phase);
  phase = O::select(on, O::select(check, O::splat_int(0), phase + 1), phase);
  if (!O::any(check)) return;

  // The check: the stream's path since the last check, the chord from `last` to the present
  // sample, against every sample in the ring.
  const auto slots = static_cast<std::size_t>(p.slots);
  const double n = static_cast<double>(count);
  const double tol2 = n * p.tolerance * p.tolerance;
  const double exc2 = n * p.excursion * p.excursion;
  const std::int64_t lag = recurrence_lag_checks(p, dt);
  // The sample taken `lag` checks ago (if any, and if still in the ring) becomes old enough.
  if (lag >= 1 && lag <= p.slots) {
    const Int back = pos - lag;
    const Int index = O::select(O::mask(back < 0), back + slot_count, back);
    const Int ready = check & O::mask(checks >= lag);
    if constexpr (W == 1) {
      if (ready != 0) ring_ready[static_cast<std::size_t>(index)] = -1;
    } else {
      for (std::size_t j = 0; j < slots; ++j)
        ring_ready[j] |= ready & O::mask(index == static_cast<std::int64_t>(j));
    }
  }
  Real* chord = work;
  Real vv = O::splat(0.0);
  for (std::size_t i = 0; i < count; ++i) {
    chord[i] = in[i] - last[i];
    vv += chord[i] * chord[i];
  }
  const Int moved = O::mask(vv > 0.0);
  const Real inv = O::select(moved, 1.0 / O::select(moved, vv, O::splat(1.0)), O::splat(0.0));
  Int found = O::splat_int(0);
  std::size_t j = 0;
  if constexpr (W == 1) {
    // One lane takes the slots two at a time, in vectors of two: the same operations on each.
    using Pair = double __attribute__((vector_size(16)));
    using PairMask = std::int64_t __attribute__((vector_size(16)));
    PairMask found2{};
    for (; j + 2 <= slots; j += 2) {
      const Pair d2 = recurrence_chord_distance2<Pair>(
          [&](std::size_t i) {
            Pair q;
            std::memcpy(&q, ring + i * slots + j, sizeof q);
            return q;
          },
          last, chord, inv, count);
      PairMask ready, away;
      std::memcpy(&ready, ring_ready + j, sizeof ready);
      std::memcpy(&away, ring_away + j, sizeof away);
      found2 |= recurrence_slot_test(d2, tol2, exc2, ready, away, PairMask{} - 1);
      std::memcpy(ring_away + j, &away, sizeof away);
    }
    found = found2[0] | found2[1];
  }
  for (; j < slots; ++j) {
    const Real d2 = recurrence_chord_distance2<Real>(
        [&](std::size_t i) { return ring[i * slots + j]; }, last, chord, inv, count);
    found |= recurrence_slot_test(d2, tol2, exc2, ring_ready[j], ring_away[j], check);
  }
  // The present sample into the ring, over the oldest one; old enough at once if a = 0.
  const Int fresh = O::splat_int(lag <= 0 ? -1 : 0);
  if constexpr (W == 1) {
    const auto k = static_cast<std::size_t>(pos);
    for (std::size_t i = 0; i < count; ++i) ring[i * slots + k] = in[i];
    ring_ready[k] = fresh;
    ring_away[k] = 0;
  } else {
    for (std::size_t k = 0; k < slots; ++k) {
      const Int write = check & O::mask(pos == static_cast<std::int64_t>(k));
      for (std::size_t i = 0; i < count; ++i)
        ring[i * slots + k] = O::select(write, in[i], ring[i * slots + k]);
      ring_ready[k] = O::select(write, fresh, ring_ready[k]);
      ring_away[k] = O::select(write, O::splat_int(0), ring_away[k]);
    }
  }
  for (std::size_t i = 0; i < count; ++i) last[i] = O::select(check, in[i], last[i]);
  // A return raises r by (S·Δt)·growth, none lowers it by (S·Δt)·decay, within [0, 1].
  const double check_time = static_cast<double>(p.stride) * dt;
  const Real up = r + check_time * p.growth;
  const Real down = r - check_time * p.decay;
  const Real next = O::select(found, O::select(O::mask(up < 1.0), up, O::splat(1.0)),
                              O::select(O::mask(0.0 < down), down, O::splat(0.0)));
  r = O::select(check, next, r);
  last_return = O::select(check, found, last_return);
  checks = O::select(check, checks + 1, checks);
  const Int next_pos = pos + 1;
  pos = O::select(check, O::select(O::mask(next_pos == slot_count), O::splat_int(0), next_pos), pos);
}

/// The gate: w_max · min(1, base)^λ, base = c (+ (σ−τ_σ)/(1−τ_σ) once σ >= τ_σ); 0 for base <= 0.
template <int W>
UNSTUCK_STAGE inline typename Ops<W>::Real gate_lanes(const GateParams& p,
                                                      typename Ops<W>::Real sigma,
                                                      typename Ops<W>::Real c) {
  using O = Ops<W>;
  using Real = typename O::Real;
  Real base = c;
  if constexpr (W == 1) {  // one lane: the quotient only where σ is at the threshold or above
    if (sigma >= p.tau_sigma) base = base + (sigma - p.tau_sigma) / (1.0 - p.tau_sigma);
  } else {
    base = O::select(O::mask(sigma >= p.tau_sigma),
                     base + (sigma - p.tau_sigma) / (1.0 - p.tau_sigma), base);
  }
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
