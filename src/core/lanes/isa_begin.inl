// Opens the region compiled for UNSTUCK_LANES_ISA (lanes/isa.hpp says how a file uses it). No
// include guard: a file opens one region per copy it compiles.
#ifndef UNSTUCK_LANES_ISA
#error "define UNSTUCK_LANES_ISA before including lanes/isa_begin.inl"
#endif
#if UNSTUCK_LANES_ISA != 0 && UNSTUCK_LANES_ISA != 2 && UNSTUCK_LANES_ISA != 3
#error "UNSTUCK_LANES_ISA is 0 (portable), 2 (AVX2) or 3 (AVX-512)"
#endif
#if UNSTUCK_LANES_ISA != 0 && !defined(UNSTUCK_NATIVE_LANES)
#undef UNSTUCK_LANES_ISA
#define UNSTUCK_LANES_ISA 0
#endif
#if UNSTUCK_LANES_ISA == 2
#pragma GCC push_options
#pragma GCC target("avx2")
#elif UNSTUCK_LANES_ISA == 3
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512vl")
#endif
