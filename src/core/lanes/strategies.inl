// The escape strategies from the field (docs/strategies.md): the strategy stage of the step,
// written once for every lane width and called from step.inl at the three places a strategy acts:
// the motor currents (avoid-past), the gate (reward-timeout) and the drive (progress-recovery,
// levy). Each acts only in the lanes whose row has it (ConditionLanes' strategy masks) and keeps
// the chemotaxis circuit and its motors. Its state is BasicStrategyState (forager.hpp); its
// random draws come from the lane's own stream, so a lane gets the bits of one agent's step.
// Included after ops.inl, in the same namespace, before step.inl.

/// Lane i of a lane vector (the value itself at width 1).
template <int W, class V>
[[gnu::always_inline]] inline auto strategy_lane(const V& v, int i) {
  if constexpr (W == 1) {
    (void)i;
    return v;
  } else {
    return v[i];
  }
}
template <int W, class V, class E>
[[gnu::always_inline]] inline void strategy_set_lane(V& v, int i, E e) {
  if constexpr (W == 1) {
    (void)i;
    v = e;
  } else {
    v[i] = e;
  }
}

/// x rounded towards zero, lane by lane (x finite and in range).
template <int W>
[[gnu::always_inline]] inline typename Ops<W>::Int strategy_trunc(typename Ops<W>::Real x) {
  if constexpr (W == 1)
    return static_cast<std::int64_t>(x);
  else
    return __builtin_convertvector(x, typename Ops<W>::Int);
}

