// The row-parallel split compiled for AVX2 (256-bit universal intrinsics), chosen at run
// time when the CPU has AVX2 (see split_kernel.cpp).
// Built with src/common/isa_begin.inl (see there).
#include "split_kernel_args.hpp"

#include "../common/isa_x86.hpp"

#if SENSORIMOTOR_HAVE_X86_ISA_PATHS

#include "../common/isa_begin.inl"

#include <opencv2/core/hal/intrin.hpp>

#include "split_kernel.inl"

namespace sensorimotor::detail {

void row_moments_avx2(const RowSplitArgs& a) { moments(a); }
void row_best_splits_avx2(const RowSplitArgs& a) { best_splits(a); }

}  // namespace sensorimotor::detail

#include "../common/isa_end.inl"

namespace sensorimotor::detail {

// Outside the target region: called before the CPU check.
bool row_split_avx2_compiled() { return true; }

}  // namespace sensorimotor::detail

#else  // no AVX2 path in this build

namespace sensorimotor::detail {

bool row_split_avx2_compiled() { return false; }

void row_moments_avx2(const RowSplitArgs& a) { row_moments_baseline(a); }
void row_best_splits_avx2(const RowSplitArgs& a) { row_best_splits_baseline(a); }

}  // namespace sensorimotor::detail

#endif
