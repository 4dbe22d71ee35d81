// ForagerBatch<kLanes>::step(), included by forager_batch_avx2.cpp (UNSTUCK_BATCH_LANES 4) and
// forager_batch_avx512.cpp (8) after their includes, the macro and their target pragma, so that
// every function here is compiled for that width's instruction set.
// The lane vectors are passed by value only between the functions of this file, so the ABI notes
// compilers give for wide vectors concern no interface. The header templates this file
// instantiates on lane vectors (portable_math.hpp's kernels, random.hpp's xoshiro256ss_next) are
// always inlined for that reason: compiled outside the target region, a call to them would take
// the vectors by another convention (it did, in a Debug build, before they were).
//
// Every expression below is the scalar step's (forager.cpp, ctrnn.cpp, detectors.hpp,
// portable_math.hpp, random.hpp) written on lane vectors, with its operands in the same order:
// lane by lane the same IEEE operations, hence the same bits. std::min(a, b) is b < a ? b : a and
// std::max(a, b) is a < b ? b : a (libstdc++), and the selects below keep those forms.

namespace unstuck {

namespace {

constexpr int kLanes = UNSTUCK_BATCH_LANES;
using Real = ForagerBatch<kLanes>::Real;
using Int = ForagerBatch<kLanes>::Int;
using Bits = ForagerBatch<kLanes>::Bits;

// Every lane x (a broadcast; spelt out, since GCC builds the loop form lane by lane).
#if UNSTUCK_BATCH_LANES == 8
Real splat(double x) {
  return Real{x, x, x, x, x, x, x, x};
}
Int splat_int(std::int64_t x) {
  return Int{x, x, x, x, x, x, x, x};
}
#else
Real splat(double x) {
  return Real{x, x, x, x};
}
Int splat_int(std::int64_t x) {
  return Int{x, x, x, x};
}
#endif
Real vabs(Real x) {
  return (Real)((Bits)x & 0x7fffffffffffffffull);
}
Real select(Int mask, Real a, Real b) {
  return mask ? a : b;
}
Int select(Int mask, Int a, Int b) {
  return mask ? a : b;
}
bool any(Int mask) {
#if defined(UNSTUCK_BATCH_SIMD) && UNSTUCK_BATCH_LANES == 8
  return _mm512_test_epi64_mask((__m512i)mask, (__m512i)mask) != 0;
#elif defined(UNSTUCK_BATCH_SIMD) && UNSTUCK_BATCH_LANES == 4
  return _mm256_testz_si256((__m256i)mask, (__m256i)mask) == 0;
#else
  std::int64_t a = 0;
  for (int i = 0; i < kLanes; ++i) a |= mask[i];
  return a != 0;
#endif
}
// The correctly rounded square root (sqrtpd: lane by lane the sqrtsd of std::sqrt).
Real sqrt(Real x) {
#if defined(UNSTUCK_BATCH_SIMD) && UNSTUCK_BATCH_LANES == 8
  return (Real)_mm512_maskz_sqrt_pd(0xff, (__m512d)x);  // maskz: GCC 12 warns on the plain one
#elif defined(UNSTUCK_BATCH_SIMD) && UNSTUCK_BATCH_LANES == 4
  return (Real)_mm256_sqrt_pd((__m256d)x);
#else
  for (int i = 0; i < kLanes; ++i) x[i] = std::sqrt(x[i]);
  return x;
#endif
}
// Lane i of the result is lane index[i] of v (indices taken modulo kLanes): one vpermpd.
Real permute(Real v, Int index) {
#if defined(UNSTUCK_BATCH_SIMD)
  return __builtin_shuffle(v, index);
#else
  Real r{};  // Clang has no __builtin_shuffle with a variable mask
  for (int i = 0; i < kLanes; ++i) r[i] = v[index[i] & (kLanes - 1)];
  return r;
#endif
}
// All ones where x is finite: x − x is 0 for a finite x and NaN for ±inf and NaN.
Int finite(Real x) {
  return (x - x) == 0.0;
}
// fire(): maxsd(0, x) then minsd(1, y), lane by lane (see ctrnn.hpp).
Real fire(Real v, Real threshold) {
  const Real x = v - threshold;
  const Real zero = splat(0.0), one = splat(1.0);
#if defined(UNSTUCK_BATCH_SIMD) && UNSTUCK_BATCH_LANES == 8
  // maxpd(a, b) is a > b ? a : b and minpd(a, b) a < b ? a : b, NaN and signed zeros included;
  // GCC writes the selects below as a compare and a masked move, one instruction more each.
  const Real y = (Real)_mm512_maskz_max_pd(0xff, (__m512d)zero, (__m512d)x);
  return (Real)_mm512_maskz_min_pd(0xff, (__m512d)one, (__m512d)y);
#else
  const Real y = zero > x ? zero : x;
  return one < y ? one : y;
#endif
}

struct LaneSinCos {
  Real sin, cos;
};

// portable_sin_cos for the lanes with 2^-27 <= |x| <= kPortableTrigLimit; the caller patches
// the others with the scalar function.
LaneSinCos lanes_sin_cos(Real x) {
  namespace d = portable_math_detail;
  const Real t = x * d::kTwoOverPi + d::kRoundMagic;
  const Real k = t - d::kRoundMagic;
  const Real r = ((x - k * d::kPio2Hi) - k * d::kPio2Mid) - k * d::kPio2Lo;
  const Real z = r * r;
  const Real s = d::sin_kernel(r, z);
  const Real c = d::cos_kernel(z);
  // t = 1.5 · 2^52 + k has ulp 1, so its significand's low bits are k's two's complement: the
  // quadrant k mod 4 the scalar function takes from the integer k.
  const Bits q = (Bits)t;
  const Bits odd = 0 - (q & 1);
  const Bits sin_neg = (q & 2) << 62;
  const Bits cos_neg = ((q + 1) & 2) << 62;
  const Bits sb = (Bits)s, cb = (Bits)c;
  const Bits sin_bits = ((cb & odd) | (sb & ~odd)) ^ (sin_neg & 0x8000000000000000ull);
  const Bits cos_bits = ((sb & odd) | (cb & ~odd)) ^ (cos_neg & 0x8000000000000000ull);
  return {(Real)sin_bits, (Real)cos_bits};
}

// portable_sin_cos on every lane.
LaneSinCos sin_cos(Real x) {
  LaneSinCos out = lanes_sin_cos(x);
  const Real ax = vabs(x);
  const Int special = ~(ax <= kPortableTrigLimit) | (ax < 0x1p-27);
  if (any(special)) {
    for (int i = 0; i < kLanes; ++i) {
      if (special[i] == 0) continue;
      const SinCos sc = portable_sin_cos(x[i]);
      out.sin[i] = sc.sin;
      out.cos[i] = sc.cos;
    }
  }
  return out;
}

// portable_log1p on every lane.
Real log1p(Real x) {
  namespace d = portable_math_detail;
  const Real u = 1.0 + x;
  const Int small = u < 2.0;
  const Real c = select(small, x - (u - 1.0), 1.0 - (u - x)) / u;
  const Bits bits = (Bits)u;
  const Real m1 = (Real)((bits & 0x000fffffffffffffull) | 0x3ff0000000000000ull);
  const Int high = m1 >= 0x1.6a09e667f3bcdp+0;
  const Real m = select(high, 0.5 * m1, m1);
  const Int e = (Int)((bits >> 52) & 0x7ff) - 1023 + (high & 1);
  const Real fm = m - 1.0;
  const Real s = fm / (2.0 + fm);
  const Real z = s * s;
  const Real rz = d::atanh_series(z);
  const Real hfsq = 0.5 * fm * fm;
  const Real ed = __builtin_convertvector(e, Real);
  Real y = ed * d::kLn2Hi - ((hfsq - (s * (hfsq + rz) + (ed * d::kLn2Lo + c))) - fm);
  y = select(u == 1.0, x, y);
  const Int special = ~((x > -1.0) & (x < HUGE_VAL));
  if (any(special)) {
    for (int i = 0; i < kLanes; ++i)
      if (special[i] != 0) y[i] = portable_log1p(x[i]);
  }
  return y;
}

// xoshiro256** (random.hpp), advanced only in the lanes of `draw`.
Real uniform(Bits (&s)[4], Int draw, double lo, double hi) {
  Bits n[4] = {s[0], s[1], s[2], s[3]};
  const Bits result = xoshiro256ss_next(n);
  const Bits keep = (Bits)draw;
  for (int j = 0; j < 4; ++j) s[j] = (n[j] & keep) | (s[j] & ~keep);
  // (result >> 11) < 2^53 converts exactly, as static_cast<double> does.
  const Real u01 = __builtin_convertvector((Int)(result >> 11), Real) * 0x1.0p-53;
  return lo + (hi - lo) * u01;
}

// gate_weight (detectors.hpp) lane by lane.
Real gate_weight(const GateParams& p, Real sigma, Real c) {
  Real base = c;
  base = select(sigma >= p.tau_sigma, base + (sigma - p.tau_sigma) / (1.0 - p.tau_sigma), base);
  base = select(base < 1.0, base, splat(1.0));
  Real w;
  if (p.lambda == 1.0) {
    w = p.w_max * base;
  } else if (p.lambda == 2.0) {
    w = p.w_max * (base * base);
  } else {
    for (int i = 0; i < kLanes; ++i) w[i] = p.w_max * std::pow(base[i], p.lambda);
  }
  return select(base <= 0.0, splat(0.0), w);
}

// --- Collision: PreparedSolids::move_disc (geometry.cpp) lane by lane -------------------------

using Item = PreparedSolids::Item;

struct LaneVec {
  Real x, y;
};
LaneVec operator+(LaneVec a, LaneVec b) {
  return {a.x + b.x, a.y + b.y};
}
LaneVec operator-(LaneVec a, LaneVec b) {
  return {a.x - b.x, a.y - b.y};
}
LaneVec operator*(Real k, LaneVec a) {
  return {k * a.x, k * a.y};
}
LaneVec operator*(double k, LaneVec a) {
  return {k * a.x, k * a.y};
}
LaneVec minus(LaneVec a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}
Real dot(LaneVec a, LaneVec b) {
  return a.x * b.x + a.y * b.y;
}
Real dot(LaneVec a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
LaneVec select(Int m, LaneVec a, LaneVec b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y)};
}

// A segment for every lane: the same prepared Item in all of them, or each lane's own
// (LaneSegment, the Item's fields gathered lane by lane, with the Item's member names). The
// functions below take either; the scalar function's branches on the segment's shape become
// masks where each lane has its own segment.
struct LaneSegment {
  struct {
    LaneVec a, b;
  } s;
  LaneVec e;
  Real len2, len;
  LaneVec u, n;
};
LaneVec minus(LaneVec a, LaneVec b) {
  return a - b;
}
Int mask_of(bool b) {
  return splat_int(b ? -1 : 0);
}
Int mask_of(Int m) {
  return m;
}
double magnitude(double x) {
  return std::abs(x);
}
Real magnitude(Real x) {
  return vabs(x);
}
LaneVec lanes_of(Vec2 v) {
  return {splat(v.x), splat(v.y)};
}
LaneVec lanes_of(LaneVec v) {
  return v;
}

// clearly_beyond(): false for a degenerate segment.
template <class Segment>
[[gnu::always_inline]] inline Int clearly_beyond(const Segment& s, LaneVec p, double r) {
  const Int proper = mask_of(s.len > 0.0);
  if (!any(proper)) return splat_int(0);
  const Real h0 = dot(minus(p, s.s.a), s.n);
  const Real margin =
      1e-12 * (1.0 + r + vabs(p.x) + vabs(p.y) + magnitude(s.s.a.x) + magnitude(s.s.a.y));
  return proper & (vabs(h0) > r + margin);
}

// closest_point() on a prepared segment: std::clamp(x, 0, 1) is min(max(x, 0), 1).
template <class Segment>
LaneVec closest_point(const Segment& s, LaneVec p) {
  const Int point = mask_of(s.len2 == 0.0);
  if (!any(~point)) return lanes_of(s.s.a);
  const Real x = dot(minus(p, s.s.a), s.e) / s.len2;
  const Real lo = select(x < 0.0, splat(0.0), x);
  const Real t = select(1.0 < lo, splat(1.0), lo);
  const LaneVec c = {s.s.a.x + t * s.e.x, s.s.a.y + t * s.e.y};
  return any(point) ? select(point, lanes_of(s.s.a), c) : c;
}

Real norm(LaneVec a) {
  return sqrt(dot(a, a));
}

struct LaneContact {
  Real t;  // +inf: none
  LaneVec normal;
};

// sweep_against() for the lanes of `on`: the same tests in the same order, each early return
// of the scalar function a mask that keeps the later tests from updating `best`. Inlined into
// its callers, as move_discs is: called, they pass the lane vectors through memory (the 4-lane
// step was 20 % slower when GCC stopped inlining them on its own).
template <class Segment>
[[gnu::always_inline]] inline void sweep_against(const Segment& s, LaneVec p, LaneVec d, double r,
                                                 Int on, LaneContact& best) {
  // Each costly part (a division, a square root) is computed only if some lane needs it.
  const Int far = clearly_beyond(s, p, r);
  Int touching = splat_int(0);
  if (any(on & ~far)) {
    const LaneVec away = p - select(far, LaneVec{splat(0.0), splat(0.0)}, closest_point(s, p));
    const Real dist = select(far, splat(r), norm(away));
    touching = on & ~far & (dist <= r);
    // Touching: a hit at t = 0 if moving inwards, and the function returns either way.
    const Int nonzero = touching & ~(dist == 0.0);
    if (any(nonzero)) {
      const LaneVec n = (1.0 / dist) * away;
      const Int inward = nonzero & (dot(d, n) < 0.0) & (0.0 < best.t);
      best.t = select(inward, splat(0.0), best.t);
      best.normal = select(inward, n, best.normal);
    }
  }
  Int live = on & ~touching;
  const Int proper = mask_of(s.len > 0.0);
  if (any(proper)) {
    const Real h0 = dot(minus(p, s.s.a), s.n);
    const Real hd = dot(d, s.n);
    const Real side = select(h0 >= 0.0, splat(1.0), splat(-1.0));
    const Int facing = live & proper & (vabs(h0) >= r) & (hd * side < 0.0);
    if (any(facing)) {
      const Real t = (vabs(h0) - r) / vabs(hd);
      const Int earlier = facing & (t <= 1.0) & (t < best.t);
      const Real along = dot(minus(p + t * d, s.s.a), s.u);
      const Int hit = earlier & (along >= 0.0) & (along <= s.len);
      best.t = select(hit, t, best.t);
      best.normal = select(hit, LaneVec{side * s.n.x, side * s.n.y}, best.normal);
    }
  }
  const Real a = dot(d, d);
  live &= ~(a == 0.0);
  for (const auto& c : {s.s.a, s.s.b}) {
    const LaneVec m = minus(p, c);
    const Real b = dot(m, d);
    const Real disc = b * b - a * (dot(m, m) - r * r);
    const Int reaches = live & ~(b >= 0.0) & ~(disc < 0.0);
    if (!any(reaches)) continue;
    const Real t = (-b - sqrt(disc)) / a;
    const Int hit = reaches & (t >= 0.0) & (t <= 1.0) & (t < best.t);
    if (!any(hit)) continue;
    const LaneVec at = m + t * d;
    best.t = select(hit, t, best.t);
    best.normal = select(hit, (1.0 / norm(at)) * at, best.normal);
  }
}

// move_impl's list size: past it, every segment is visited.
constexpr std::size_t kMaxListed = 64;

// move_impl() for the lanes of `on`; the other lanes' results are unspecified. visit(f) calls
// f(segment, lanes) for the segments to test, each lane meeting its own listed segments in
// their order (move_impl's list), as the scalar function does.
template <class Visit>
[[gnu::always_inline]] inline LaneVec move_discs(const Visit& visit, LaneVec from,
                                                 LaneVec displacement, double r, Int on) {
  const double skin = 1e-9 * (1.0 + r);
  LaneVec p = from;
  LaneVec rest = displacement;
  Int running = on;
  for (int iteration = 0; iteration < 4 && any(running); ++iteration) {
    LaneContact hit{splat(HUGE_VAL), {splat(0.0), splat(0.0)}};
    visit([&](const auto& segment, Int lanes) __attribute__((always_inline)) {
      const Int sweeping = lanes & running;
      if (any(sweeping)) sweep_against(segment, p, rest, r, sweeping, hit);
    });
    const Int missed = running & ~(hit.t <= 1.0);
    p = select(missed, p + rest, p);
    rest = select(missed, LaneVec{splat(0.0), splat(0.0)}, rest);
    running &= ~missed;
    const LaneVec moved = (p + hit.t * rest) + skin * hit.normal;
    const LaneVec left = (1.0 - hit.t) * rest;
    const Real inward = dot(left, hit.normal);
    const LaneVec slid = select(inward < 0.0, left - inward * hit.normal, left);
    p = select(running, moved, p);
    rest = select(running, slid, rest);
    running &= ~(dot(rest, rest) == 0.0);
  }
  // Last line of defence: a move that would end overlapping a segment is not taken.
  Int refused = splat_int(0);
  visit([&](const auto& segment, Int lanes) __attribute__((always_inline)) {
    const Int check = lanes & ~clearly_beyond(segment, p, r);
    if (!any(check)) return;
    const Real to_end = norm(p - closest_point(segment, p));
    const Real to_start = norm(from - closest_point(segment, from));
    refused |= check & (to_end < r) & (to_end < to_start);
  });
  return select(refused, from, p);
}

// move_discs() over the segments of `items` that some lane of `on` lists (listed[i]: the lanes
// whose move's box meets segment i's), in index order, each for the lanes that list it; every
// segment for every lane if listed is null (past kMaxListed segments).
LaneVec move_discs_listed(std::span<const Item> items, const Int* listed, LaneVec from,
                          LaneVec displacement, double r, Int on) {
  std::uint32_t visited[kMaxListed];
  std::size_t n_visited = 0;
  if (listed != nullptr) {
    for (std::size_t i = 0; i < items.size(); ++i)
      if (any(listed[i] & on)) visited[n_visited++] = static_cast<std::uint32_t>(i);
  }
  const auto visit = [&](const auto& f) __attribute__((always_inline)) {
    if (listed == nullptr) {
      for (const Item& item : items) f(item, on);
    } else {
      for (std::size_t k = 0; k < n_visited; ++k) f(items[visited[k]], listed[visited[k]] & on);
    }
  };
  return move_discs(visit, from, displacement, r, on);
}

// move_discs() with each lane's listed segments taken in rounds, round k giving every lane its
// k-th listed segment (in index order), gathered from `fields` (kSegmentFields vectors, field f
// of segment i in lane i of fields[f]; there are at most kLanes segments). A batch step then
// sweeps as often as the lane with the most segments in reach needs, rather than once for every
// segment some lane has in reach: eight lanes along different walls need one round, not four.
LaneVec move_discs_in_rounds(const Real* fields, std::size_t n, const Int* listed, LaneVec from,
                             LaneVec displacement, double r, Int on) {
  // Bit i of a lane's word: the lane lists segment i. Each round takes every lane's lowest
  // bit left; its index is the exponent of that power of two, converted exactly to a double.
  Int bits = splat_int(0);
  for (std::size_t i = 0; i < n; ++i) bits |= listed[i] & splat_int(std::int64_t{1} << i);
  bits &= on;
  LaneSegment segment[kLanes];
  Int has[kLanes];
  int rounds = 0;
  for (; rounds < kLanes; ++rounds) {
    const Int left = bits != 0;
    if (!any(left)) break;
    const Int lowest = bits & -bits;
    const Int index = (Int)((Bits)__builtin_convertvector(lowest, Real) >> 52) - 1023;
    const auto pick = [&](int f) { return permute(fields[f], index); };
    segment[rounds] = {{{pick(0), pick(1)}, {pick(2), pick(3)}}, {pick(4), pick(5)}, pick(6),
                       pick(7), {pick(8), pick(9)}, {pick(10), pick(11)}};
    has[rounds] = left;
    bits &= bits - 1;
  }
  const auto visit = [&](const auto& f) __attribute__((always_inline)) {
    for (int k = 0; k < rounds; ++k) f(segment[k], has[k]);
  };
  return move_discs(visit, from, displacement, r, on);
}

}  // namespace

