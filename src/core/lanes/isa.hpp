// The instruction sets the lane code is compiled for, for the forager's step (step_*.cpp) and
// DetectorBank (detector_bank.cpp) alike, and whether this CPU runs them. Nothing here names the
// forager, so the detectors library builds from it.
//
// A file compiles the lane templates for one instruction set in one way, whatever it compiles:
//
//   #define UNSTUCK_LANES_ISA 2          // 0 portable, 2 AVX2, 3 AVX-512 F/DQ/VL
//   #include "lanes/isa_begin.inl"      // the target pragma (none for 0)
//   namespace unstuck::lanes_avx2 {     // a namespace per copy keeps the copies apart
//   #include "lanes/ops.inl"            // ops.inl first, then the kernels the file needs
//   ...                                 // and the file's entry point, compiled for the target
//   }
//   #include "lanes/isa_end.inl"        // pops the pragma, undefines UNSTUCK_LANES_ISA
//
// Where there is no native code (UNSTUCK_NATIVE_LANES undefined), isa_begin.inl compiles 2 and 3
// as 0, so every file builds on every compiler and cpu_runs() says no.
#pragma once

// GCC on x86-64. Clang will not pass wide vectors from a target region to the portable_math.hpp
// templates compiled outside it, so a Clang build has the portable code only.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define UNSTUCK_NATIVE_LANES 1
#endif

namespace unstuck::lanes_isa {

/// Whether this CPU runs the native code of instruction set `isa` (2 AVX2, 3 AVX-512 F/DQ/VL):
/// always false without native code. Asked of the CPU once per set.
inline bool cpu_runs(int isa) {
#if defined(UNSTUCK_NATIVE_LANES)
  static const bool avx2 = __builtin_cpu_supports("avx2") != 0;
  static const bool avx512 = __builtin_cpu_supports("avx512f") != 0 &&
                             __builtin_cpu_supports("avx512dq") != 0 &&
                             __builtin_cpu_supports("avx512vl") != 0;
  return isa == 2 ? avx2 : isa == 3 ? avx512 : false;
#else
  (void)isa;
  return false;
#endif
}

}  // namespace unstuck::lanes_isa