/// base[index] lane by lane: AVX-512's and AVX2's gathers, a loop elsewhere (exact loads).
template <int W>
[[gnu::always_inline]] inline typename Ops<W>::Real strategy_gather(const double* base,
                                                                    typename Ops<W>::Int index) {
  using O = Ops<W>;
  if constexpr (W == 1) {
    return base[index];
  } else {
#if UNSTUCK_LANES_ISA == 3
    if constexpr (O::kAvx512)  // masked: GCC 12 warns on the plain one's undefined source
      return (typename O::Real)_mm512_mask_i64gather_pd(_mm512_setzero_pd(), 0xff,
                                                         (__m512i)index, base, 8);
#endif
#if UNSTUCK_LANES_ISA == 2
    if constexpr (O::kAvx2)
      return (typename O::Real)_mm256_mask_i64gather_pd(
          _mm256_setzero_pd(), base, (__m256i)index,
          _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
#endif
    typename O::Real r{};
    for (int i = 0; i < W; ++i) r[i] = base[index[i]];
    return r;
  }
}

/// A time in steps (nearest, at least 1): the strategies' constants are in seconds.
inline std::int64_t strategy_steps(double seconds, double dt) {
  return std::max<std::int64_t>(1, std::llround(seconds / dt));
}

/// Avoid-past (Balch and Arkin 1993, "Avoiding the past: a simple but effective strategy for
/// reactive navigation", ICRA): the seconds spent in each cell of a grid over the arena, counted
/// at the body's own position (which the paper's agent is not given), and a steering current
/// gain · g⊥, clamped to ±max_current, into LM and out of RM: g⊥ is the component across the
/// heading of −∇count, the gradient of the counts interpolated bilinearly between the centres
/// of the four cells around the body, so that the body's own cell, as its count grows, pushes it
/// away; a positive current, a right turn (ml > mr), turns the body down the gradient. The
/// counts are gathered lane by lane (the lanes' cells differ), the rest in lane arithmetic;
/// added to the net inputs of stage 2.
template <int W>
[[gnu::always_inline]] inline void strategy_currents(const ForagerModel& model,
                                                     const ConditionLanes<W>& condition,
                                                     LaneState<W>& s, typename Ops<W>::Int active,
                                                     typename Ops<W>::Real* net) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const Int avoid = condition.avoid_past & active;
  if (!O::any(avoid)) return;
  const StrategyParams::AvoidPast& p = model.scenario().strategies.avoid_past;
  const ForagerModel::VisitGrid& grid = model.visit_grid();
  const ForagerModel::Wiring& w = model.wiring();
  const double dt = model.scenario().dt, per_cell = 1.0 / p.cell;
  const double columns = static_cast<double>(grid.columns), rows = static_cast<double>(grid.rows);
  const Real zero = O::splat(0.0);
  // The position in cell units, clamped into the grid (a NaN to 0: a faulty lane's step is
  // discarded).
  Real fx = s.position.x * per_cell, fy = s.position.y * per_cell;
  fx = O::select(O::mask(fx >= 0.0), fx, zero);
  fy = O::select(O::mask(fy >= 0.0), fy, zero);
  // The four cell centres around the body: columns x0, x0 + 1 and rows y0, y0 + 1, and the
  // body's place between them, t in [0, 1].
  Real ax = fx - 0.5, ay = fy - 0.5;
  ax = O::select(O::mask(ax >= 0.0), ax, zero);
  ay = O::select(O::mask(ay >= 0.0), ay, zero);
  ax = O::select(O::mask(ax < columns - 1.0), ax, O::splat(columns - 1.0));
  ay = O::select(O::mask(ay < rows - 1.0), ay, O::splat(rows - 1.0));
  Int x0 = strategy_trunc<W>(ax), y0 = strategy_trunc<W>(ay);
  x0 = O::select(O::mask(x0 > grid.columns - 2), O::splat_int(grid.columns - 2), x0);
  y0 = O::select(O::mask(y0 > grid.rows - 2), O::splat_int(grid.rows - 2), y0);
  const Real tx = ax - O::to_real(x0), ty = ay - O::to_real(y0);
  // The body's own cell.
  const Int own_x = strategy_trunc<W>(O::select(O::mask(fx < columns), fx, O::splat(columns - 1.0)));
  const Int own_y = strategy_trunc<W>(O::select(O::mask(fy < rows), fy, O::splat(rows - 1.0)));
  const Int corner = y0 * grid.columns + x0, own = own_y * grid.columns + own_x;
  // The lanes' cells differ: gathers, of lane i's count of cell k at k · W + i.
  const double* counts = reinterpret_cast<const double*>(s.strategy.visits.data());
  Int at = corner * W;
  if constexpr (W > 1)
    for (int i = 0; i < W; ++i) at[i] += i;
  const Real c00 = strategy_gather<W>(counts, at);
  const Real c10 = strategy_gather<W>(counts, at + W);
  const Real c01 = strategy_gather<W>(counts, at + grid.columns * W);
  const Real c11 = strategy_gather<W>(counts, at + (grid.columns + 1) * W);
  const Real gx = ((1.0 - ty) * (c10 - c00) + ty * (c11 - c01)) * per_cell;
  const Real gy = ((1.0 - tx) * (c01 - c00) + tx * (c11 - c10)) * per_cell;
  // −∇count · (−sin θ, cos θ), the heading's right-hand normal (y downward), bounded.
  Real current = p.gain * (gx * s.heading_dir.y - gy * s.heading_dir.x);
  current = O::select(O::mask(current < -p.max_current), O::splat(-p.max_current), current);
  current = O::select(O::mask(p.max_current < current), O::splat(p.max_current), current);
  net[w.lm] = O::select(avoid, net[w.lm] + current, net[w.lm]);
  net[w.rm] = O::select(avoid, net[w.rm] - current, net[w.rm]);
  // The visit: dt more in the body's own cell.
  for (int i = 0; i < W; ++i) {
    if (strategy_lane<W>(avoid, i) == 0) continue;
    auto& cell = s.strategy.visits[static_cast<std::size_t>(strategy_lane<W>(own, i))];
    strategy_set_lane<W>(cell, i, strategy_lane<W>(cell, i) + dt);
  }
}

