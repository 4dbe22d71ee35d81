// The forager's step, written once for every lane width: ForagerModel::step is its width-1
// instance (step_scalar.cpp) and ForagerBatch<W>::step runs it on W trials at once
// (step_avx2.cpp, step_avx512.cpp, step_portable.cpp). The stages are the paper's: sense and eat,
// the network with the condition's currents, the detectors and the gate, the differential drive
// and the collision, and the numerical guard. Each lane gets the bits one agent would get: the
// same IEEE operations in the same order, branches of one agent's step written as per-lane
// selects, rare paths (a special argument to sin, cos or log1p, a gate exponent other than 1 or 2)
// taken with the scalar code for the lanes that need them. Included after ops.inl, detectors.inl,
// ctrnn.inl and motion.inl, in the same namespace. The escape strategies' stage is
// strategies.inl, called at the three places a strategy acts.

#include "strategies.inl"

/// One step of the lanes of `active`; returns the lanes whose step left their position, heading
/// and every neuron's potential with the same bits (an agent pinned against a barrier whose
/// network has settled). `segment_fields`: the model's segments gathered for
/// move_discs_in_rounds, or null. `action`: a policy's inputs (lanes/action.hpp), or null.
template <int W>
[[gnu::always_inline]] inline typename Ops<W>::Int step_lanes(
    const ForagerModel& model, const ConditionLanes<W>& condition, LaneState<W>& s,
    typename Ops<W>::Int active, const typename Ops<W>::Real* segment_fields,
    const ActionLanes<W>* action = nullptr) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  using Bits = typename O::Bits;
  const Scenario& sc = model.scenario();
  const double dt = sc.dt;
  const ForagerModel::Wiring& w = model.wiring();
  const Real x0 = s.position.x, y0 = s.position.y, heading0 = s.heading;

  // 1. Sense, and eat while touching a patch (the nearest one, if several).
  // The sensor directions are the heading's direction (the last step's direction of motion)
  // rotated by ∓ the sensor angle: the angle-difference and angle-sum identities.
  const Real hc = s.heading_dir.x, hs = s.heading_dir.y;
  const SinCos a = model.sensor_angle();
  const double br = sc.body.radius;
  const Real left_dx = hc * a.cos + hs * a.sin, left_dy = hs * a.cos - hc * a.sin;
  const Real right_dx = hc * a.cos - hs * a.sin, right_dy = hs * a.cos + hc * a.sin;
  const Real left_x = s.position.x + br * left_dx, left_y = s.position.y + br * left_dy;
  const Real right_x = s.position.x + br * right_dx, right_y = s.position.y + br * right_dy;
  const std::vector<PatchDef>& defs = sc.arena.patches;
  const std::size_t patches = defs.size();
  // The field Σ p_i / max(d_i², r_i²) over the live patches, at each sensor.
  Real chem_l = O::splat(0.0), chem_r = O::splat(0.0);
  for (std::size_t p = 0; p < patches; ++p) {
    const Vec2 c = defs[p].center;
    const Real radius = patch_radius(s, p), size = patch_size(s, p);
    const Int eaten = O::mask(patch_eaten(s, p));
    const Real r2 = radius * radius;
    const Real dlx = left_x - c.x, dly = left_y - c.y;
    const Real dl2 = dlx * dlx + dly * dly;
    const Real drx = right_x - c.x, dry = right_y - c.y;
    const Real dr2 = drx * drx + dry * dry;
    chem_l = O::select(eaten, chem_l, chem_l + size / O::select(O::mask(dl2 < r2), r2, dl2));
    chem_r = O::select(eaten, chem_r, chem_r + size / O::select(O::mask(dr2 < r2), r2, dr2));
  }
  s.chem_left = O::select(active, chem_l, s.chem_left);
  s.chem_right = O::select(active, chem_r, s.chem_right);
  Int meal = O::splat_int(-1);
  Real meal_gap = O::splat(0.0);
  for (std::size_t p = 0; p < patches; ++p) {
    const Vec2 c = defs[p].center;
    const Real tx = s.position.x - c.x, ty = s.position.y - c.y;
    const Real reach = patch_radius(s, p) + br;
    const Real d2 = tx * tx + ty * ty;
    // A patch clearly out of reach (squared distance above 1.25 times the squared touching
    // distance: far beyond any rounding) needs no square root; a NaN distance is not skipped.
    const Int within = ~O::mask(patch_eaten(s, p)) & ~O::mask(d2 > 1.25 * (reach * reach));
    if (!O::any(within)) continue;
    const Real gap = O::sqrt(d2) - patch_radius(s, p) - br;
    const Int eats =
        within & O::mask(gap <= 0.0) & (O::mask(meal < 0) | O::mask(gap < meal_gap));
    meal = O::select(eats, O::splat_int(static_cast<std::int64_t>(p)), meal);
    meal_gap = O::select(eats, gap, meal_gap);
  }
  meal = O::select(active, meal, O::splat_int(-1));
  const Int feeding = O::mask(meal >= 0);
  s.taste = O::select(active, O::select(feeding, O::splat(1.0), O::splat(0.0)), s.taste);
  if (O::any(feeding)) {
    const double bite = sc.food.eat_rate * dt;
    for (std::size_t p = 0; p < patches; ++p) {
      const Int eating = O::mask(meal == static_cast<std::int64_t>(p));
      if (!O::any(eating)) continue;
      const Real size = patch_size(s, p) - bite;
      const Int consumed = eating & O::mask(size < sc.food.consumed_below);
      const Real grown = sc.food.radius_per_sqrt_size * O::sqrt(size);
      patch_eaten(s, p) = O::mask(patch_eaten(s, p)) | consumed;
      patch_size(s, p) =
          O::select(consumed, O::splat(0.0), O::select(eating, size, patch_size(s, p)));
      patch_radius(s, p) =
          O::select(consumed, O::splat(0.0), O::select(eating, grown, patch_radius(s, p)));
      s.patches_left += consumed;  // all ones is −1
    }
  }

  // 2. Network: the sensor currents (a Weber-Fechner law of the concentration), the taste, the
  // condition's random currents; net_i starts as bias_i + I_i, then the synapses, then Euler.
  const Ctrnn& network = model.network();
  const std::size_t n = network.size();
  Real* v = &network_v(s, 0);
  Real* rate = &network_rate(s, 0);
  Real* net = &network_net(s, 0);
  const double* bias = network.bias().data();
  for (std::size_t i = 0; i < n; ++i) net[i] = O::splat(bias[i] + 0.0);  // I_i = 0: undriven
  const double g = sc.body.chem_gain, c0 = sc.body.chem_reference;
  net[w.lcs] = bias[w.lcs] + g * O::log1p(s.chem_left / c0);
  net[w.rcs] = bias[w.rcs] + g * O::log1p(s.chem_right / c0);
  net[w.ts] = bias[w.ts] + s.taste;
  const Int injects = condition.inject & active;
  if (O::any(injects)) {
    const double amp = sc.conditions.injection_amplitude;
    Bits(&words)[4] = stream_words(s);
    net[w.lmi] = bias[w.lmi] + O::select(injects, O::uniform(words, injects, -amp, amp), O::splat(0.0));
    net[w.rmi] = bias[w.rmi] + O::select(injects, O::uniform(words, injects, -amp, amp), O::splat(0.0));
  }
  const Int noisy = condition.motor_noise & active;
  if (O::any(noisy)) {
    const double amp = sc.conditions.noise_amplitude;
    Bits(&words)[4] = stream_words(s);
    net[w.lm] = bias[w.lm] + O::select(noisy, O::uniform(words, noisy, -amp, amp), O::splat(0.0));
    net[w.rm] = bias[w.rm] + O::select(noisy, O::uniform(words, noisy, -amp, amp), O::splat(0.0));
  }
  strategy_currents<W>(model, condition, s, active, net);
  if (action != nullptr) {  // a policy's currents into LMI and RMI, in place of the random ones
    net[w.lmi] = O::select(action->currents, bias[w.lmi] + action->current_left, net[w.lmi]);
    net[w.rmi] = O::select(action->currents, bias[w.rmi] + action->current_right, net[w.rmi]);
  }
  ctrnn_synapses<W>(network, net, rate, s.gate);
  assert(dt == network.dt() && network.dt_over_tau().size() == n);
  const double* dt_tau = network.dt_over_tau().data();
  const Bits v_moved =
      ctrnn_euler<W>(network, v, rate, net, [dt_tau](std::size_t i) { return dt_tau[i]; }, active);

  // 3. The detectors on LSI, RSI and TS (reward = taste), and the gate for the next step, where
  // the rates are finite.
  const Real watched[3] = {rate[w.lsi], rate[w.rsi], rate[w.ts]};
  const Int finite_rates = O::finite(watched[0] + watched[1] + watched[2]);
  const Int observed = finite_rates & active;
  const DetectorParams& dp = sc.detectors;
  stasis_update<W>(dp.stasis, dt, s.stasis, watched, s.taste, observed,
                   std::integral_constant<std::size_t, 3>{});
  cycle_update<W>(dp.cycle, dt, s.cycle, watched, observed,
                  std::integral_constant<std::size_t, 3>{});
  // The recurrence detector, only where it feeds the gate (r in c's place).
  if (const Int recurring = condition.gate_recurrence & observed; O::any(recurring)) {
    Real chord[3];
    recurrence_update<W>(dp.recurrence, dt, s.recurrence, chord, watched, recurring,
                         std::integral_constant<std::size_t, 3>{});
  }
  {
    Real next = O::splat(0.0);
    next = O::select(condition.gate_fixed, O::splat(sc.conditions.random_weight), next);
    if (O::any(condition.gate_stasis & observed)) {
      Real c = O::select(condition.gate_cyclic, s.cycle.c, O::splat(0.0));
      c = O::select(condition.gate_recurrence, s.recurrence.r, c);
      next = O::select(condition.gate_stasis, gate_lanes<W>(dp.gate, s.stasis.sigma, c), next);
    }
    s.gate = O::select(observed, next, s.gate);
  }
  strategy_gate<W>(model, condition, s, active);

  // 4. Differential drive, then collision with walls and barriers.
  Real ml = rate[w.lm], mr = rate[w.rm];
  if (action != nullptr) {  // a policy's motor rates, in place of LM's and RM's
    ml = O::select(action->motors, action->motor_left, ml);
    mr = O::select(action->motors, action->motor_right, mr);
  }
  Real speed = sc.body.k_v * 0.5 * (ml + mr);
  Real turn = sc.body.k_theta * (ml - mr) * dt;
  strategy_drive<W>(model, condition, s, active, x0, y0, speed, turn);
  Real heading = s.heading + turn;
  constexpr double pi = std::numbers::pi;
  heading = O::select(O::mask(heading > pi), heading - 2 * pi, heading);
  heading = O::select(O::mask(heading <= -pi), heading + 2 * pi, heading);
  s.turn = O::select(active, turn, s.turn);
  s.heading = O::select(active, heading, s.heading);
  const auto dir = O::sin_cos(s.heading);
  s.heading_dir.x = O::select(active, dir.cos, s.heading_dir.x);
  s.heading_dir.y = O::select(active, dir.sin, s.heading_dir.y);
  const Real step_length = speed * dt;
  const Pt<W> from{x0, y0};
  const Pt<W> d{step_length * dir.cos, step_length * dir.sin};
  // The broad phase: a move whose box meets no segment's is from + d; the others collide.
  const std::span<const PreparedSolids::Item> items = model.prepared_solids().items();
  Int listed[kMaxListed];
  const bool use_list = items.size() <= kMaxListed;
  const Int near = list_segments<W>(items, from, d, br, use_list ? listed : nullptr) & active;
  s.position.x = O::select(active, x0 + d.x, s.position.x);
  s.position.y = O::select(active, y0 + d.y, s.position.y);
  if (O::any(near)) {
    Pt<W> to;
    if constexpr (W > 1) {
      if (use_list && segment_fields != nullptr)
        to = move_discs_in_rounds<W>(segment_fields, items.size(), listed, from, d, br, near);
      else
        to = move_discs_listed<W>(items, use_list ? listed : nullptr, from, d, br, near, nullptr);
    } else {
      (void)segment_fields;
      to = move_discs_listed<W>(items, use_list ? listed : nullptr, from, d, br, near, nullptr);
    }
    s.position.x = O::select(near, to.x, s.position.x);
    s.position.y = O::select(near, to.y, s.position.y);
  }
  s.step -= active;  // all ones is −1

  // 5. Numerical guard: a non-finite state is caught at the step it appears.
  Real sum = s.position.x + s.position.y + s.heading + s.gate;
  for (std::size_t i = 0; i < n; ++i) sum += v[i];
  const Int fault = active & (~finite_rates | ~O::finite(sum));
  s.fault_step = O::select(fault & O::mask(s.fault_step < 0), s.step, s.fault_step);

  return O::mask(O::bits(s.position.x) == O::bits(x0)) & O::mask(O::bits(s.position.y) == O::bits(y0)) &
         O::mask(O::bits(s.heading) == O::bits(heading0)) & O::mask(v_moved == 0);
}
