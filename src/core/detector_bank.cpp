// DetectorBank: the detectors' lane templates (lanes/detectors.inl, through lanes/bank.inl)
// compiled for AVX-512 (8 lanes), AVX2 (4 lanes) and as portable vector code (8 lanes, no
// particular instruction set), the CPU choosing at construction. Every code does the
// detectors' operations in their order with no FMA contraction, so every width gives each
// agent the bits of its own StasisDetector, CycleDetector and gate_weight().
#include "unstuck/detector_bank.hpp"

#pragma GCC diagnostic ignored "-Wpsabi"  // vectors pass by value only inside this file

#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "lanes/isa.hpp"
#include "lanes/vectors.hpp"
#include "unstuck/error.hpp"

// The detectors' lane operations only: this library includes no core header.
#define UNSTUCK_LANES_DETECTORS_ONLY

namespace unstuck {

/// M sensors' lane vectors of W lanes, held inline: a bank block of 1, 2 or 3 sensors is one
/// contiguous struct, with no array of its own to follow and none aliasing another.
template <int W, std::size_t M>
struct FixedLanes {
  using V = typename LaneVectors<W>::Real;
  V v[M];
  V& operator[](std::size_t i) { return v[i]; }
  const V& operator[](std::size_t i) const { return v[i]; }
  V* data() { return v; }
  const V* data() const { return v; }
  static constexpr std::size_t size() { return M; }
};

/// The lane types of a block of W agents over M sensors: ArrayLanes (a run-time count, each
/// per-sensor field an allocation of its own) for M = 0, FixedLanes inline for M = 1, 2, 3.
template <int W, std::size_t M>
struct BlockLanes {
  static constexpr int kWidth = W;
  using Real = typename LaneVectors<W>::Real;
  using Int = typename LaneVectors<W>::Int;
  using Sensors = FixedLanes<W, M>;
};
template <int W>
struct BlockLanes<W, 0> : ArrayLanes<W> {};

/// One block's state: W agents' stasis and cycle detectors over M sensors (0: a run-time
/// count), on a boundary of the vector's size, so that a block's vectors straddle no cache
/// line (a block is a whole number of vectors).
template <int W, std::size_t M>
struct alignas(8 * W) BankBlock {
  static constexpr int kWidth = W;
  static constexpr std::size_t kSensors = M;
  BasicStasisState<BlockLanes<W, M>> stasis;
  BasicCycleState<BlockLanes<W, M>> cycle;
};

struct DetectorBank::Blocks {
  // The blocks of the bank's width and sensor count (1, 2, 3, or 0 for more), and the kernel's
  // room for one block's sample where the count is a run-time one.
  std::variant<std::vector<BankBlock<4, 0>>, std::vector<BankBlock<4, 1>>,
               std::vector<BankBlock<4, 2>>, std::vector<BankBlock<4, 3>>,
               std::vector<BankBlock<8, 0>>, std::vector<BankBlock<8, 1>>,
               std::vector<BankBlock<8, 2>>, std::vector<BankBlock<8, 3>>>
      blocks;
  RealLanes<4> scratch_four;
  RealLanes<8> scratch_eight;
  template <int W>
  auto* scratch() {
    if constexpr (W == 4) return scratch_four.data(); else return scratch_eight.data();
  }
};

// Each copy's entry point (the copies below, one per instruction set: lanes/isa.hpp): bank.inl's
// kernel at the copy's width.
#define UNSTUCK_BANK_OBSERVE(W)                                                               \
  void observe(const DetectorParams& p, std::size_t n, std::size_t m, const double* sensors,  \
               const double* reward, DetectorBank::Blocks& b, double* stasis, double* cyclic, \
               double* gate) {                                                                \
    bank_observe<W>(p, n, m, sensors, reward, b, b.scratch<W>(), stasis, cyclic, gate);       \
  }

#define UNSTUCK_LANES_ISA 0
#include "lanes/isa_begin.inl"
namespace bank_portable {
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/bank.inl"
UNSTUCK_BANK_OBSERVE(8)
}  // namespace bank_portable
#include "lanes/isa_end.inl"

#define UNSTUCK_LANES_ISA 2
#include "lanes/isa_begin.inl"
namespace bank_avx2 {
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/bank.inl"
UNSTUCK_BANK_OBSERVE(4)
}  // namespace bank_avx2
#include "lanes/isa_end.inl"

#define UNSTUCK_LANES_ISA 3
#include "lanes/isa_begin.inl"
namespace bank_avx512 {
#include "lanes/ops.inl"
#include "lanes/detectors.inl"
#include "lanes/bank.inl"
UNSTUCK_BANK_OBSERVE(8)
}  // namespace bank_avx512
#include "lanes/isa_end.inl"

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define UNSTUCK_BANK_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define UNSTUCK_BANK_CLONES
#endif

// True if any of the n values is not finite (a read-only pass, before any state changes):
// x − x is +0 for a finite x and NaN otherwise, and a sum of +0s and NaNs is +0 or NaN. Four
// vectors of four sums a round (the compiler vectorises no floating-point sum by itself).
UNSTUCK_BANK_CLONES bool any_not_finite(std::size_t n, const double* __restrict x) {
  using V = LaneVectors<4>::Real;
  V a{}, b{}, c{}, d{};
  std::size_t j = 0;
  for (; j + 16 <= n; j += 16) {
    const V* v = reinterpret_cast<const V*>(x + j);
    const V p = v[0], q = v[1], r = v[2], s = v[3];
    a += p - p;
    b += q - q;
    c += r - r;
    d += s - s;
  }
  const V sum = (a + b) + (c + d);
  double rest = (sum[0] + sum[1]) + (sum[2] + sum[3]);
  for (; j < n; ++j) rest += x[j] - x[j];
  return !(rest == 0.0);
}

// The code and width for `code` on this CPU.
struct Choice {
  int lanes;
  DetectorBank::Kernel kernel;
  const char* name;  // DetectorBank::kernel_name()
};
Choice choose(DetectorBank::Code code) {
  if (code == DetectorBank::Code::native) {
    if (lanes_isa::cpu_runs(3)) return {8, &bank_avx512::observe, "avx512"};
    if (lanes_isa::cpu_runs(2)) return {4, &bank_avx2::observe, "avx2"};
  }
  return {8, &bank_portable::observe, "baseline"};
}

}  // namespace

