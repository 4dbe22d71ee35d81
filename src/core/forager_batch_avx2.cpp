// ForagerBatch<4>::step() in 256-bit AVX2 vectors. AVX2 has no FMA (a separate extension, never
// enabled here), so the operations stay the scalar step's. Without AVX the compiler would split
// every vector into halves through memory, which is slower than the scalar step.
#define UNSTUCK_BATCH_LANES 4
#include "forager_batch_target.hpp"
#if defined(UNSTUCK_BATCH_SIMD)
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
#include "forager_batch_lanes.inc"
#if defined(UNSTUCK_BATCH_SIMD)
#pragma GCC pop_options
#endif
