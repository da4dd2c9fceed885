// Opens a region compiled for a wider ISA with OpenCV's universal intrinsics. Define
// SENSORIMOTOR_ISA_AVX512 (else AVX2 is meant) and include this, then
// <opencv2/core/hal/intrin.hpp> and the kernel, then isa_end.inl.
//
// OpenCV enables its wide intrinsics only from its own build's CV_CPU_COMPILE_* switches, so
// the CV_<ISA> switches are set here after cvdef.h, and the intrinsic header and the kernel
// are compiled under a target pragma. The standard and OpenCV core headers are included
// first, outside the pragma, so no inline function they define is compiled for the wider ISA.
// Under the pragma the intrinsics live in cv::hal_AVX2 / cv::hal_AVX512_SKX and a kernel has
// internal linkage; the only shared inline functions left are OpenCV's scalar V_TypeTraits
// reinterpret helpers, which the kernels do not use. Nothing compiled in the region can stand
// in for a baseline symbol.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include <immintrin.h>
#include <opencv2/core.hpp>
#include <opencv2/core/cvdef.h>
#include <opencv2/core/utility.hpp>  // intrin_sse.hpp includes it: compile it here, for the baseline

#undef CV_SSE3
#undef CV_SSSE3
#undef CV_SSE4_1
#undef CV_SSE4_2
#undef CV_POPCNT
#undef CV_AVX
#undef CV_AVX2
#undef CV_FMA3
#define CV_SSE3 1
#define CV_SSSE3 1
#define CV_SSE4_1 1
#define CV_SSE4_2 1
#define CV_POPCNT 1
#define CV_AVX 1
#define CV_AVX2 1
#define CV_FMA3 1

#if defined(SENSORIMOTOR_ISA_AVX512)
#undef CV_AVX_512F
#undef CV_AVX_512CD
#undef CV_AVX_512BW
#undef CV_AVX_512DQ
#undef CV_AVX_512VL
#undef CV_AVX512_SKX
#define CV_AVX_512F 1
#define CV_AVX_512CD 1
#define CV_AVX_512BW 1
#define CV_AVX_512DQ 1
#define CV_AVX_512VL 1
#define CV_AVX512_SKX 1
#define CV_CPU_DISPATCH_MODE AVX512_SKX
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,fma,popcnt,avx512f,avx512cd,avx512bw,avx512dq,avx512vl"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,fma,popcnt,avx512f,avx512cd,avx512bw,avx512dq,avx512vl")
// GCC 12 reports the deliberately undefined source operand of its own AVX-512 shift
// intrinsics (avx512fintrin.h, _mm512_undefined_epi32) as maybe-uninitialized.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#else
#define CV_CPU_DISPATCH_MODE AVX2
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,fma,popcnt"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,fma,popcnt")
#endif
#endif
