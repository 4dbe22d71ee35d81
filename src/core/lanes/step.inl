// The forager's step, written once for every lane width: ForagerModel::step is its width-1
// instance (step_scalar.cpp) and ForagerBatch<W>::step runs it on W trials at once
// (step_avx2.cpp, step_avx512.cpp, step_portable.cpp). The stages are the paper's, each a
// function below: sense (and eat), network (with the condition's currents), detect (the
// detectors and the gate), drive (the differential drive and the collision) and guard (the
// numerical guard). Each lane gets the bits one agent would get: the
// same IEEE operations in the same order, branches of one agent's step written as per-lane
// selects, rare paths (a special argument to sin, cos or log1p, a gate exponent other than 1 or 2)
// taken with the scalar code for the lanes that need them. Included after ops.inl, detectors.inl,
// ctrnn.inl and motion.inl, in the same namespace. The escape strategies' stage is
// strategies.inl, called at the three places a strategy acts.

#include "strategies.inl"

/// Runs f, one of the escape strategies' three calls: a stage of its own in a profiling build.
/// The lambdas passed are always_inline, so that the Release step inlines them as it did the
/// calls (without it GCC kept drive<1>'s as a call).
template <class F>
UNSTUCK_STAGE inline void strategy_stage(const F& f) {
  f();
}

/// What a step is given besides the state: the lanes' condition masks and a policy's inputs
/// (lanes/action.hpp), or null for the paper's step.
template <int W>
struct StepInputs {
  const ConditionLanes<W>& condition;
  const ActionLanes<W>* action = nullptr;
};

/// A food patch as the sensors see it: its centre (patches do not move), remaining size, radius
/// and a mask, all ones where eaten.
template <int W>
struct PatchView {
  Vec2 center;
  typename Ops<W>::Real size, radius;
  typename Ops<W>::Int eaten;
};

/// The field Σ p_i / max(d_i², r_i²) over the live patches (patch(p): PatchView of patch p) at
/// N points (x[k], y[k]), into c[k]: each point's sum in patch order.
template <int W, std::size_t N, class Patch>
UNSTUCK_STAGE inline void field_at(std::size_t patches, const Patch& patch,
                                   const typename Ops<W>::Real (&x)[N],
                                   const typename Ops<W>::Real (&y)[N],
                                   typename Ops<W>::Real (&c)[N]) {
  using O = Ops<W>;
  using Real = typename O::Real;
  for (std::size_t k = 0; k < N; ++k) c[k] = O::splat(0.0);
  for (std::size_t p = 0; p < patches; ++p) {
    const PatchView<W> q = patch(p);
    const Real r2 = q.radius * q.radius;
    for (std::size_t k = 0; k < N; ++k) {
      const Real dx = x[k] - q.center.x, dy = y[k] - q.center.y;
      const Real d2 = dx * dx + dy * dy;
      c[k] = O::select(q.eaten, c[k], c[k] + q.size / O::select(O::mask(d2 < r2), r2, d2));
    }
  }
}

/// Where the chemosensors are: the body's edge at the heading's direction (hc, hs) rotated by ∓
/// the sensor angle (the angle-difference and angle-sum identities). x[0], y[0] the left, x[1],
/// y[1] the right sensor.
template <int W>
[[gnu::always_inline]] inline void sensor_points(const ForagerModel& model,
                                                 typename Ops<W>::Real px,
                                                 typename Ops<W>::Real py,
                                                 typename Ops<W>::Real hc,
                                                 typename Ops<W>::Real hs,
                                                 typename Ops<W>::Real (&x)[2],
                                                 typename Ops<W>::Real (&y)[2]) {
  using Real = typename Ops<W>::Real;
  const SinCos a = model.sensor_angle();
  const double br = model.scenario().body.radius;
  const Real left_dx = hc * a.cos + hs * a.sin, left_dy = hs * a.cos - hc * a.sin;
  const Real right_dx = hc * a.cos - hs * a.sin, right_dy = hs * a.cos + hc * a.sin;
  x[0] = px + br * left_dx;
  y[0] = py + br * left_dy;
  x[1] = px + br * right_dx;
  y[1] = py + br * right_dy;
}

/// What the sensors read with the body at (px, py) heading (hc, hs): the field at the left and
/// the right chemosensor, and the patch the body touches (the nearest one, if several; −1 for
/// none), which the taste sensor reads and the body eats from.
template <int W>
struct Senses {
  typename Ops<W>::Real chem_left, chem_right;
  typename Ops<W>::Int meal;
};

