// The vector types of SIMD lanes and arrays of them, for the forager's batches (lanes/types.hpp)
// and DetectorBank (detector_bank.cpp) alike. Internal to the core: GCC/Clang vector extensions.
// Nothing here names the forager, so the detectors library builds from it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <utility>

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
  LaneArray(const LaneArray& o) : LaneArray(o.n_) {
    if (n_ != 0) std::memcpy(static_cast<void*>(data_), o.data_, n_ * sizeof(V));
  }
  LaneArray& operator=(const LaneArray& o) {
    if (this != &o) *this = LaneArray(o);
    return *this;
  }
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

/// The lane types of W streams of a run-time number of sensors, for the detectors' states
/// (detectors.hpp: BasicStasisState ...) on SIMD lanes, as DetectorBank keeps them (compare
/// StreamLanes, one stream's).
template <int W>
struct ArrayLanes {
  static constexpr int kWidth = W;
  using Real = typename LaneVectors<W>::Real;
  using Int = typename LaneVectors<W>::Int;
  using Sensors = RealLanes<W>;
  using RealArray = RealLanes<W>;
  using IntArray = IntLanes<W>;
};

}  // namespace unstuck
