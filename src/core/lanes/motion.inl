// PreparedSolids::move_disc written once for every lane width: the disc's swept motion among
// segments, stopping at the first contact and sliding along it (up to four contacts), with a
// final overlap check. geometry.cpp's move_disc is its width-1 instance; the forager's step runs
// it on W lanes. The scalar function's early returns become masks that keep the later tests from
// updating a lane's result; each costly part (a division, a square root) is computed only if some
// lane needs it. Included after ops.inl, in the same namespace.

template <int W>
struct Pt {
  typename Ops<W>::Real x, y;
};
template <int W>
[[gnu::always_inline]] inline Pt<W> operator+(Pt<W> a, Pt<W> b) { return {a.x + b.x, a.y + b.y}; }
template <int W>
[[gnu::always_inline]] inline Pt<W> operator-(Pt<W> a, Pt<W> b) { return {a.x - b.x, a.y - b.y}; }
template <int W>
[[gnu::always_inline]] inline Pt<W> scale(typename Ops<W>::Real k, Pt<W> a) {
  return {k * a.x, k * a.y};
}
template <int W>
[[gnu::always_inline]] inline Pt<W> minus(Pt<W> a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
template <int W>
[[gnu::always_inline]] inline Pt<W> minus(Pt<W> a, Pt<W> b) { return a - b; }
template <int W>
[[gnu::always_inline]] inline typename Ops<W>::Real dot(Pt<W> a, Pt<W> b) {
  return a.x * b.x + a.y * b.y;
}
template <int W>
[[gnu::always_inline]] inline typename Ops<W>::Real dot(Pt<W> a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
template <int W>
[[gnu::always_inline]] inline Pt<W> select(typename Ops<W>::Int m, Pt<W> a, Pt<W> b) {
  return {Ops<W>::select(m, a.x, b.x), Ops<W>::select(m, a.y, b.y)};
}
template <int W>
[[gnu::always_inline]] inline Pt<W> lanes_of(Vec2 v) {
  return {Ops<W>::splat(v.x), Ops<W>::splat(v.y)};
}
template <int W>
[[gnu::always_inline]] inline Pt<W> lanes_of(Pt<W> v) { return v; }
template <int W>
[[gnu::always_inline]] inline typename Ops<W>::Real norm(Pt<W> a) {
  return Ops<W>::sqrt(dot(a, a));
}

// A segment for every lane: the same prepared Item in all of them, or each lane's own
// (LaneSegment: the Item's fields gathered lane by lane, with the Item's member names).
template <int W>
struct LaneSegment {
  struct {
    Pt<W> a, b;
  } s;
  Pt<W> e;
  typename Ops<W>::Real len2, len;
  Pt<W> u, n;
};
// Whether p is certainly more than r from the segment, because its distance |h0| to the
// segment's line already exceeds r by more than any rounding error (geometry.cpp says why the
// margin is safe); false for a degenerate segment.
template <int W, class Segment>
[[gnu::always_inline]] inline typename Ops<W>::Int clearly_beyond(const Segment& s, Pt<W> p,
                                                                  double r) {
  using O = Ops<W>;
  const auto proper = O::mask(s.len > 0.0);
  if (!O::any(proper)) return O::splat_int(0);
  const auto h0 = dot(minus(p, s.s.a), s.n);
  const Pt<W> a = lanes_of<W>(s.s.a);  // a broadcast for an Item: the same bits
  const auto margin =
      1e-12 * (1.0 + r + O::vabs(p.x) + O::vabs(p.y) + O::vabs(a.x) + O::vabs(a.y));
  return proper & O::mask(O::vabs(h0) > r + margin);
}

// The closest point of the segment to p: std::clamp(x, 0, 1) is min(max(x, 0), 1).
template <int W, class Segment>
[[gnu::always_inline]] inline Pt<W> closest_point(const Segment& s, Pt<W> p) {
  using O = Ops<W>;
  const auto point = O::mask(s.len2 == 0.0);
  if (!O::any(~point)) return lanes_of<W>(s.s.a);
  const auto x = dot(minus(p, s.s.a), s.e) / s.len2;
  const auto lo = O::select(O::mask(x < 0.0), O::splat(0.0), x);
  const auto t = O::select(O::mask(1.0 < lo), O::splat(1.0), lo);
  const Pt<W> c = {s.s.a.x + t * s.e.x, s.s.a.y + t * s.e.y};
  return O::any(point) ? select<W>(point, lanes_of<W>(s.s.a), c) : c;
}

template <int W>
struct Contact {
  typename Ops<W>::Real t;  // +inf: none
  Pt<W> normal;
};

// The earliest fraction t in [0, 1] of d at which a disc of radius r at p touches the segment
// while moving towards it, kept in `best` if earlier, for the lanes of `on`.
template <int W, class Segment>
[[gnu::always_inline]] inline void sweep_against(const Segment& s, Pt<W> p, Pt<W> d, double r,
                                                 typename Ops<W>::Int on, Contact<W>& best) {
  using O = Ops<W>;
  using Int = typename O::Int;
  using Real = typename O::Real;
  const Pt<W> zero{O::splat(0.0), O::splat(0.0)};
  const Int far = clearly_beyond<W>(s, p, r);
  Int touching = O::splat_int(0);
  if (O::any(on & ~far)) {
    // Already touching or (by rounding) slightly inside: block only the inward component.
    const Pt<W> away = p - select<W>(far, zero, closest_point<W>(s, p));
    const Real dist = O::select(far, O::splat(r), norm(away));
    touching = on & ~far & O::mask(dist <= r);
    const Int nonzero = touching & ~O::mask(dist == 0.0);  // 0: degenerate, see the final check
    if (O::any(nonzero)) {
      const Pt<W> n = scale<W>(1.0 / dist, away);
      const Int inward = nonzero & O::mask(dot(d, n) < 0.0) & O::mask(0.0 < best.t);
      best.t = O::select(inward, O::splat(0.0), best.t);
      best.normal = select<W>(inward, n, best.normal);
    }
  }
  Int live = on & ~touching;
  // The two flat sides of the capsule around the segment.
  const Int proper = O::mask(s.len > 0.0);
  if (O::any(proper)) {
    const Real h0 = dot(minus(p, s.s.a), s.n);
    const Real hd = dot(d, s.n);
    const Real side = O::select(O::mask(h0 >= 0.0), O::splat(1.0), O::splat(-1.0));
    const Int facing = live & proper & O::mask(O::vabs(h0) >= r) & O::mask(hd * side < 0.0);
    if (O::any(facing)) {
      const Real t = (O::vabs(h0) - r) / O::vabs(hd);
      const Int earlier = facing & O::mask(t <= 1.0) & O::mask(t < best.t);
      const Real along = dot(minus(p + scale<W>(t, d), s.s.a), s.u);
      const Int hit = earlier & O::mask(along >= 0.0) & O::mask(along <= s.len);
      best.t = O::select(hit, t, best.t);
      best.normal = select<W>(hit, Pt<W>{side * s.n.x, side * s.n.y}, best.normal);
    }
  }
  // The two rounded ends.
  const Real a = dot(d, d);
  live &= ~O::mask(a == 0.0);
  // The ends by address: a list of the two copies would put them on the stack in halves and
  // read them back whole, a store-to-load forwarding stall on each load.
  for (const auto* c : {&s.s.a, &s.s.b}) {
    const Pt<W> m = minus(p, *c);
    const Real b = dot(m, d);
    const Real disc = b * b - a * (dot(m, m) - r * r);
    const Int reaches = live & ~O::mask(b >= 0.0) & ~O::mask(disc < 0.0);
    if (!O::any(reaches)) continue;
    const Real t = (-b - O::sqrt(disc)) / a;
    const Int hit = reaches & O::mask(t >= 0.0) & O::mask(t <= 1.0) & O::mask(t < best.t);
    if (!O::any(hit)) continue;
    const Pt<W> at = m + scale<W>(t, d);
    best.t = O::select(hit, t, best.t);
    best.normal = select<W>(hit, scale<W>(1.0 / norm(at), at), best.normal);
  }
}

// The move for the lanes of `on` (the other lanes' results are unspecified). visit(f) calls
// f(segment, lanes) for the segments to test, each lane meeting its own listed segments in their
// order. *contacts, if given, counts each lane's contacts.
template <int W, class Visit>
[[gnu::always_inline]] inline Pt<W> move_discs(const Visit& visit, Pt<W> from, Pt<W> displacement,
                                               double r, typename Ops<W>::Int on,
                                               typename Ops<W>::Int* contacts) {
  using O = Ops<W>;
  using Int = typename O::Int;
  using Real = typename O::Real;
  const Pt<W> zero{O::splat(0.0), O::splat(0.0)};
  // A contact leaves this much clearance, so rounding never carries the disc inside.
  const double skin = 1e-9 * (1.0 + r);
  Pt<W> p = from;
  Pt<W> rest = displacement;
  Int running = on;
  for (int iteration = 0; iteration < 4 && O::any(running); ++iteration) {
    Contact<W> hit{O::splat(HUGE_VAL), zero};
    visit([&](const auto& segment, Int lanes) __attribute__((always_inline)) {
      const Int sweeping = lanes & running;
      if (O::any(sweeping)) sweep_against<W>(segment, p, rest, r, sweeping, hit);
    });
    const Int missed = running & ~O::mask(hit.t <= 1.0);
    p = select<W>(missed, p + rest, p);
    rest = select<W>(missed, zero, rest);
    running &= ~missed;
    if (contacts != nullptr) *contacts -= running;
    const Pt<W> moved = (p + scale<W>(hit.t, rest)) + scale<W>(O::splat(skin), hit.normal);
    const Pt<W> left = scale<W>(1.0 - hit.t, rest);
    const Real inward = dot(left, hit.normal);
    const Pt<W> slid = select<W>(O::mask(inward < 0.0), left - scale<W>(inward, hit.normal), left);
    p = select<W>(running, moved, p);
    rest = select<W>(running, slid, rest);
    running &= ~O::mask(dot(rest, rest) == 0.0);
  }
  // Last line of defence: a move that would end overlapping a segment is not taken.
  Int refused = O::splat_int(0);
  visit([&](const auto& segment, Int lanes) __attribute__((always_inline)) {
    const Int check = lanes & ~clearly_beyond<W>(segment, p, r);
    if (!O::any(check)) return;
    const Real to_end = norm(p - closest_point<W>(segment, p));
    const Real to_start = norm(from - closest_point<W>(segment, from));
    refused |= check & O::mask(to_end < r) & O::mask(to_end < to_start);
  });
  return select<W>(refused, from, p);
}

// The most segments the broad phase lists; a move meeting more visits every segment.
constexpr std::size_t kMaxListed = 64;

// What the broad phase found: the segments whose padded box meets some lane's move box, in
// index order (index[k]), with the lanes whose box meets it (lanes[k]); or `all`: every segment
// for every lane (more than kMaxListed met, or no list was made).
template <int W>
struct Listed {
  std::uint32_t index[kMaxListed];
  typename Ops<W>::Int lanes[kMaxListed];
  std::size_t n = 0;
  bool all = false;
};

// move_discs() over the listed segments that some lane of `on` lists, in index order, each for
// the lanes that list it; every segment for every lane of `on` if listed.all.
template <int W>
UNSTUCK_STAGE inline Pt<W> move_discs_listed(std::span<const PreparedSolids::Item> items,
                                             const Listed<W>& listed, Pt<W> from,
                                             Pt<W> displacement, double r,
                                             typename Ops<W>::Int on,
                                             typename Ops<W>::Int* contacts) {
  using O = Ops<W>;
  using Int = typename O::Int;
  std::uint32_t visited[kMaxListed];
  std::size_t n_visited = 0;
  if (!listed.all) {
    for (std::size_t k = 0; k < listed.n; ++k)
      if (O::any(listed.lanes[k] & on)) visited[n_visited++] = static_cast<std::uint32_t>(k);
  }
  const auto visit = [&](const auto& f) __attribute__((always_inline)) {
    if (listed.all) {
      for (const PreparedSolids::Item& item : items) f(item, on);
    } else {
      for (std::size_t j = 0; j < n_visited; ++j)
        f(items[listed.index[visited[j]]], Int(listed.lanes[visited[j]] & on));
    }
  };
  return move_discs<W>(visit, from, displacement, r, on, contacts);
}

// The broad phase: into `listed`, the segments whose padded box meets the box of some lane's
// move (from, by d) and the lanes whose box meets each (a conservative test, geometry.hpp);
// returns the lanes of `active` that list any. The candidates are the union of the active lanes'
// grid cells' sets (PreparedSolids::cell), or every segment where a lane's move is not served by
// the grid; each candidate is tested for every lane as in a scan of all segments, so the list is
// the same either way (a segment outside a lane's cell set does not meet its box).
template <int W>
UNSTUCK_STAGE inline typename Ops<W>::Int list_segments(const PreparedSolids& solids, Pt<W> from,
                                                        Pt<W> d, double r,
                                                        typename Ops<W>::Int active,
                                                        Listed<W>& listed) {
  using O = Ops<W>;
  using Int = typename O::Int;
  const std::span<const PreparedSolids::Item> items = solids.items();
  const auto span = O::vabs(d.x) + O::vabs(d.y);
  const auto reach = span + r + 1e-6 * (1.0 + r + span + O::vabs(from.x) + O::vabs(from.y));
  const auto bx0 = from.x - reach, bx1 = from.x + reach, by0 = from.y - reach,
             by1 = from.y + reach;
  Int near = O::splat_int(0);
  listed.n = 0;
  listed.all = false;
  const auto test = [&](std::size_t i) __attribute__((always_inline)) {
    const PreparedSolids::Item& s = items[i];
    const Int meets = ~(O::mask(s.x0 > bx1) | O::mask(s.x1 < bx0) | O::mask(s.y0 > by1) |
                        O::mask(s.y1 < by0));
    if (!O::any(meets)) return;
    near |= meets;
    if (listed.n == kMaxListed) {
      listed.all = true;
      return;
    }
    listed.index[listed.n] = static_cast<std::uint32_t>(i);
    listed.lanes[listed.n] = meets;
    ++listed.n;
  };
  // The union of the active lanes' cell sets, a word at a time.
  const std::size_t words = solids.cell_words();
  const std::uint64_t* cell[W];
  bool grid = words > 0;
  for (int l = 0; l < W && grid; ++l) {
    if constexpr (W == 1) {
      cell[0] = active != 0 ? solids.cell(from.x, from.y, reach) : nullptr;
      grid = active == 0 || cell[0] != nullptr;
    } else {
      cell[l] = active[l] != 0 ? solids.cell(from.x[l], from.y[l], reach[l]) : nullptr;
      grid = active[l] == 0 || cell[l] != nullptr;
    }
  }
  if (grid) {
    for (std::size_t w = 0; w < words; ++w) {
      std::uint64_t set = 0;
      for (int l = 0; l < W; ++l)
        if (cell[l] != nullptr) set |= cell[l][w];
      for (; set != 0; set &= set - 1)
        test(w * 64 + static_cast<std::size_t>(std::countr_zero(set)));
    }
  } else {
    for (std::size_t i = 0; i < items.size(); ++i) test(i);
  }
  return near & active;
}

// Field f of prepared segment i (a, b, e, len2, len, u, n) in lane i of vector f, for a model
// with at most W segments: what move_discs_in_rounds gathers each lane's segments from.
inline constexpr int kSegmentFields = 12;

// move_discs() with each lane's listed segments taken in rounds, round k giving every lane its
// k-th listed segment (in index order), gathered from `fields` (kSegmentFields vectors). A batch
// step then sweeps as often as the lane with the most segments in reach needs, rather than once
// for every segment some lane has in reach: eight lanes along different walls need one round.
template <int W>
UNSTUCK_STAGE inline Pt<W> move_discs_in_rounds(const typename Ops<W>::Real* fields,
                                                const Listed<W>& listed, Pt<W> from,
                                                Pt<W> displacement, double r,
                                                typename Ops<W>::Int on) {
  using O = Ops<W>;
  using Int = typename O::Int;
  // Bit i of a lane's word: the lane lists segment i. Each round takes every lane's lowest
  // bit left; its index is the exponent of that power of two, converted exactly to a double.
  Int bits = O::splat_int(0);
  for (std::size_t k = 0; k < listed.n; ++k)
    bits |= listed.lanes[k] & O::splat_int(std::int64_t{1} << listed.index[k]);
  bits &= on;
  LaneSegment<W> segment[W];
  Int has[W];
  int rounds = 0;
  for (; rounds < W; ++rounds) {
    const Int left = bits != 0;
    if (!O::any(left)) break;
    const Int lowest = bits & -bits;
    const Int index = (Int)(O::bits(O::to_real(lowest)) >> 52) - 1023;
    const auto pick = [&](int f) { return O::permute(fields[f], index); };
    segment[rounds] = {{{pick(0), pick(1)}, {pick(2), pick(3)}}, {pick(4), pick(5)}, pick(6),
                       pick(7), {pick(8), pick(9)}, {pick(10), pick(11)}};
    has[rounds] = left;
    bits &= bits - 1;
  }
  const auto visit = [&](const auto& f) __attribute__((always_inline)) {
    for (int k = 0; k < rounds; ++k) f(segment[k], has[k]);
  };
  return move_discs<W>(visit, from, displacement, r, on, nullptr);
}

// move_discs() with each lane's listed segments taken in rounds, as move_discs_in_rounds does,
// for any number of segments: round k gives every lane its k-th listed segment, its fields
// gathered lane by lane from the prepared items. Worth it where the rounds are fewer than the
// segments some lane lists (lanes along different walls); returns false, having done nothing,
// where they are not or some lane lists more than W (move_discs_listed serves those).
template <int W>
UNSTUCK_STAGE inline bool move_discs_gathered(std::span<const PreparedSolids::Item> items,
                                              const Listed<W>& listed, Pt<W> from,
                                              Pt<W> displacement, double r,
                                              typename Ops<W>::Int on, Pt<W>& to) {
  using O = Ops<W>;
  using Int = typename O::Int;
  // Bit k of a lane's word: the lane lists the k-th listed segment (k < kMaxListed = 64).
  Int bits = O::splat_int(0);
  std::size_t visited = 0;
  for (std::size_t k = 0; k < listed.n; ++k) {
    const Int lanes = listed.lanes[k] & on;
    bits |= lanes & O::splat_int(static_cast<std::int64_t>(std::uint64_t{1} << k));
    visited += O::any(lanes) ? 1 : 0;
  }
  int most = 0;
  for (int l = 0; l < W; ++l) {
    const int count = std::popcount(static_cast<std::uint64_t>(bits[l]));
    most = count > most ? count : most;
  }
  if (most > W || static_cast<std::size_t>(most) >= visited) return false;
  LaneSegment<W> segment[W];
  Int has[W];
  const PreparedSolids::Item& any_item = items[listed.index[0]];  // for lanes with none left
  for (int k = 0; k < most; ++k) {
    LaneSegment<W>& g = segment[k];
    for (int l = 0; l < W; ++l) {
      const std::uint64_t b = static_cast<std::uint64_t>(bits[l]);
      const PreparedSolids::Item& it =
          b != 0 ? items[listed.index[std::countr_zero(b)]] : any_item;
      g.s.a.x[l] = it.s.a.x;
      g.s.a.y[l] = it.s.a.y;
      g.s.b.x[l] = it.s.b.x;
      g.s.b.y[l] = it.s.b.y;
      g.e.x[l] = it.e.x;
      g.e.y[l] = it.e.y;
      g.len2[l] = it.len2;
      g.len[l] = it.len;
      g.u.x[l] = it.u.x;
      g.u.y[l] = it.u.y;
      g.n.x[l] = it.n.x;
      g.n.y[l] = it.n.y;
    }
    has[k] = bits != 0;
    bits &= bits - 1;
  }
  const auto visit = [&](const auto& f) __attribute__((always_inline)) {
    for (int k = 0; k < most; ++k) f(segment[k], has[k]);
  };
  to = move_discs<W>(visit, from, displacement, r, on, nullptr);
  return true;
}
