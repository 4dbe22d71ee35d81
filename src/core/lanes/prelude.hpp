// What every file that compiles the step's templates includes before it opens its instruction
// set's region (lanes/isa.hpp), so that nothing these headers define is compiled for a wider
// instruction set than the machine's. Without native code (a Clang build: lanes/isa.hpp),
// ForagerBatch::supports() says no and every trial takes the width-1 step.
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
#include "lanes/isa.hpp"
#include "lanes/types.hpp"
#include "time_steps.hpp"
#include "unstuck/ctrnn.hpp"
#include "unstuck/detectors.hpp"
#include "unstuck/forager.hpp"
#include "unstuck/geometry.hpp"
#include "unstuck/portable_math.hpp"
#include "unstuck/random.hpp"
