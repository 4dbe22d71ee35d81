// The lane types of a SIMD batch of forager trials: one trial per lane, structure of arrays
// across trials. BasicForagerState<VectorLanes<W>> is the same state as ForagerState (which is
// BasicForagerState<ScalarLanes>), field for field, with a vector of W values where the agent has
// one. Internal to the core: GCC/Clang vector extensions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

#include "lanes/vectors.hpp"
#include "unstuck/forager.hpp"

namespace unstuck {

/// A point per lane.
template <int W>
struct LaneVec {
  typename LaneVectors<W>::Real x{}, y{};
};

/// The food patches of W trials: remaining size, radius, and all ones where eaten.
template <int W>
struct LanePatches {
  RealLanes<W> size, radius;
  IntLanes<W> eaten;
};

/// The networks of W trials: CtrnnState's fields, a vector per neuron.
template <int W>
struct LaneNetwork {
  RealLanes<W> v, rate, net;
};

/// W xoshiro256** streams.
template <int W>
struct LaneStream {
  typename LaneVectors<W>::Bits words[4]{};
};

/// The lane types of W trials (compare ScalarLanes, the width-1 case).
template <int W>
struct VectorLanes {
  static constexpr int kWidth = W;
  using Real = typename LaneVectors<W>::Real;
  using Int = typename LaneVectors<W>::Int;
  using Bits = typename LaneVectors<W>::Bits;
  using Vec = LaneVec<W>;
  using Patches = LanePatches<W>;
  using Network = LaneNetwork<W>;
  using Stream = LaneStream<W>;
  using RealArray = RealLanes<W>;
  using IntArray = IntLanes<W>;
  using Counts = RealLanes<W>;
  using Sensors = Real[3];  ///< the detectors' watched sensors: LSI, RSI, TS
};

/// The lane types of width W: plain doubles for 1, vectors otherwise.
template <int W>
using Lanes = std::conditional_t<W == 1, ScalarLanes, VectorLanes<W>>;

template <int W>
using LaneState = BasicForagerState<Lanes<W>>;

/// What a condition does to a lane, as masks (all ones where the lane's condition does it).
template <int W>
struct ConditionLanes {
  typename Lanes<W>::Int inject{};       ///< random current into LMI and RMI
  typename Lanes<W>::Int motor_noise{};  ///< noise into LM and RM
  typename Lanes<W>::Int gate_fixed{};   ///< gate = conditions.random_weight
  typename Lanes<W>::Int gate_stasis{};  ///< gate from σ ...
  typename Lanes<W>::Int gate_cyclic{};  ///< ... and c
  typename Lanes<W>::Int gate_recurrence{};  ///< ... and r in c's place (the recurrence stage)
  // The escape strategies (lanes/strategies.inl): all ones where the lane's row has it.
  typename Lanes<W>::Int progress_recovery{}, reward_timeout{}, levy{}, avoid_past{};
};

/// The masks of one condition (all ones or zero).
ConditionLanes<1> condition_lanes(Condition c);

// The accessors BasicForagerState::for_each_field and the step use, for a batch.
template <int W>
std::size_t patch_count(const BasicForagerState<VectorLanes<W>>& s) {
  return s.patches.size.size();
}
template <int W>
std::size_t neuron_count(const BasicForagerState<VectorLanes<W>>& s) {
  return s.network.v.size();
}
template <int W>
auto& patch_size(BasicForagerState<VectorLanes<W>>& s, std::size_t p) {
  return s.patches.size[p];
}
template <int W>
auto& patch_radius(BasicForagerState<VectorLanes<W>>& s, std::size_t p) {
  return s.patches.radius[p];
}
template <int W>
auto& patch_eaten(BasicForagerState<VectorLanes<W>>& s, std::size_t p) {
  return s.patches.eaten[p];
}
template <int W>
auto& network_v(BasicForagerState<VectorLanes<W>>& s, std::size_t i) {
  return s.network.v[i];
}
template <int W>
auto& network_rate(BasicForagerState<VectorLanes<W>>& s, std::size_t i) {
  return s.network.rate[i];
}
template <int W>
auto& network_net(BasicForagerState<VectorLanes<W>>& s, std::size_t i) {
  return s.network.net[i];
}
template <int W>
auto& stream_words(BasicForagerState<VectorLanes<W>>& s) {
  return s.rng.words;
}

template <int W>
std::size_t visit_cells(const BasicForagerState<VectorLanes<W>>& s) {
  return s.strategy.visits.size();
}
template <int W>
auto& visit_count(BasicForagerState<VectorLanes<W>>& s, std::size_t k) {
  return s.strategy.visits[k];
}

/// A batch state with room for `neurons`, `patches`, a recurrence ring of `slots` and
/// avoid-past's `cells`, every lane zero.
template <int W>
BasicForagerState<VectorLanes<W>> make_lane_state(std::size_t neurons, std::size_t patches,
                                                  std::size_t slots, std::size_t cells) {
  BasicForagerState<VectorLanes<W>> s;
  s.recurrence.ring = RealLanes<W>(3 * slots);
  s.recurrence.ring_ready = IntLanes<W>(slots);
  s.recurrence.ring_away = IntLanes<W>(slots);
  s.strategy.visits = RealLanes<W>(cells);
  s.patches.size = RealLanes<W>(patches);
  s.patches.radius = RealLanes<W>(patches);
  s.patches.eaten = IntLanes<W>(patches);
  s.network.v = RealLanes<W>(neurons);
  s.network.rate = RealLanes<W>(neurons);
  s.network.net = RealLanes<W>(neurons);
  return s;
}

}  // namespace unstuck
