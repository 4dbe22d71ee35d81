// Closes the region lanes/isa_begin.inl opened.
#if UNSTUCK_LANES_ISA != 0
#pragma GCC pop_options
#endif
#undef UNSTUCK_LANES_ISA