/// Stage 1, sensing: what the sensors read now (patch(p): PatchView of patch p). The step's,
/// the Gymnasium environments' observation (read_sensors) and ForagerModel::left_sensor ...
/// are this.
template <int W, class Patch>
[[gnu::always_inline]] inline Senses<W> sense(const ForagerModel& model,
                                              typename Ops<W>::Real px,
                                              typename Ops<W>::Real py,
                                              typename Ops<W>::Real hc,
                                              typename Ops<W>::Real hs, const Patch& patch) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const Scenario& sc = model.scenario();
  const std::vector<PatchDef>& defs = sc.arena.patches;
  const std::size_t patches = defs.size();
  const double br = sc.body.radius;
  Real x[2], y[2], c[2];
  sensor_points<W>(model, px, py, hc, hs, x, y);
  field_at<W, 2>(patches, patch, x, y, c);
  Int meal = O::splat_int(-1);
  Real meal_gap = O::splat(0.0);
  for (std::size_t p = 0; p < patches; ++p) {
    if (defs[p].decoy) continue;  // a decoy's scent without food: never tasted nor eaten
    const PatchView<W> q = patch(p);
    const Real tx = px - q.center.x, ty = py - q.center.y;
    const Real reach = q.radius + br;
    const Real d2 = tx * tx + ty * ty;
    // A patch clearly out of reach (squared distance above 1.25 times the squared touching
    // distance: far beyond any rounding) needs no square root; a NaN distance is not skipped.
    const Int within = ~q.eaten & ~O::mask(d2 > 1.25 * (reach * reach));
    if (!O::any(within)) continue;
    const Real gap = O::sqrt(d2) - q.radius - br;
    const Int eats =
        within & O::mask(gap <= 0.0) & (O::mask(meal < 0) | O::mask(gap < meal_gap));
    meal = O::select(eats, O::splat_int(static_cast<std::int64_t>(p)), meal);
    meal_gap = O::select(eats, gap, meal_gap);
  }
  return {c[0], c[1], meal};
}

/// The patches of a state as PatchView.
template <int W, class State>
[[gnu::always_inline]] inline auto state_patches(const ForagerModel& model, State& s) {
  return [&model, &s](std::size_t p) {
    return PatchView<W>{model.scenario().arena.patches[p].center, patch_size(s, p),
                        patch_radius(s, p), Ops<W>::mask(patch_eaten(s, p))};
  };
}

/// Food that grows back (food.regrow_rate > 0): each patch but a decoy that no lane of `active`
/// eats from (meal: the patch each lane eats from, or −1) grows by regrow_rate · dt, up to its
/// initial size, its radius following; a consumed patch regrows from nothing and is back once
/// its size reaches food.consumed_below.
template <int W>
UNSTUCK_STAGE inline void regrow(const ForagerModel& model, LaneState<W>& s,
                                 typename Ops<W>::Int meal, typename Ops<W>::Int active) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const Scenario& sc = model.scenario();
  const double growth = sc.food.regrow_rate * sc.dt;
  for (std::size_t p = 0; p < sc.arena.patches.size(); ++p) {
    const PatchDef& def = sc.arena.patches[p];
    if (def.decoy) continue;
    const double full = def.size;
    const Int grows = active & ~O::mask(meal == static_cast<std::int64_t>(p)) &
                      O::mask(patch_size(s, p) < full);
    if (!O::any(grows)) continue;
    Real size = patch_size(s, p) + growth;
    size = O::select(O::mask(size > full), O::splat(full), size);
    const Int gone = O::mask(patch_eaten(s, p));
    const Int back = gone & O::mask(size >= sc.food.consumed_below);
    const Real radius =
        O::select(gone & ~back, O::splat(0.0), sc.food.radius_per_sqrt_size * O::sqrt(size));
    patch_size(s, p) = O::select(grows, size, patch_size(s, p));
    patch_radius(s, p) = O::select(grows, radius, patch_radius(s, p));
    patch_eaten(s, p) = gone & ~(grows & back);
  }
}

