// Closes the region opened by isa_begin.inl.
#if defined(__clang__)
#pragma clang attribute pop
#else
#if defined(SENSORIMOTOR_ISA_AVX512)
#pragma GCC diagnostic pop
#endif
#pragma GCC pop_options
#endif
