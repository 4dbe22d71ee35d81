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
                    O::mask(next - st.quiet_since >= steps_of(p.time, sc.dt));
  st.open_left = O::select(opens, O::splat_int(steps_of(p.duration, sc.dt)), st.open_left);
  s.gate = O::select(timeout,
                     O::select(O::mask(st.open_left > 0), O::splat(p.weight), O::splat(0.0)),
                     s.gate);
}

/// The drive's strategies, before the heading and the move of stage 4 (`speed` [u/s] and `turn`
/// [rad] are the motors'; x0, y0 the pose at the step's start).
///
/// Progress-recovery (ROS 2 Nav2: nav2_controller/plugins/simple_progress_checker.cpp, and the
/// recovery of nav2_bt_navigator's navigate_to_pose_w_replanning_and_recovery.xml as
/// nav2_behavior_tree's RecoveryNode and RoundRobin run it): moving more than `radius` from the
/// baseline pose resets the baseline and its clock (and, with reset_on_progress, the round
/// robin: move_base/src/move_base.cpp's rule); `time` seconds without doing so runs the round
/// robin's next rung (clear: a step standing, as clearing the costmaps moves nothing; spin by
/// spin_angle at spin_rate; wait; back up backup_length at backup_speed), overriding the motors
/// while it runs; a blocked back-up fails and the next rung runs at once; a rung run to its end
/// is a retry, after which the pose is the new baseline. After `retries` retries without a
/// reward the checker gives up until the next reward (the RecoveryNode fails the navigation).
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
    const std::int64_t allowance = steps_of(p.time, sc.dt);
    const std::int64_t spin_steps = steps_of(p.spin_angle / p.spin_rate, sc.dt);
    const std::int64_t wait_steps = steps_of(p.wait_time, sc.dt);
    const std::int64_t backup_steps = steps_of(p.backup_length / p.backup_speed, sc.dt);
    // Starts the round robin's current rung in the lanes of `m` and moves the round robin on
    // (Nav2's RoundRobin goes on from the next behaviour whether this one succeeds or fails).
    auto start_rung = [&](Int m) {
      const Int r = st.rung;
      const Int steps = O::select(
          O::mask(r == 0), O::splat_int(1),
          O::select(O::mask(r == 1), O::splat_int(spin_steps),
                    O::select(O::mask(r == 2), O::splat_int(wait_steps),
                              O::splat_int(backup_steps))));
      st.action = O::select(m, r + 1, st.action);
      st.action_left = O::select(m, steps, st.action_left);
      st.fired_clear = O::select(m & O::mask(r == 0), st.fired_clear + 1, st.fired_clear);
      st.fired_spin = O::select(m & O::mask(r == 1), st.fired_spin + 1, st.fired_spin);
      st.fired_wait = O::select(m & O::mask(r == 2), st.fired_wait + 1, st.fired_wait);
      st.fired_backup = O::select(m & O::mask(r == 3), st.fired_backup + 1, st.fired_backup);
      st.last_x = O::select(m, x0, st.last_x);
      st.last_y = O::select(m, y0, st.last_y);
      st.rung = O::select(m, O::select(O::mask(r == 3), O::splat_int(0), r + 1), st.rung);
    };
    // A reward is the goal reached (the RecoveryNode's first child succeeds): its retries start
    // again, and a checker that had given up watches again.
    const Int fed = progress & O::mask(s.taste > 0.0);
    st.retries = O::select(fed, O::splat_int(0), st.retries);
    st.base_step = O::select(fed & O::mask(st.base_step == -2), O::splat_int(-1), st.base_step);
    const Int take = progress & O::mask(st.base_step == -1);
    st.base_x = O::select(take, x0, st.base_x);
    st.base_y = O::select(take, y0, st.base_y);
    st.base_step = O::select(take, k, st.base_step);
    const Int watching = progress & O::mask(st.action == 0) & O::mask(st.base_step >= 0);
    const Real dx = x0 - st.base_x, dy = y0 - st.base_y;
    const Int moved = watching & O::mask(dx * dx + dy * dy > p.radius * p.radius);
    st.base_x = O::select(moved, x0, st.base_x);
    st.base_y = O::select(moved, y0, st.base_y);
    st.base_step = O::select(moved, k, st.base_step);
    if (p.reset_on_progress) st.rung = O::select(moved, O::splat_int(0), st.rung);
    const Int stalled = watching & ~moved & O::mask(k - st.base_step >= allowance);
    // Retries used up: Nav2's navigation aborts; here the checker waits for the next reward.
    const Int exhausted = stalled & O::mask(st.retries >= static_cast<std::int64_t>(p.retries));
    st.gave_up = O::select(exhausted, st.gave_up + 1, st.gave_up);
    st.base_step = O::select(exhausted, O::splat_int(-2), st.base_step);
    start_rung(stalled & ~exhausted);
    Int acting = progress & O::mask(st.action != 0);
    if (O::any(acting)) {
      // A back-up that moved the body less than half its step since the last one is blocked
      // (a wall behind): it fails, as Nav2's BackUp reports a collision ahead, and the round
      // robin runs the next rung at once.
      const Int backing = acting & O::mask(st.action == 4);
      const Real bx = x0 - st.last_x, by = y0 - st.last_y;
      const double half_step = 0.5 * p.backup_speed * sc.dt;
      const Int blocked = backing & O::mask(st.action_left != backup_steps) &
                          O::mask(bx * bx + by * by < half_step * half_step);
      st.last_x = O::select(backing, x0, st.last_x);
      st.last_y = O::select(backing, y0, st.last_y);
      st.rung_failures = O::select(blocked, st.rung_failures + 1, st.rung_failures);
      start_rung(blocked);
      const double spin_turn = p.spin_angle / static_cast<double>(spin_steps);
      speed = O::select(acting & O::mask(st.action == 4), O::splat(-p.backup_speed),
                        O::select(acting, O::splat(0.0), speed));
      turn = O::select(acting & O::mask(st.action == 2), O::splat(spin_turn),
                       O::select(acting, O::splat(0.0), turn));
      st.action_left = O::select(acting, st.action_left - 1, st.action_left);
      // A rung run to its end succeeded: one retry used, and the checker starts afresh.
      const Int done = acting & O::mask(st.action_left == 0);
      st.action = O::select(done, O::splat_int(0), st.action);
      st.base_step = O::select(done, O::splat_int(-1), st.base_step);
      st.retries = O::select(done, st.retries + 1, st.retries);
    }
  }
  const Int random_turn = condition.progress_random_turn & active;
  if (O::any(random_turn)) {
    const StrategyParams::ProgressRandomTurn& p = sc.strategies.progress_random_turn;
    const Int take = random_turn & O::mask(st.base_step == -1);
    st.base_x = O::select(take, x0, st.base_x);
    st.base_y = O::select(take, y0, st.base_y);
    st.base_step = O::select(take, k, st.base_step);
    const Int watching = random_turn & O::mask(st.action == 0);
    const Real dx = x0 - st.base_x, dy = y0 - st.base_y;
    const Int moved = watching & O::mask(dx * dx + dy * dy > p.radius * p.radius);
    st.base_x = O::select(moved, x0, st.base_x);
    st.base_y = O::select(moved, y0, st.base_y);
    st.base_step = O::select(moved, k, st.base_step);
    const Int stalled =
        watching & ~moved & O::mask(k - st.base_step >= steps_of(p.time, sc.dt));
    if (O::any(stalled)) {
      // One draw from the lane's stream: the turn, uniform in [−π, π), made at turn_rate in
      // whole steps (at least one).
      constexpr double pi = std::numbers::pi;
      Bits(&words)[4] = stream_words(s);
      const Real angle = O::uniform(words, stalled, -pi, pi);
      const Real size = O::select(O::mask(angle < 0.0), -angle, angle);
      Int steps = strategy_trunc<W>(size / (p.turn_rate * sc.dt) + 0.5);
      steps = O::select(O::mask(steps < 1), O::splat_int(1), steps);
      st.turn_step = O::select(stalled, angle / O::to_real(steps), st.turn_step);
      st.action = O::select(stalled, O::splat_int(1), st.action);
      st.action_left = O::select(stalled, steps, st.action_left);
      st.fired_spin = O::select(stalled, st.fired_spin + 1, st.fired_spin);
    }
    const Int acting = random_turn & O::mask(st.action != 0);
    if (O::any(acting)) {
      const Int turning = acting & O::mask(st.action == 1);
      const Int driving = acting & O::mask(st.action == 2);
      speed = O::select(driving, O::splat(p.speed), O::select(acting, O::splat(0.0), speed));
      turn = O::select(turning, st.turn_step, O::select(acting, O::splat(0.0), turn));
      st.action_left = O::select(acting, st.action_left - 1, st.action_left);
      const Int turned = turning & O::mask(st.action_left == 0);
      st.action = O::select(turned, O::splat_int(2), st.action);
      st.action_left =
          O::select(turned, O::splat_int(steps_of(p.drive_time, sc.dt)), st.action_left);
      const Int driven = driving & O::mask(st.action_left == 0);
      st.action = O::select(driven, O::splat_int(0), st.action);
      st.base_step = O::select(driven, O::splat_int(-1), st.base_step);
    }
  }
  const Int walk = condition.levy & active;
  if (O::any(walk)) {
    const StrategyParams::Levy& p = sc.strategies.levy;
    const Int fed = walk & O::mask(s.taste > 0.0);
    st.quiet_since = O::select(fed, k + 1, st.quiet_since);
    st.next_turn = O::select(fed, O::splat_int(-1), st.next_turn);
    const Int starts = walk & ~fed & O::mask(st.next_turn < 0) &
                       O::mask(k - st.quiet_since >= steps_of(p.time, sc.dt));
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
