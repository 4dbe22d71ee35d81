// The lane types of a SIMD batch of forager trials: one trial per lane, structure of arrays
// across trials. BasicForagerState<VectorLanes<W>> is the same state as ForagerState (which is
// BasicForagerState<AgentFieldTypes>), field for field, with a vector of W values where the
// agent has one. Internal to the core: GCC/Clang vector extensions.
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

/// The food patches of W trials: remaining size, radius, and all ones where eaten (gone now)
/// and where found (consumed at least once).
template <int W>
struct LanePatches {
  RealLanes<W> size, radius;
  IntLanes<W> eaten, found;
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

/// What the step reads of a ForagerModel beyond its public face.
namespace detail {
struct ModelInternals {
  static const PreparedSolids& prepared_solids(const ForagerModel& m) { return m.prepared_solids_; }
};
}  // namespace detail
/// ForagerModel::solids() with their collision data computed once.
inline const PreparedSolids& prepared_solids(const ForagerModel& model) {
  return detail::ModelInternals::prepared_solids(model);
}

/// The lane types of W trials (compare AgentFieldTypes, the width-1 case).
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
using Lanes = std::conditional_t<W == 1, AgentFieldTypes, VectorLanes<W>>;

template <int W>
using LaneState = BasicForagerState<Lanes<W>>;

/// What a condition does to a lane, as X(mask, flag of the condition's row d): a mask per
/// behaviour flag (UNSTUCK_CONDITION_FLAGS, conditions.hpp), named as the flag, and per escape
/// strategy (UNSTUCK_ESCAPE_STRATEGIES, conditions.hpp; lanes/strategies.inl), a
/// mask each, named as its Strategy value. ConditionLanes, condition_lanes() and a batch's
/// load are made from it.
#define UNSTUCK_STRATEGY_MASK(value, name, note, X) X(value, d.strategy == Strategy::value)
#define UNSTUCK_FLAG_MASK(flag, X) X(flag, d.flag)
#define UNSTUCK_CONDITION_MASKS(X)                 \
  UNSTUCK_CONDITION_FLAGS(UNSTUCK_FLAG_MASK, X)    \
  UNSTUCK_ESCAPE_STRATEGIES(UNSTUCK_STRATEGY_MASK, X)

/// What a condition does to a lane, as masks (all ones where the lane's condition does it):
/// UNSTUCK_CONDITION_MASKS.
template <int W>
struct ConditionLanes {
#define UNSTUCK_DECLARE_MASK(mask, flag) typename Lanes<W>::Int mask{};
  UNSTUCK_CONDITION_MASKS(UNSTUCK_DECLARE_MASK)
#undef UNSTUCK_DECLARE_MASK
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
auto& patch_found(BasicForagerState<VectorLanes<W>>& s, std::size_t p) {
  return s.patches.found[p];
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

// How make_lane_state sizes a field of each type (s the batch state, like the agent's).
#define UNSTUCK_SIZE_Real(path)
#define UNSTUCK_SIZE_Int(path)
#define UNSTUCK_SIZE_Vec(path)
#define UNSTUCK_SIZE_Sensors(path)
#define UNSTUCK_SIZE_Stream(path)
#define UNSTUCK_SIZE_RealArray(path) s.path = RealLanes<W>(like.path.size());
#define UNSTUCK_SIZE_Counts(path) UNSTUCK_SIZE_RealArray(path)
#define UNSTUCK_SIZE_IntArray(path) s.path = IntLanes<W>(like.path.size());
#define UNSTUCK_SIZE_Patches(path)                  \
  s.path.size = RealLanes<W>(like.path.size());     \
  s.path.radius = RealLanes<W>(like.path.size());   \
  s.path.eaten = IntLanes<W>(like.path.size());     \
  s.path.found = IntLanes<W>(like.path.size());
#define UNSTUCK_SIZE_Network(path)                  \
  s.path.v = RealLanes<W>(like.path.v.size());      \
  s.path.rate = RealLanes<W>(like.path.rate.size()); \
  s.path.net = RealLanes<W>(like.path.net.size());
#define UNSTUCK_SIZE_FIELD(type, name, init, kind) UNSTUCK_SIZE_##type(name)
#define UNSTUCK_SIZE_PART_FIELD(type, name, init, part, kind) UNSTUCK_SIZE_##type(part.name)
#define UNSTUCK_SIZE_PART(part_template, part, list, kind) list(UNSTUCK_SIZE_PART_FIELD, part, kind)

/// A batch state shaped as `like` (an agent's state of the same model: its network, patches,
/// recurrence ring and avoid-past grid), every lane zero: each array of the declaration
/// (UNSTUCK_FORAGER_FIELDS, UNSTUCK_FORAGER_PARTS) gets like's size.
template <int W>
BasicForagerState<VectorLanes<W>> make_lane_state(const ForagerState& like) {
  BasicForagerState<VectorLanes<W>> s;
  UNSTUCK_FORAGER_FIELDS(UNSTUCK_SIZE_FIELD)
  UNSTUCK_FORAGER_PARTS(UNSTUCK_SIZE_PART)
  return s;
}

#undef UNSTUCK_SIZE_PART
#undef UNSTUCK_SIZE_PART_FIELD
#undef UNSTUCK_SIZE_FIELD

}  // namespace unstuck
