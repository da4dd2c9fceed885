// The fused pass compiled a second time for AVX2 (256-bit universal intrinsics), chosen at
// run time when the CPU has AVX2 (see motion_kernel.cpp).
// Built with src/common/isa_begin.inl (see there).
#include "motion_pass_args.hpp"

#include "../common/isa_x86.hpp"

#if SENSORIMOTOR_HAVE_X86_ISA_PATHS

#include "../common/isa_begin.inl"

#include <opencv2/core/hal/intrin.hpp>

#include "motion_pass.inl"

namespace sensorimotor::detail {

void motion_pass_avx2(MotionPassArgs& args) { motion_pass_dispatch(args); }

}  // namespace sensorimotor::detail

#include "../common/isa_end.inl"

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