/// Stage 1 of a step: sense (the readings into the state's outputs where `active`), and eat
/// from the patch touched, then food regrows.
template <int W>
UNSTUCK_STAGE inline void sense_and_eat(const ForagerModel& model, LaneState<W>& s,
                                        typename Ops<W>::Int active) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const Scenario& sc = model.scenario();
  const Senses<W> in = sense<W>(model, s.position.x, s.position.y, s.heading_dir.x,
                                s.heading_dir.y, state_patches<W>(model, s));
  s.chem_left = O::select(active, in.chem_left, s.chem_left);
  s.chem_right = O::select(active, in.chem_right, s.chem_right);
  const Int meal = O::select(active, in.meal, O::splat_int(-1));
  const Int feeding = O::mask(meal >= 0);
  s.taste = O::select(active, O::select(feeding, O::splat(1.0), O::splat(0.0)), s.taste);
  if (O::any(feeding)) {
    const double bite = sc.food.eat_rate * sc.dt;
    for (std::size_t p = 0; p < sc.arena.patches.size(); ++p) {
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
      // A patch counts once, the first time it is consumed (regrown, it may be again).
      const Int first = consumed & ~O::mask(patch_found(s, p));
      patch_found(s, p) = O::mask(patch_found(s, p)) | consumed;
      s.patches_left += first;  // all ones is −1
    }
  }
  if (sc.food.regrow_rate > 0.0) regrow<W>(model, s, meal, active);
}

/// Stage 2, the network: the sensor currents (a Weber-Fechner law of the concentration), the
/// taste, the condition's random currents (or a policy's); net_i starts as bias_i + I_i, then
/// the synapses, then Euler. Returns the lanes whose potentials kept their bits.
template <int W>
UNSTUCK_STAGE inline typename Ops<W>::Bits network(const ForagerModel& model,
                                                   const StepInputs<W>& in,
                                                   LaneState<W>& s,
                                                   typename Ops<W>::Int active) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  using Bits = typename O::Bits;
  const Scenario& sc = model.scenario();
  const ForagerModel::Wiring& w = model.wiring();
  const ConditionLanes<W>& condition = in.condition;
  const Ctrnn& net_def = model.network();
  const std::size_t n = net_def.size();
  Real* v = &network_v(s, 0);
  Real* rate = &network_rate(s, 0);
  Real* net = &network_net(s, 0);
  const double* bias = net_def.bias().data();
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
  strategy_stage([&]() __attribute__((always_inline)) {
    strategy_currents<W>(model, condition, s, active, net);
  });
  if (const ActionLanes<W>* action = in.action) {  // a policy's currents into LMI and RMI, in
                                                   // place of the random ones
    net[w.lmi] = O::select(action->currents, bias[w.lmi] + action->current_left, net[w.lmi]);
    net[w.rmi] = O::select(action->currents, bias[w.rmi] + action->current_right, net[w.rmi]);
  }
  ctrnn_synapses<W>(net_def, net, rate, s.gate);
  assert(sc.dt == net_def.dt() && net_def.dt_over_tau().size() == n);
  const double* dt_tau = net_def.dt_over_tau().data();
  return ctrnn_euler<W>(net_def, v, rate, net, [dt_tau](std::size_t i) { return dt_tau[i]; },
                        active);
}

/// Stage 3, the detectors on LSI, RSI and TS (reward = taste), and the gate for the next step,
/// where the rates are finite. Returns the lanes whose watched rates are finite.
template <int W>
UNSTUCK_STAGE inline typename Ops<W>::Int detect(const ForagerModel& model,
                                                 const StepInputs<W>& in,
                                                 LaneState<W>& s,
                                                 typename Ops<W>::Int active) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const Scenario& sc = model.scenario();
  const double dt = sc.dt;
  const ForagerModel::Wiring& w = model.wiring();
  const ConditionLanes<W>& condition = in.condition;
  const Real* rate = &network_rate(s, 0);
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
  Real next = O::splat(0.0);
  next = O::select(condition.gate_fixed, O::splat(sc.conditions.random_weight), next);
  if (O::any(condition.gate_stasis & observed)) {
    Real c = O::select(condition.gate_cyclic, s.cycle.c, O::splat(0.0));
    c = O::select(condition.gate_recurrence, s.recurrence.r, c);
    next = O::select(condition.gate_stasis, gate_lanes<W>(dp.gate, s.stasis.sigma, c), next);
  }
  s.gate = O::select(observed, next, s.gate);
  strategy_stage([&]() __attribute__((always_inline)) {
    strategy_gate<W>(model, condition, s, active);
  });
  return finite_rates;
}

