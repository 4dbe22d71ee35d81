// ForagerBatch's lane bookkeeping: construction, load, store and release, for every width. They
// touch one lane at a time and pass no lane vector by value, so they are compiled for the
// baseline instruction set; step() calls the step of lanes/step.inl compiled for the batch's
// code (step_avx2.cpp, step_avx512.cpp, step_portable.cpp).
#include "forager_batch.hpp"

#include <cassert>
#include <type_traits>

#include "lanes/isa.hpp"

namespace unstuck {

namespace {

// Lane `lane` of a batch field from, or into, one agent's field (bool: a mask).
template <class V, class S>
void put(V& lanes, int lane, const S& value) {
  if constexpr (std::is_same_v<S, bool>)
    lanes[lane] = value ? -1 : 0;
  else
    lanes[lane] = value;
}
template <class V, class S>
void get(const V& lanes, int lane, S& value) {
  if constexpr (std::is_same_v<S, bool>)
    value = lanes[lane] != 0;
  else
    value = static_cast<S>(lanes[lane]);
}

}  // namespace

template <int Width>
bool ForagerBatch<Width>::supports(const ForagerModel&) {
  // The instruction sets the native step of the width is compiled for (step_avx2.cpp,
  // step_avx512.cpp).
  return lanes_isa::cpu_runs(Width == 4 ? 2 : 3);
}

template <int Width>
ForagerBatch<Width>::ForagerBatch(const ForagerModel& model, BatchCode code)
    : model_(&model),
      step_fn_(code == BatchCode::native ? batch_step::native_step<Width>()
                                         : batch_step::portable_step<Width>()),
      state_(make_lane_state<Width>(model.make_state(Vec2{}, 0.0, 0))) {
  assert(code == BatchCode::portable || supports(model));
  const std::span<const PreparedSolids::Item> items = prepared_solids(model).items();
  if (items.size() <= static_cast<std::size_t>(kLanes)) {
    constexpr int kFields = 12;  // lanes/motion.inl's kSegmentFields
    segment_fields_ = RealLanes<Width>(kFields);
    for (std::size_t i = 0; i < items.size(); ++i) {
      const PreparedSolids::Item& it = items[i];
      const double fields[kFields] = {it.s.a.x, it.s.a.y, it.s.b.x, it.s.b.y, it.e.x, it.e.y,
                                      it.len2,  it.len,   it.u.x,   it.u.y,   it.n.x, it.n.y};
      for (int f = 0; f < kFields; ++f) segment_fields_[static_cast<std::size_t>(f)][i] = fields[f];
    }
  }
}

template <int Width>
void ForagerBatch<Width>::load(int lane, Condition c, const ForagerState& s) {
  assert(lane >= 0 && lane < kLanes);
  assert(s.patches.size() == patch_count(state_) && s.network.v.size() == neuron_count(state_) &&
         s.strategy.visits.size() == state_.strategy.visits.size());
  assert(s.recurrence.ring.size() == state_.recurrence.ring.size());
  active_[lane] = -1;
  still_[lane] = 0;
  const ConditionLanes<1> m = condition_lanes(c);
#define UNSTUCK_LOAD_MASK(mask, flag) conditions_.mask[lane] = m.mask;
  UNSTUCK_CONDITION_MASKS(UNSTUCK_LOAD_MASK)
#undef UNSTUCK_LOAD_MASK
  ForagerState& from = const_cast<ForagerState&>(s);  // read only: for_each_field takes refs
  ForagerState::for_each_field([lane](const char*, const auto& one, auto& lanes) { put(lanes, lane, one); },
                               from, state_);
}

template <int Width>
void ForagerBatch<Width>::store(int lane, ForagerState& s) const {
  assert(lane >= 0 && lane < kLanes);
  auto& lanes = const_cast<LaneState<Width>&>(state_);  // read only
  ForagerState::for_each_field([lane](const char*, auto& one, const auto& v) { get(v, lane, one); },
                               s, lanes);
}

template <int Width>
void ForagerBatch<Width>::release(int lane) {
  assert(lane >= 0 && lane < kLanes);
  active_[lane] = 0;
}

template <int Width>
void ForagerBatch<Width>::step(const ActionLanes<Width>* action) {
  step_fn_(*model_, conditions_, state_, &active_, &still_,
           segment_fields_.size() != 0 ? segment_fields_.data() : nullptr, action);
}

template class ForagerBatch<4>;
template class ForagerBatch<8>;

}  // namespace unstuck
