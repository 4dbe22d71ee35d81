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

#include "unstuck/forager.hpp"

namespace unstuck {

/// The vector types of W lanes. Aligned to 8 only, so that a type has one layout whatever the
/// instruction set a file is compiled for (natural alignment would change with it); loads are
/// unaligned ones. Written out per width because GCC drops a vector_size that depends on a
/// template parameter, and never passed as template arguments, which would drop the alignment
/// attribute (the templates take the width, or a traits struct, instead).
template <int W>
struct LaneVectors;
template <>
struct LaneVectors<2> {  // one SSE2 register
  using Real = double __attribute__((vector_size(16), aligned(8)));
  using Int = std::int64_t __attribute__((vector_size(16), aligned(8)));
  using Bits = std::uint64_t __attribute__((vector_size(16), aligned(8)));
};
template <>
struct LaneVectors<4> {  // one AVX2 register
  using Real = double __attribute__((vector_size(32), aligned(8)));
  using Int = std::int64_t __attribute__((vector_size(32), aligned(8)));
  using Bits = std::uint64_t __attribute__((vector_size(32), aligned(8)));
};
template <>
struct LaneVectors<8> {  // one AVX-512 register
  using Real = double __attribute__((vector_size(64), aligned(8)));
  using Int = std::int64_t __attribute__((vector_size(64), aligned(8)));
  using Bits = std::uint64_t __attribute__((vector_size(64), aligned(8)));
};

/// A point per lane.
template <int W>
struct LaneVec {
  typename LaneVectors<W>::Real x{}, y{};
};

/// The element kinds of a LaneArray.
enum class LaneKind { real, integer };
template <int W, LaneKind K>
struct LaneElement {
  using type = typename LaneVectors<W>::Real;
};
template <int W>
struct LaneElement<W, LaneKind::integer> {
  using type = typename LaneVectors<W>::Int;
};

/// A fixed-size array of lane vectors of W lanes, allocated once on a boundary of the vector's
/// own size (so that no load or store straddles two cache lines), zeroed. (Parametrised by the
/// width and kind, never by the vector type: see LaneVectors.)
template <int W, LaneKind K>
class LaneArray {
 public:
  using V = typename LaneElement<W, K>::type;
  LaneArray() = default;
  explicit LaneArray(std::size_t n) : n_(n) {
    if (n_ == 0) return;
    data_ = static_cast<V*>(::operator new[](n_ * sizeof(V), std::align_val_t{sizeof(V)}));
    std::memset(static_cast<void*>(data_), 0, n_ * sizeof(V));
  }
  LaneArray(const LaneArray&) = delete;
  LaneArray& operator=(const LaneArray&) = delete;
  LaneArray(LaneArray&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)), n_(std::exchange(o.n_, 0)) {}
  LaneArray& operator=(LaneArray&& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(n_, o.n_);
    return *this;
  }
  ~LaneArray() {
    if (data_ != nullptr) ::operator delete[](data_, std::align_val_t{sizeof(V)});
  }
  V& operator[](std::size_t i) { return data_[i]; }
  const V& operator[](std::size_t i) const { return data_[i]; }
  std::size_t size() const { return n_; }
  V* data() { return data_; }
  const V* data() const { return data_; }

 private:
  V* data_ = nullptr;
  std::size_t n_ = 0;
};
template <int W>
using RealLanes = LaneArray<W, LaneKind::real>;
template <int W>
using IntLanes = LaneArray<W, LaneKind::integer>;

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

/// A batch state with room for `neurons`, `patches` and a recurrence ring of `slots`, every lane
/// zero.
template <int W>
BasicForagerState<VectorLanes<W>> make_lane_state(std::size_t neurons, std::size_t patches,
                                                  std::size_t slots) {
  BasicForagerState<VectorLanes<W>> s;
  s.recurrence.ring = RealLanes<W>(3 * slots);
  s.recurrence.ring_ready = IntLanes<W>(slots);
  s.recurrence.ring_away = IntLanes<W>(slots);
  s.patches.size = RealLanes<W>(patches);
  s.patches.radius = RealLanes<W>(patches);
  s.patches.eaten = IntLanes<W>(patches);
  s.network.v = RealLanes<W>(neurons);
  s.network.rate = RealLanes<W>(neurons);
  s.network.net = RealLanes<W>(neurons);
  return s;
}

}  // namespace unstuck