/// Stage 4, differential drive (the motors' rates, or a policy's), then collision with walls
/// and barriers, from the pose (x0, y0) the step began at. `segment_fields`: the model's
/// segments gathered for move_discs_in_rounds, or null.
template <int W>
UNSTUCK_STAGE inline void drive(const ForagerModel& model, const StepInputs<W>& in,
                                LaneState<W>& s, typename Ops<W>::Int active,
                                typename Ops<W>::Real x0, typename Ops<W>::Real y0,
                                const typename Ops<W>::Real* segment_fields) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const Scenario& sc = model.scenario();
  const double dt = sc.dt;
  const double br = sc.body.radius;
  const ForagerModel::Wiring& w = model.wiring();
  const Real* rate = &network_rate(s, 0);
  Real ml = rate[w.lm], mr = rate[w.rm];
  if (const ActionLanes<W>* action = in.action) {  // a policy's motor rates, in place of LM's
                                                   // and RM's
    ml = O::select(action->motors, action->motor_left, ml);
    mr = O::select(action->motors, action->motor_right, mr);
  }
  Real speed = sc.body.k_v * 0.5 * (ml + mr);
  Real turn = sc.body.k_theta * (ml - mr) * dt;
  strategy_stage([&]() __attribute__((always_inline)) {
    strategy_drive<W>(model, in.condition, s, active, x0, y0, speed, turn);
  });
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
  const PreparedSolids& solids = prepared_solids(model);
  Listed<W> listed;
  const Int near = list_segments<W>(solids, from, d, br, active, listed);
  s.position.x = O::select(active, x0 + d.x, s.position.x);
  s.position.y = O::select(active, y0 + d.y, s.position.y);
  if (O::any(near)) {
    Pt<W> to;
    if constexpr (W > 1) {
      if (!listed.all && segment_fields != nullptr)
        to = move_discs_in_rounds<W>(segment_fields, listed, from, d, br, near);
      else if (listed.all || !move_discs_gathered<W>(solids.items(), listed, from, d, br, near, to))
        to = move_discs_listed<W>(solids.items(), listed, from, d, br, near, nullptr);
    } else {
      (void)segment_fields;
      to = move_discs_listed<W>(solids.items(), listed, from, d, br, near, nullptr);
    }
    s.position.x = O::select(near, to.x, s.position.x);
    s.position.y = O::select(near, to.y, s.position.y);
  }
  s.step -= active;  // all ones is −1
}

/// Stage 5, the numerical guard: a non-finite state is caught at the step it appears.
template <int W>
UNSTUCK_STAGE inline void guard(const ForagerModel& model, LaneState<W>& s,
                                typename Ops<W>::Int active,
                                typename Ops<W>::Int finite_rates) {
  using O = Ops<W>;
  using Real = typename O::Real;
  using Int = typename O::Int;
  const std::size_t n = model.network().size();
  const Real* v = &network_v(s, 0);
  Real sum = s.position.x + s.position.y + s.heading + s.gate;
  for (std::size_t i = 0; i < n; ++i) sum += v[i];
  const Int fault = active & (~finite_rates | ~O::finite(sum));
  s.fault_step = O::select(fault & O::mask(s.fault_step < 0), s.step, s.fault_step);
}

/// One step of the lanes of `active`: sense and eat, network, detect, drive, guard. Returns the
/// lanes whose step left their position, heading and every neuron's potential with the same
/// bits (an agent pinned against a barrier whose network has settled). `segment_fields`: the
/// model's segments gathered for move_discs_in_rounds, or null.
template <int W>
[[gnu::always_inline]] inline typename Ops<W>::Int step_lanes(
    const ForagerModel& model, const StepInputs<W>& in, LaneState<W>& s,
    typename Ops<W>::Int active, const typename Ops<W>::Real* segment_fields) {
  using O = Ops<W>;
  using Real = typename O::Real;
  const Real x0 = s.position.x, y0 = s.position.y, heading0 = s.heading;
  sense_and_eat<W>(model, s, active);
  const typename O::Bits v_moved = network<W>(model, in, s, active);
  const typename O::Int finite_rates = detect<W>(model, in, s, active);
  drive<W>(model, in, s, active, x0, y0, segment_fields);
  guard<W>(model, s, active, finite_rates);
  return O::mask(O::bits(s.position.x) == O::bits(x0)) & O::mask(O::bits(s.position.y) == O::bits(y0)) &
         O::mask(O::bits(s.heading) == O::bits(heading0)) & O::mask(v_moved == 0);
}
