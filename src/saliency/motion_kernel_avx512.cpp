// The fused pass compiled a third time for AVX-512 (512-bit universal intrinsics, the
// SKX set: F, CD, BW, DQ, VL), chosen at run time when the CPU has it (see motion_kernel.cpp).
// Built with src/common/isa_begin.inl (see there).
#include "motion_pass_args.hpp"

#include "../common/isa_x86.hpp"

#if SENSORIMOTOR_HAVE_X86_ISA_PATHS

#define SENSORIMOTOR_ISA_AVX512 1

#include "../common/isa_begin.inl"

#include <opencv2/core/hal/intrin.hpp>

#include "motion_pass.inl"

namespace sensorimotor::detail {

void motion_pass_avx512(MotionPassArgs& args) { motion_pass_dispatch(args); }

}  // namespace sensorimotor::detail

#include "../common/isa_end.inl"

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
