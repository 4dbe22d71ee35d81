// ForagerBatch's lane bookkeeping: construction, load, store and release, for every width.
// They touch one lane at a time and pass no lane vector by value, so they are compiled for the
// baseline instruction set; step() is compiled per width for its own (forager_batch_avx2.cpp,
// forager_batch_avx512.cpp, both from forager_batch_lanes.inc).
#include "forager_batch_target.hpp"

#include <cstring>
#include <new>

namespace unstuck {

namespace {

// Zeroed lane vectors on an `align`-byte boundary (vector types are trivial: operator new's
// storage holds them once written).
template <class T>
T* allocate_lanes(std::size_t count, std::size_t align) {
  void* p = ::operator new[](count * sizeof(T), std::align_val_t{align});
  std::memset(p, 0, count * sizeof(T));
  return static_cast<T*>(p);
}
void free_lanes(void* p, std::size_t align) {
  if (p != nullptr) ::operator delete[](p, std::align_val_t{align});
}

}  // namespace

template <int Width>
bool ForagerBatch<Width>::supports(const ForagerModel& model) {
#if defined(UNSTUCK_BATCH_SIMD)
  // Asked once per width: the instruction sets step() of that width is compiled for.
  static const bool cpu = Width == 4 ? __builtin_cpu_supports("avx2") != 0
                                     : __builtin_cpu_supports("avx512f") != 0 &&
                                           __builtin_cpu_supports("avx512dq") != 0 &&
                                           __builtin_cpu_supports("avx512vl") != 0;
#else
  constexpr bool cpu = false;  // see forager_batch_target.hpp
#endif
  return cpu && model.scenario().math == MathLibrary::portable;
}

template <int Width>
ForagerBatch<Width>::ForagerBatch(const ForagerModel& model)
    : model_(&model), n_(model.network().size()), patches_(model.scenario().arena.patches.size()) {
  assert(supports(model));
  lanes_ = allocate_lanes<Real>(4 * n_ + 2 * patches_, kAlign);
  v_ = lanes_;
  rate_ = v_ + n_;
  net_ = rate_ + n_;
  input_ = net_ + n_;
  size_ = input_ + n_;
  radius_ = size_ + patches_;
  eaten_ = allocate_lanes<Int>(patches_, kAlign);
  const std::span<const PreparedSolids::Item> items = model.prepared_solids_.items();
  if (items.size() <= static_cast<std::size_t>(kLanes)) {
    segment_fields_ = allocate_lanes<Real>(kSegmentFields, kAlign);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const PreparedSolids::Item& it = items[i];
      const double fields[kSegmentFields] = {it.s.a.x, it.s.a.y, it.s.b.x, it.s.b.y,
                                             it.e.x,   it.e.y,   it.len2,  it.len,
                                             it.u.x,   it.u.y,   it.n.x,   it.n.y};
      for (int f = 0; f < kSegmentFields; ++f) segment_fields_[f][i] = fields[f];
    }
  }
}

template <int Width>
ForagerBatch<Width>::~ForagerBatch() {
  free_lanes(lanes_, kAlign);
  free_lanes(eaten_, kAlign);
  free_lanes(segment_fields_, kAlign);
}

