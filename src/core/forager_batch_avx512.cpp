// ForagerBatch<8>::step() in 512-bit AVX-512 vectors (F for the arithmetic, DQ for the 64-bit
// integer conversions and mask moves, VL for the narrower forms the compiler mixes in; no FMA
// contraction: -ffp-contract is off for the whole build).
#define UNSTUCK_BATCH_LANES 8
#include "forager_batch_target.hpp"
#if defined(UNSTUCK_BATCH_SIMD)
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512vl")
#endif
#include "forager_batch_lanes.inc"
#if defined(UNSTUCK_BATCH_SIMD)
#pragma GCC pop_options
#endif
