#pragma once
// Whether this build can compile the AVX2 / AVX-512 variants of a kernel (x86-64 with GCC or
// clang, which accept target pragmas). The variants are chosen at run time by CPU checks.
#if (defined(__x86_64__) || defined(_M_X64)) && (defined(__GNUC__) || defined(__clang__))
#define SENSORIMOTOR_HAVE_X86_ISA_PATHS 1
#else
#define SENSORIMOTOR_HAVE_X86_ISA_PATHS 0
#endif