/// Reward-timeout, the obvious baseline: no reward (taste) for `time` seconds opens the gate
/// of the row's injection at `weight` for `duration` seconds, or until a reward; the clock
/// restarts at a reward and when the window closes. Sets the gate for the next step (stage 3).
template <int W>
[[gnu::always_inline]] inline void strategy_gate(const ForagerModel& model,
                                                 const ConditionLanes<W>& condition,
                                                 LaneState<W>& s, typename Ops<W>::Int active) {
  using O = Ops<W>;
  using Int = typename O::Int;
  const Int timeout = condition.reward_timeout & active;
  if (!O::any(timeout)) return;
  const Scenario& sc = model.scenario();
  const StrategyParams::RewardTimeout& p = sc.strategies.reward_timeout;
  BasicStrategyState<Lanes<W>>& st = s.strategy;
  const Int next = s.step + 1;  // steps taken once this one is
  const Int fed = timeout & O::mask(s.taste > 0.0);
  st.quiet_since = O::select(fed, next, st.quiet_since);
  st.open_left = O::select(fed, O::splat_int(0), st.open_left);
  const Int open = timeout & ~fed & O::mask(st.open_left > 0);
  st.open_left = O::select(open, st.open_left - 1, st.open_left);
  st.quiet_since = O::select(open & O::mask(st.open_left == 0), next, st.quiet_since);
  const Int opens = timeout & ~fed & ~open &
                    O::mask(next - st.quiet_since >= strategy_steps(p.time, sc.dt));
  st.open_left = O::select(opens, O::splat_int(strategy_steps(p.duration, sc.dt)), st.open_left);
  s.gate = O::select(timeout,
                     O::select(O::mask(st.open_left > 0), O::splat(p.weight), O::splat(0.0)),
                     s.gate);
}