namespace {

// Lane l of a block to the state of a detector that has seen no sample.
template <class Block>
void clear_lane(Block& b, std::size_t n_sensors, int l) {
  for (std::size_t i = 0; i < n_sensors; ++i) {
    b.stasis.previous[i][l] = 0.0;
    b.cycle.previous[i][l] = 0.0;
    b.cycle.tau[i][l] = 0.0;
    b.cycle.e0[i][l] = kNaN;
    b.cycle.e1[i][l] = kNaN;
  }
  b.stasis.sigma[l] = 0.0;
  b.stasis.rate[l] = 0.0;
  b.stasis.started[l] = 0;
  b.cycle.c[l] = 0.0;
  b.cycle.k[l] = -1;
  b.cycle.hits[l] = 0;
}

// The blocks of n_agents at W a block over n_sensors (inline for 1 to 3), each lane fresh, the
// padding of the last one too.
template <int W, std::size_t M>
void make_blocks(DetectorBank::Blocks& b, std::size_t n_agents, std::size_t n_sensors) {
  using Block = BankBlock<W, M>;
  std::vector<Block>& blocks = b.blocks.emplace<std::vector<Block>>((n_agents + W - 1) / W);
  for (Block& block : blocks) {
    if constexpr (M == 0) {
      block.stasis.previous = RealLanes<W>(n_sensors);
      block.cycle.previous = RealLanes<W>(n_sensors);
      block.cycle.tau = RealLanes<W>(n_sensors);
      block.cycle.e0 = RealLanes<W>(n_sensors);
      block.cycle.e1 = RealLanes<W>(n_sensors);
    }
    for (int l = 0; l < W; ++l) clear_lane(block, n_sensors, l);
  }
}
template <int W>
void make_blocks(DetectorBank::Blocks& b, std::size_t n_agents, std::size_t n_sensors) {
  if (n_sensors == 1)
    make_blocks<W, 1>(b, n_agents, n_sensors);
  else if (n_sensors == 2)
    make_blocks<W, 2>(b, n_agents, n_sensors);
  else if (n_sensors == 3)
    make_blocks<W, 3>(b, n_agents, n_sensors);
  else
    make_blocks<W, 0>(b, n_agents, n_sensors);
}

// f(block, lane) for agent a's block and lane, whatever the blocks' type.
template <class Blocks, class F>
decltype(auto) with_agent(Blocks& b, std::size_t a, F&& f) {
  return std::visit(
      [&](auto& blocks) -> decltype(auto) {
        constexpr int W = std::remove_reference_t<decltype(blocks)>::value_type::kWidth;
        return f(blocks[a / W], static_cast<int>(a % W));
      },
      b.blocks);
}

}  // namespace

