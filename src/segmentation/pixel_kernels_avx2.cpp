// The segmentation's per-pixel passes compiled a second time for AVX2 + FMA (256-bit
// universal intrinsics), chosen at run time when the CPU has them (pixel_kernels.cpp).
// Built with src/common/isa_begin.inl (see there).
#include "pixel_pass_args.hpp"

#include "../common/isa_x86.hpp"

#if SENSORIMOTOR_HAVE_X86_ISA_PATHS

#include "../common/isa_begin.inl"

#include <opencv2/core/hal/intrin.hpp>

#include "pixel_pass.inl"

namespace sensorimotor::detail {

void smooth_image_avx2(SmoothImageArgs& args) { smooth_image_dispatch(args); }
void ratio_pass_avx2(RatioArgs& args) { ratio_pass_dispatch(args); }
void em_pass_avx2(EmArgs& args) { em_pass_dispatch(args); }

}  // namespace sensorimotor::detail

#include "../common/isa_end.inl"

namespace sensorimotor::detail {

// Outside the target region: called before the CPU check.
bool segmentation_avx2_compiled() { return true; }

}  // namespace sensorimotor::detail

#else  // no AVX2 path in this build

namespace sensorimotor::detail {

bool segmentation_avx2_compiled() { return false; }
void smooth_image_avx2(SmoothImageArgs& args) { smooth_image_baseline(args); }
void ratio_pass_avx2(RatioArgs& args) { ratio_pass_baseline(args); }
void em_pass_avx2(EmArgs& args) { em_pass_baseline(args); }

}  // namespace sensorimotor::detail

#endif
