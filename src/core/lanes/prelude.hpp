// What every file that compiles the step's templates includes before its target pragma (so that
// nothing these headers define is compiled for a wider instruction set than the machine's), and
// UNSTUCK_NATIVE_LANES where the batch's native code is compiled for AVX2 and AVX-512: GCC on
// x86-64. Clang will not pass wide vectors from a target region to the portable_math.hpp
// templates compiled outside it, so a Clang build has the portable code only (ForagerBatch
// supports() says no, and every trial takes the width-1 step).
#pragma once
#pragma GCC diagnostic ignored "-Wpsabi"  // vectors pass by value only inside one file

#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <numbers>
#include <span>
#include <type_traits>
#include <vector>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "forager_batch.hpp"
#include "lanes/types.hpp"
#include "unstuck/ctrnn.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/geometry.hpp"
#include "unstuck/portable_math.hpp"
#include "unstuck/random.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define UNSTUCK_NATIVE_LANES 1
#endif