DetectorBank::DetectorBank(const DetectorParams& params, std::size_t n_agents,
                           std::size_t n_sensors, Code code)
    : params_(params), n_agents_(n_agents), n_sensors_(n_sensors) {
  params.stasis.validate(params.dt);
  params.cycle.validate(params.dt);
  params.gate.validate();
  require(n_agents >= 1, "agents", "at least 1 agent", static_cast<double>(n_agents));
  require(n_sensors >= 1, "sensors", "at least 1 sensor", static_cast<double>(n_sensors));
  const Choice c = choose(code);
  lanes_ = c.lanes;
  kernel_ = c.kernel;
  kernel_name_ = c.name;
  // Per block, 5 arrays of n_sensors vectors of 8 doubles at most.
  constexpr std::size_t limit = std::numeric_limits<std::size_t>::max() / sizeof(double) / 16;
  require(n_sensors <= limit / 8 / 5, "sensors", "fewer sensors", static_cast<double>(n_sensors));
  require(n_agents <= limit / (8 * 5 * n_sensors), "agents", "fewer agents",
          static_cast<double>(n_agents));
  blocks_ = std::make_unique<Blocks>();
  if (lanes_ == 4) {
    make_blocks<4>(*blocks_, n_agents, n_sensors);
    blocks_->scratch_four = RealLanes<4>(n_sensors);
  } else {
    make_blocks<8>(*blocks_, n_agents, n_sensors);
    blocks_->scratch_eight = RealLanes<8>(n_sensors);
  }
}

DetectorBank::DetectorBank(const DetectorBank& o)
    : params_(o.params_),
      n_agents_(o.n_agents_),
      n_sensors_(o.n_sensors_),
      lanes_(o.lanes_),
      kernel_(o.kernel_),
      kernel_name_(o.kernel_name_),
      blocks_(std::make_unique<Blocks>(*o.blocks_)) {}

DetectorBank& DetectorBank::operator=(const DetectorBank& o) {
  if (this != &o) *this = DetectorBank(o);
  return *this;
}

DetectorBank::DetectorBank(DetectorBank&&) noexcept = default;
DetectorBank& DetectorBank::operator=(DetectorBank&&) noexcept = default;
DetectorBank::~DetectorBank() = default;

double DetectorBank::stasis_level(std::size_t a) const {
  return with_agent(*blocks_, a, [](const auto& b, int l) -> double { return b.stasis.sigma[l]; });
}

double DetectorBank::cyclic_level(std::size_t a) const {
  return with_agent(*blocks_, a, [](const auto& b, int l) -> double { return b.cycle.c[l]; });
}

long long DetectorBank::samples(std::size_t a) const {
  return with_agent(*blocks_, a, [](const auto& b, int l) -> long long { return 1 + b.cycle.k[l]; });
}