template <>
void ForagerBatch<kLanes>::step() {
  const ForagerModel& model = *model_;
  const Scenario& sc = model.scenario();
  const double dt = sc.dt;
  const ForagerModel::Wiring& w = model.wiring();
  const Int active = active_;
  const Real x0 = x_, y0 = y_, heading0 = heading_;

  // 1. Sense, and eat while touching a patch (the nearest one, if several).
  // (cos, sin) of the heading: the last step's direction of motion (direction() of this very
  // heading), as the scalar step's memo has it.
  const LaneSinCos h{dir_sin_, dir_cos_};
  const SinCos a = model.sensor_angle_;
  const double br = sc.body.radius;
  // rotate_back, rotate_on (forager.cpp): (cos, sin) of heading ∓ sensor angle.
  const Real left_dx = h.cos * a.cos + h.sin * a.sin, left_dy = h.sin * a.cos - h.cos * a.sin;
  const Real right_dx = h.cos * a.cos - h.sin * a.sin, right_dy = h.sin * a.cos + h.cos * a.sin;
  const Real left_x = x_ + br * left_dx, left_y = y_ + br * left_dy;
  const Real right_x = x_ + br * right_dx, right_y = y_ + br * right_dy;
  const std::vector<PatchDef>& defs = sc.arena.patches;
  Real chem_l = splat(0.0), chem_r = splat(0.0);
  for (std::size_t p = 0; p < patches_; ++p) {
    const Vec2 c = defs[p].center;
    const Real r2 = radius_[p] * radius_[p];
    const Real dlx = left_x - c.x, dly = left_y - c.y;
    const Real dl2 = dlx * dlx + dly * dly;
    const Real drx = right_x - c.x, dry = right_y - c.y;
    const Real dr2 = drx * drx + dry * dry;
    chem_l = select(eaten_[p], chem_l, chem_l + size_[p] / select(dl2 < r2, r2, dl2));
    chem_r = select(eaten_[p], chem_r, chem_r + size_[p] / select(dr2 < r2, r2, dr2));
  }
  chem_left_ = chem_l;
  chem_right_ = chem_r;
  Int meal = splat_int(-1);
  Real meal_gap = splat(0.0);
  for (std::size_t p = 0; p < patches_; ++p) {
    const Vec2 c = defs[p].center;
    const Real tx = x_ - c.x, ty = y_ - c.y;
    const Real reach = radius_[p] + br;
    const Real d2 = tx * tx + ty * ty;
    // As in the scalar step, a patch clearly out of reach needs no square root.
    const Int within = ~eaten_[p] & ~(d2 > 1.25 * (reach * reach));
    if (!any(within)) continue;
    const Real gap = sqrt(d2) - radius_[p] - br;
    const Int eats = within & (gap <= 0.0) & ((meal < 0) | (gap < meal_gap));
    meal = select(eats, splat_int(static_cast<std::int64_t>(p)), meal);
    meal_gap = select(eats, gap, meal_gap);
  }
  meal = select(active, meal, splat_int(-1));
  taste_ = select(meal >= 0, splat(1.0), splat(0.0));
  if (any(meal >= 0)) {
    const double bite = sc.food.eat_rate * dt;
    for (std::size_t p = 0; p < patches_; ++p) {
      const Int eating = meal == static_cast<std::int64_t>(p);
      if (!any(eating)) continue;
      const Real size = size_[p] - bite;
      const Int consumed = eating & (size < sc.food.consumed_below);
      const Real grown = sc.food.radius_per_sqrt_size * sqrt(size);
      eaten_[p] |= consumed;
      size_[p] = select(consumed, splat(0.0), select(eating, size, size_[p]));
      radius_[p] = select(consumed, splat(0.0), select(eating, grown, radius_[p]));
      patches_left_ += consumed;  // all ones is −1
    }
  }

  // 2. Network: sensor currents, random injection, motor noise.
  const double g = sc.body.chem_gain, c0 = sc.body.chem_reference;
  input_[w.lcs] = select(active, g * log1p(chem_left_ / c0), input_[w.lcs]);
  input_[w.rcs] = select(active, g * log1p(chem_right_ / c0), input_[w.rcs]);
  input_[w.ts] = select(active, taste_, input_[w.ts]);
  const Int injects = injects_ & active;
  if (any(injects)) {
    const double amp = sc.conditions.injection_amplitude;
    input_[w.lmi] = select(injects, uniform(rng_, injects, -amp, amp), input_[w.lmi]);
    input_[w.rmi] = select(injects, uniform(rng_, injects, -amp, amp), input_[w.rmi]);
  }
  const Int noisy = noisy_ & active;
  if (any(noisy)) {
    const double amp = sc.conditions.noise_amplitude;
    input_[w.lm] = select(noisy, uniform(rng_, noisy, -amp, amp), input_[w.lm]);
    input_[w.rm] = select(noisy, uniform(rng_, noisy, -amp, amp), input_[w.rm]);
  }
  // Ctrnn::step on every lane: net_i = bias_i + I_i + ungated terms + gated terms, each row's
  // sum in definition order from the previous rates; then v += dt/T (net − v), rate = f(v).
  const Ctrnn& network = model.network_;
  const std::size_t n = n_;
  assert(dt == network.dt_ && network.dt_tau_.size() == n);
  const Real gate = gate_;
  for (std::size_t i = 0; i < n; ++i) net_[i] = network.bias_[i] + input_[i];
  for (const Ctrnn::Row& row : network.rows_) {
    Real acc = network.bias_[row.to] + input_[row.to];
    const Ctrnn::Term* t = network.terms_.data() + row.begin;
    for (const Ctrnn::Term* gated = network.terms_.data() + row.gated; t != gated; ++t)
      acc += t->weight * rate_[t->from];
    for (const Ctrnn::Term* end = network.terms_.data() + row.end; t != end; ++t)
      acc += gate * t->weight * rate_[t->from];
    net_[row.to] = acc;
  }
  Bits v_moved = Bits{};  // the bits in which some neuron's v changed
  for (std::size_t i = 0; i < n; ++i) {
    const Real updated = v_[i] + network.dt_tau_[i] * (net_[i] - v_[i]);
    v_moved |= (Bits)updated ^ (Bits)v_[i];
    v_[i] = select(active, updated, v_[i]);
    rate_[i] = select(active, fire(updated, splat(network.threshold_[i])), rate_[i]);
  }

  // 3. Detectors (StasisDetector, CycleDetector) and the gate, where the rates are finite.
  const Real watched[3] = {rate_[w.lsi], rate_[w.rsi], rate_[w.ts]};
  const Int finite_rates = finite(watched[0] + watched[1] + watched[2]);
  const Int observed = finite_rates & active;
  const DetectorParams& dp = sc.detectors;
  {
    const Int update = observed & st_started_;
    Real change = splat(0.0);
    for (int i = 0; i < 3; ++i) change += vabs(watched[i] - st_prev_[i]);
    const Real rate = change / (static_cast<double>(3) * dp.stasis.dt);
    const Real up = st_sigma_ + dp.stasis.k2 * dp.stasis.dt;
    const Real down = st_sigma_ - dp.stasis.k1 * dp.stasis.dt;
    Real sigma = select(rate < dp.stasis.tau_s, select(up < 1.0, up, splat(1.0)),
                        select(0.0 < down, down, splat(0.0)));
    sigma = select(taste_ != 0.0, splat(0.0), sigma);
    st_rate_ = select(update, rate, st_rate_);
    st_sigma_ = select(update, sigma, st_sigma_);
    st_started_ |= observed;
    for (int i = 0; i < 3; ++i) st_prev_[i] = select(observed, watched[i], st_prev_[i]);
  }
  {
    const Int k = cy_k_ + 1;
    cy_k_ = select(observed, k, cy_k_);
    cy_hits_ = select(observed, splat_int(0), cy_hits_);
    const Int first = observed & (k == 0);
    const Int update = observed & ~(k == 0);
    const Real t = __builtin_convertvector(k, Real) * dp.cycle.dt;
    const double adapt = dp.cycle.alpha_tau * dp.cycle.dt;
    Int hits = splat_int(0);
    for (int i = 0; i < 3; ++i) {
      const Real s = watched[i];
      const Int event = update & (cy_prev_[i] < cy_tau_[i]) & (s >= cy_tau_[i]);
      hits -= event & (vabs((t - cy_e1_[i]) - (cy_e1_[i] - cy_e0_[i])) < dp.cycle.window);
      cy_e0_[i] = select(event, cy_e1_[i], cy_e0_[i]);
      cy_e1_[i] = select(event, t, cy_e1_[i]);
      cy_tau_[i] =
          select(update, cy_tau_[i] + adapt * (s - cy_tau_[i]), select(first, s, cy_tau_[i]));
      cy_prev_[i] = select(observed, s, cy_prev_[i]);
    }
    cy_hits_ = select(update, hits, cy_hits_);
    const Real hits_real = __builtin_convertvector(hits, Real);
    const Real raised = cy_c_ + dp.cycle.dt * (-dp.cycle.k3 + dp.cycle.k4 * hits_real);
    const Real at_least = raised < 0.0 ? splat(0.0) : raised;     // std::max(raised, 0.0)
    const Real clamped = 1.0 < at_least ? splat(1.0) : at_least;  // std::min(.., 1.0)
    cy_c_ = select(update, clamped, cy_c_);
  }
  {
    Real next = splat(0.0);  // reactive
    next = select(random_, splat(sc.conditions.random_weight), next);
    if (any(stasis_gate_ & observed))
      next = select(stasis_gate_, gate_weight(dp.gate, st_sigma_, splat(0.0)), next);
    if (any(cyclic_gate_ & observed))
      next = select(cyclic_gate_, gate_weight(dp.gate, st_sigma_, cy_c_), next);
    gate_ = select(observed, next, gate_);
  }

  // 4. Differential drive, then collision with walls and barriers.
  const Real ml = rate_[w.lm], mr = rate_[w.rm];
  const Real speed = sc.body.k_v * 0.5 * (ml + mr);
  const Real turn = sc.body.k_theta * (ml - mr) * dt;
  Real heading = heading_ + turn;
  constexpr double pi = std::numbers::pi;
  heading = select(heading > pi, heading - 2 * pi, heading);
  heading = select(heading <= -pi, heading + 2 * pi, heading);
  turn_ = select(active, turn, turn_);
  heading_ = select(active, heading, heading_);
  const LaneSinCos dir = sin_cos(heading_);
  dir_sin_ = select(active, dir.sin, dir_sin_);
  dir_cos_ = select(active, dir.cos, dir_cos_);
  const Real step_length = speed * dt;
  const Real dx = step_length * dir.cos, dy = step_length * dir.sin;
  // move_disc's broad phase (geometry.cpp), lane by lane: a move whose box meets no segment's
  // is from + d there; the others go to move_disc itself.
  const Real span = vabs(dx) + vabs(dy);
  const Real reach = span + br + 1e-6 * (1.0 + br + span + vabs(x_) + vabs(y_));
  const Real bx0 = x_ - reach, bx1 = x_ + reach, by0 = y_ - reach, by1 = y_ + reach;
  const std::span<const PreparedSolids::Item> items = model.prepared_solids_.items();
  Int listed[kMaxListed];
  const bool use_list = items.size() <= kMaxListed;
  Int near = splat_int(0);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const PreparedSolids::Item& s = items[i];
    const Int meets = ~((s.x0 > bx1) | (s.x1 < bx0) | (s.y0 > by1) | (s.y1 < by0));
    if (use_list) listed[i] = meets;
    near |= meets;
  }
  const Real free_x = x_ + dx, free_y = y_ + dy;
  near &= active;
  x_ = select(active, free_x, x_);
  y_ = select(active, free_y, y_);
  if (any(near)) {
    const LaneVec to =
        use_list && segment_fields_ != nullptr
            ? move_discs_in_rounds(segment_fields_, items.size(), listed, {x0, y0}, {dx, dy}, br,
                                   near)
            : move_discs_listed(items, use_list ? listed : nullptr, {x0, y0}, {dx, dy}, br, near);
    x_ = select(near, to.x, x_);
    y_ = select(near, to.y, y_);
  }
  step_ -= active;  // all ones is −1

  // 5. Numerical guard: a non-finite state is caught at the step it appears.
  Real sum = x_ + y_ + heading_ + gate_;
  for (std::size_t i = 0; i < n; ++i) sum += v_[i];
  const Int fault = active & (~finite_rates | ~finite(sum));
  fault_step_ = select(fault & (fault_step_ < 0), step_, fault_step_);

  still_ = ((Bits)x_ == (Bits)x0) & ((Bits)y_ == (Bits)y0) & ((Bits)heading_ == (Bits)heading0) &
           (v_moved == 0);
}

}  // namespace unstuck