/// The drive's strategies, before the heading and the move of stage 4 (`speed` [u/s] and `turn`
/// [rad] are the motors'; x0, y0 the pose at the step's start).
///
/// Progress-recovery (ROS 2 Nav2: nav2_controller/plugins/simple_progress_checker.cpp and the
/// round-robin recovery of nav2_bt_navigator's navigate_to_pose_w_replanning_and_recovery.xml;
/// ROS 1 move_base's oscillation check, move_base/src/move_base.cpp, is the same translation
/// test): moving more than `radius` from the baseline pose resets the baseline, its clock and
/// the ladder; `time` seconds without doing so runs the next rung of the ladder (spin by
/// spin_angle at spin_rate, wait, back up backup_length at backup_speed), overriding the motors
/// while it runs, then the pose where it ends is the new baseline (the rung does not reset the
/// ladder: one rung per failure, round robin, never aborting).
///
/// Levy (Viswanathan et al. 1999, "Optimizing the success of random searches", Nature 401):
/// once no reward has come for `time` seconds, a uniform reorientation (a turn uniform in
/// [−π, π)) now and after each flight, whose time is l / speed for a length l drawn from
/// P(l) ∝ l^−mu on [min_length, the arena's larger side] by inversion; a reward stops the walk.
template <int W>
[[gnu::always_inline]] inline void strategy_drive(const ForagerModel& model,
                                                  const ConditionLanes<W>& condition,
                                                  LaneState<W>& s, typename Ops<W>::Int active,
                                                  typename Ops<W>::Real x0,
                                                  typename Ops<W>::Real y0,
                                                  typename Ops<W>::Real& speed,
                                                  typename Ops<W>::Real& turn) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  using Bits = typename O::Bits;
  const Scenario& sc = model.scenario();
  BasicStrategyState<Lanes<W>>& st = s.strategy;
  const Int k = s.step;
  const Int progress = condition.progress_recovery & active;
  if (O::any(progress)) {
    const StrategyParams::ProgressRecovery& p = sc.strategies.progress_recovery;
    const Int take = progress & O::mask(st.base_step < 0);
    st.base_x = O::select(take, x0, st.base_x);
    st.base_y = O::select(take, y0, st.base_y);
    st.base_step = O::select(take, k, st.base_step);
    const Int idle = progress & O::mask(st.action == 0);
    const Real dx = x0 - st.base_x, dy = y0 - st.base_y;
    const Int moved = idle & O::mask(dx * dx + dy * dy > p.radius * p.radius);
    st.base_x = O::select(moved, x0, st.base_x);
    st.base_y = O::select(moved, y0, st.base_y);
    st.base_step = O::select(moved, k, st.base_step);
    st.rung = O::select(moved, O::splat_int(0), st.rung);
    const Int stalled = idle & ~moved & O::mask(k - st.base_step >= strategy_steps(p.time, sc.dt));
    const std::int64_t spin_steps = strategy_steps(p.spin_angle / p.spin_rate, sc.dt);
    const std::int64_t wait_steps = strategy_steps(p.wait_time, sc.dt);
    const std::int64_t backup_steps = strategy_steps(p.backup_length / p.backup_speed, sc.dt);
    const Int rung_steps = O::select(
        O::mask(st.rung == 0), O::splat_int(spin_steps),
        O::select(O::mask(st.rung == 1), O::splat_int(wait_steps), O::splat_int(backup_steps)));
    st.action = O::select(stalled, st.rung + 1, st.action);
    st.action_left = O::select(stalled, rung_steps, st.action_left);
    st.rung = O::select(stalled, O::select(O::mask(st.rung == 2), O::splat_int(0), st.rung + 1),
                        st.rung);
    const Int acting = progress & O::mask(st.action != 0);
    if (O::any(acting)) {
      const double spin_turn = p.spin_angle / static_cast<double>(spin_steps);
      speed = O::select(acting & O::mask(st.action == 3), O::splat(-p.backup_speed),
                        O::select(acting, O::splat(0.0), speed));
      turn = O::select(acting & O::mask(st.action == 1), O::splat(spin_turn),
                       O::select(acting, O::splat(0.0), turn));
      st.action_left = O::select(acting, st.action_left - 1, st.action_left);
      const Int done = acting & O::mask(st.action_left == 0);
      st.action = O::select(done, O::splat_int(0), st.action);
      st.base_step = O::select(done, O::splat_int(-1), st.base_step);
    }
  }
  const Int walk = condition.levy & active;
  if (O::any(walk)) {
    const StrategyParams::Levy& p = sc.strategies.levy;
    const Int fed = walk & O::mask(s.taste > 0.0);
    st.quiet_since = O::select(fed, k + 1, st.quiet_since);
    st.next_turn = O::select(fed, O::splat_int(-1), st.next_turn);
    const Int starts = walk & ~fed & O::mask(st.next_turn < 0) &
                       O::mask(k - st.quiet_since >= strategy_steps(p.time, sc.dt));
    st.next_turn = O::select(starts, k, st.next_turn);
    const Int turning = walk & ~fed & O::mask(st.next_turn == k);
    if (O::any(turning)) {
      constexpr double pi = std::numbers::pi;
      Bits(&words)[4] = stream_words(s);
      const Real reorient = O::uniform(words, turning, -pi, pi);
      const Real u = O::uniform(words, turning, 0.0, 1.0);
      // Inversion of the truncated power law: F(l) = (a − l^(1−mu)) / (a − b).
      const double longest = std::max(sc.arena.width, sc.arena.height);
      const double a = std::pow(p.min_length, 1.0 - p.mu), b = std::pow(longest, 1.0 - p.mu);
      const Real length = O::pow(a - u * (a - b), 1.0 / (1.0 - p.mu));
      const Real flight = length / (p.speed * sc.dt) + 0.5;  // steps, rounded below
      Int steps = strategy_trunc<W>(flight);
      steps = O::select(O::mask(steps < 1), O::splat_int(1), steps);
      turn = O::select(turning, turn + reorient, turn);
      st.next_turn = O::select(turning, k + steps, st.next_turn);
    }
  }
}