namespace {

// Lane l of a bank field to or from one stream's field (lane_get, lane_put), for every kind of
// field of the detectors' lists: a per-sensor array of vectors, or one vector.
template <int W, LaneKind K, class T>
void lane_get(const LaneArray<W, K>& lanes, int l, std::vector<T>& one) {
  one.resize(lanes.size());
  for (std::size_t i = 0; i < lanes.size(); ++i) one[i] = lanes[i][l];
}
template <int W, std::size_t M, class T>
void lane_get(const FixedLanes<W, M>& lanes, int l, std::vector<T>& one) {
  one.resize(M);
  for (std::size_t i = 0; i < M; ++i) one[i] = lanes[i][l];
}
template <class V, class T>
void lane_get(const V& lanes, int l, T& one) {
  one = lanes[l];
}
template <int W, LaneKind K, class T>
void lane_put(LaneArray<W, K>& lanes, int l, const std::vector<T>& one) {
  for (std::size_t i = 0; i < lanes.size(); ++i) lanes[i][l] = one[i];
}
template <int W, std::size_t M, class T>
void lane_put(FixedLanes<W, M>& lanes, int l, const std::vector<T>& one) {
  for (std::size_t i = 0; i < M; ++i) lanes[i][l] = one[i];
}
template <class V, class T>
void lane_put(V& lanes, int l, const T& one) {
  lanes[l] = one;
}

#define UNSTUCK_LANE_GET(type, name, init, lanes, l, one) lane_get(lanes.name, l, one.name);
#define UNSTUCK_LANE_PUT(type, name, init, lanes, l, one) lane_put(lanes.name, l, one.name);

template <class Block>
void get_agent(const Block& b, int l, StasisState& s, CycleState& c) {
  UNSTUCK_STASIS_FIELDS(UNSTUCK_LANE_GET, b.stasis, l, s)
  UNSTUCK_CYCLE_FIELDS(UNSTUCK_LANE_GET, b.cycle, l, c)
}
template <class Block>
void put_agent(Block& b, int l, const StasisState& s, const CycleState& c) {
  UNSTUCK_STASIS_FIELDS(UNSTUCK_LANE_PUT, b.stasis, l, s)
  UNSTUCK_CYCLE_FIELDS(UNSTUCK_LANE_PUT, b.cycle, l, c)
}

#undef UNSTUCK_LANE_GET
#undef UNSTUCK_LANE_PUT

}  // namespace

StasisState DetectorBank::stasis_state(std::size_t a) const {
  require(a < n_agents_, "agent", "an index below the bank's agents", static_cast<double>(a));
  StasisState s;
  CycleState c;
  with_agent(*blocks_, a, [&](const auto& b, int l) { get_agent(b, l, s, c); });
  return s;
}

CycleState DetectorBank::cycle_state(std::size_t a) const {
  require(a < n_agents_, "agent", "an index below the bank's agents", static_cast<double>(a));
  StasisState s;
  CycleState c;
  with_agent(*blocks_, a, [&](const auto& b, int l) { get_agent(b, l, s, c); });
  return c;
}

void DetectorBank::restore(std::size_t a, const StasisState& stasis, const CycleState& cycle) {
  require(a < n_agents_, "agent", "an index below the bank's agents", static_cast<double>(a));
  // The one-agent detectors' checks, on detectors of this bank's constants and sensors.
  StasisDetector(params_.stasis, n_sensors_, params_.dt).restore(stasis);
  CycleDetector(params_.cycle, n_sensors_, params_.dt).restore(cycle);
  with_agent(*blocks_, a, [&](auto& b, int l) { put_agent(b, l, stasis, cycle); });
}

void DetectorBank::reset(const bool* mask) {
  for (std::size_t a = 0; a < n_agents_; ++a) {
    if (mask && !mask[a]) continue;
    with_agent(*blocks_, a, [&](auto& b, int l) { clear_lane(b, n_sensors_, l); });
  }
}

void DetectorBank::bad_value(const double* sensors, const double* reward) const {
  for (std::size_t a = 0; a < n_agents_; ++a) {
    for (std::size_t i = 0; i < n_sensors_; ++i) {
      const double x = sensors[a * n_sensors_ + i];
      if (!std::isfinite(x))
        require(false, "sensors[" + std::to_string(a) + ", " + std::to_string(i) + "]",
                "a finite value", x);
    }
    if (!std::isfinite(reward[a]))
      require(false, "reward[" + std::to_string(a) + "]", "a finite value", reward[a]);
  }
  throw InvalidInput("sensors: invalid");  // not reached
}

void DetectorBank::observe(const double* sensors, const double* reward, double* stasis,
                           double* cyclic, double* gate) {
  const std::size_t n = n_agents_, m = n_sensors_;
  // The sample is checked before any state changes.
  if (any_not_finite(n * m, sensors) || any_not_finite(n, reward)) bad_value(sensors, reward);
  kernel_(params_, n, m, sensors, reward, *blocks_, stasis, cyclic, gate);
}

}  // namespace unstuck
