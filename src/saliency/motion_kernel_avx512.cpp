// The fused pass compiled a third time for AVX-512 (512-bit universal intrinsics, the
// SKX set: F, CD, BW, DQ, VL), chosen at run time when the CPU has it (see motion_kernel.cpp).
//
// Built like motion_kernel_avx2.cpp: the CV_<ISA> switches are set after cvdef.h, the
// intrinsic header and the pass are compiled under a target pragma, the standard and OpenCV
// core headers are included before it; the intrinsics live in cv::hal_AVX512_SKX and the
// pass has internal linkage.
#include "motion_pass_args.hpp"

#if (defined(__x86_64__) || defined(_M_X64)) && (defined(__GNUC__) || defined(__clang__))
#define SENSORIMOTOR_HAVE_AVX512_PATH 1
#else
#define SENSORIMOTOR_HAVE_AVX512_PATH 0
#endif

#if SENSORIMOTOR_HAVE_AVX512_PATH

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

#include <opencv2/core/hal/intrin.hpp>

#include "motion_pass.inl"

namespace sensorimotor::detail {

void motion_pass_avx512(MotionPassArgs& args) { motion_pass_dispatch(args); }

}  // namespace sensorimotor::detail

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC diagnostic pop
#pragma GCC pop_options
#endif

namespace sensorimotor::detail {

// Outside the target region: called before the CPU check.
bool motion_pass_avx512_compiled() { return true; }

}  // namespace sensorimotor::detail

#else  // no AVX-512 path in this build

namespace sensorimotor::detail {

bool motion_pass_avx512_compiled() { return false; }

void motion_pass_avx512(MotionPassArgs& args) { motion_pass_baseline(args); }

}  // namespace sensorimotor::detail

#endif
