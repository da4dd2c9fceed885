// The fused pass compiled a second time for AVX2 (256-bit universal intrinsics), chosen at
// run time when the CPU has AVX2 (see motion_kernel.cpp).
//
// OpenCV enables its wide intrinsics only from its own build's CV_CPU_COMPILE_* switches, so
// this file sets the CV_<ISA> switches itself after cvdef.h and compiles the intrinsic
// header and the pass under a target pragma. The standard and OpenCV core headers are
// included first, outside the pragma, so no inline function they define is compiled for
// AVX2. Under the pragma, the intrinsics live in cv::hal_AVX2 and the pass has internal
// linkage; the only shared inline functions left are OpenCV's scalar V_TypeTraits
// reinterpret helpers, which this pass does not use. Nothing compiled here can stand in for
// a baseline symbol.
#include "motion_pass_args.hpp"

#if (defined(__x86_64__) || defined(_M_X64)) && (defined(__GNUC__) || defined(__clang__))
#define SENSORIMOTOR_HAVE_AVX2_PATH 1
#else
#define SENSORIMOTOR_HAVE_AVX2_PATH 0
#endif

#if SENSORIMOTOR_HAVE_AVX2_PATH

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
#define CV_CPU_DISPATCH_MODE AVX2

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,fma,popcnt"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,fma,popcnt")
#endif

#include <opencv2/core/hal/intrin.hpp>

#include "motion_pass.inl"

namespace sensorimotor::detail {

void motion_pass_avx2(MotionPassArgs& args) { motion_pass_dispatch(args); }

}  // namespace sensorimotor::detail

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

namespace sensorimotor::detail {

// Outside the target region: called before the CPU check.
bool motion_pass_avx2_compiled() { return true; }

}  // namespace sensorimotor::detail

#else  // no AVX2 path in this build

namespace sensorimotor::detail {

bool motion_pass_avx2_compiled() { return false; }

void motion_pass_avx2(MotionPassArgs& args) { motion_pass_baseline(args); }

}  // namespace sensorimotor::detail

#endif