template <int Width>
void ForagerBatch<Width>::load(int lane, Condition c, const ForagerState& s) {
  assert(lane >= 0 && lane < kLanes);
  assert(s.patches.size() == patches_ && s.network.v.size() == n_);
  active_[lane] = -1;
  still_[lane] = 0;
  const auto mask = [](bool b) -> std::int64_t { return b ? -1 : 0; };
  // The row's behaviour as masks; the table allows no other gates (condition_table_error).
  const ConditionDef& d = c.def();
  injects_[lane] = mask(d.inject);
  noisy_[lane] = mask(d.motor_noise);
  random_[lane] = mask(d.gate_fixed);
  stasis_gate_[lane] = mask(d.gate_stasis && !d.gate_cyclic);
  cyclic_gate_[lane] = mask(d.gate_stasis && d.gate_cyclic);
  x_[lane] = s.position.x;
  y_[lane] = s.position.y;
  heading_[lane] = s.heading;
  const SinCos dir = portable_sin_cos(s.heading);
  dir_sin_[lane] = dir.sin;
  dir_cos_[lane] = dir.cos;
  gate_[lane] = s.gate;
  taste_[lane] = s.taste;
  chem_left_[lane] = s.chem_left;
  chem_right_[lane] = s.chem_right;
  turn_[lane] = s.turn;
  step_[lane] = s.step;
  fault_step_[lane] = s.fault_step;
  patches_left_[lane] = s.patches_left;
  for (std::size_t p = 0; p < patches_; ++p) {
    const PatchState& ps = s.patches[p];
    assert(ps.center == model_->scenario().arena.patches[p].center);
    size_[p][lane] = ps.size;
    radius_[p][lane] = ps.radius;
    eaten_[p][lane] = mask(ps.eaten);
  }
  for (std::size_t i = 0; i < n_; ++i) {
    v_[i][lane] = s.network.v[i];
    rate_[i][lane] = s.network.rate[i];
    net_[i][lane] = s.network.net[i];
    input_[i][lane] = s.input[i];
  }
  for (int j = 0; j < 4; ++j) rng_[j][lane] = s.rng.s_[j];
  const StasisDetector& st = s.stasis;
  assert(st.previous_.size() == 3 && s.cycle.previous_.size() == 3);
  for (int i = 0; i < 3; ++i) st_prev_[i][lane] = st.previous_[static_cast<std::size_t>(i)];
  st_sigma_[lane] = st.sigma_;
  st_rate_[lane] = st.rate_;
  st_started_[lane] = mask(st.started_);
  const CycleDetector& cy = s.cycle;
  for (std::size_t i = 0; i < 3; ++i) {
    cy_prev_[i][lane] = cy.previous_[i];
    cy_tau_[i][lane] = cy.tau_[i];
    cy_e0_[i][lane] = cy.e0_[i];
    cy_e1_[i][lane] = cy.e1_[i];
  }
  cy_c_[lane] = cy.c_;
  cy_k_[lane] = cy.k_;
  cy_hits_[lane] = cy.hits_;
}

template <int Width>
void ForagerBatch<Width>::store(int lane, ForagerState& s) const {
  assert(lane >= 0 && lane < kLanes);
  s.position = {x_[lane], y_[lane]};
  s.heading = heading_[lane];
  s.gate = gate_[lane];
  s.taste = taste_[lane];
  s.chem_left = chem_left_[lane];
  s.chem_right = chem_right_[lane];
  s.turn = turn_[lane];
  s.step = step_[lane];
  s.fault_step = fault_step_[lane];
  s.patches_left = static_cast<int>(patches_left_[lane]);
  for (std::size_t p = 0; p < patches_; ++p) {
    PatchState& ps = s.patches[p];
    ps.size = size_[p][lane];
    ps.radius = radius_[p][lane];
    ps.eaten = eaten_[p][lane] != 0;
  }
  for (std::size_t i = 0; i < n_; ++i) {
    s.network.v[i] = v_[i][lane];
    s.network.rate[i] = rate_[i][lane];
    s.network.net[i] = net_[i][lane];
    s.input[i] = input_[i][lane];
  }
  for (int j = 0; j < 4; ++j) s.rng.s_[j] = rng_[j][lane];
  StasisDetector& st = s.stasis;
  for (std::size_t i = 0; i < 3; ++i) st.previous_[i] = st_prev_[i][lane];
  st.sigma_ = st_sigma_[lane];
  st.rate_ = st_rate_[lane];
  st.started_ = st_started_[lane] != 0;
  CycleDetector& cy = s.cycle;
  for (std::size_t i = 0; i < 3; ++i) {
    cy.previous_[i] = cy_prev_[i][lane];
    cy.tau_[i] = cy_tau_[i][lane];
    cy.e0_[i] = cy_e0_[i][lane];
    cy.e1_[i] = cy_e1_[i][lane];
  }
  cy.c_ = cy_c_[lane];
  cy.k_ = cy_k_[lane];
  cy.hits_ = static_cast<int>(cy_hits_[lane]);
  s.memo.model = 0;  // whatever it held is stale
}

template <int Width>
void ForagerBatch<Width>::release(int lane) {
  assert(lane >= 0 && lane < kLanes);
  active_[lane] = 0;
}

template class ForagerBatch<4>;
template class ForagerBatch<8>;

}  // namespace unstuck
