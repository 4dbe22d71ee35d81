// What forager_batch_avx2.cpp and forager_batch_avx512.cpp include before their target pragma:
// every header forager_batch_lanes.inc uses (so that nothing they define is compiled for the
// wider instruction set), and UNSTUCK_BATCH_SIMD where the lanes are compiled for it (which
// forager_batch.cpp's supports() asks too).
#pragma once
#pragma GCC diagnostic ignored "-Wpsabi"  // see forager_batch_lanes.inc

#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "unstuck/forager_batch.hpp"
#include "unstuck/portable_math.hpp"
#include "unstuck/random.hpp"

// GCC on x86-64 only: Clang will not pass wide vectors from the target region to the
// portable_math.hpp templates, which are compiled outside it, so a Clang build compiles the
// lanes for the baseline instruction set, ForagerBatch::supports() says no, and every trial
// takes the scalar step (the batch still compiles and agrees with it, just slowly).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define UNSTUCK_BATCH_SIMD 1
#endif
