// The segmentation's per-pixel passes compiled a third time for AVX-512 (512-bit universal
// intrinsics, the SKX set: F, CD, BW, DQ, VL), chosen at run time when the CPU has it
// (pixel_kernels.cpp).
// Built with src/common/isa_begin.inl (see there).
#include "pixel_pass_args.hpp"

#include "../common/isa_x86.hpp"

#if SENSORIMOTOR_HAVE_X86_ISA_PATHS

#define SENSORIMOTOR_ISA_AVX512 1

#include "../common/isa_begin.inl"

#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 also reports the deliberately undefined operand of its AVX-512 min/max intrinsics
// (avx512fintrin.h, _mm512_undefined_ps) as uninitialized; popped by isa_end.inl.
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include <opencv2/core/hal/intrin.hpp>

#include "pixel_pass.inl"

namespace sensorimotor::detail {

void smooth_image_avx512(SmoothImageArgs& args) { smooth_image_dispatch(args); }
void ratio_pass_avx512(RatioArgs& args) { ratio_pass_dispatch(args); }
void em_pass_avx512(EmArgs& args) { em_pass_dispatch(args); }

}  // namespace sensorimotor::detail

#include "../common/isa_end.inl"

namespace sensorimotor::detail {

// Outside the target region: called before the CPU check.
bool segmentation_avx512_compiled() { return true; }

}  // namespace sensorimotor::detail

#else  // no AVX-512 path in this build

namespace sensorimotor::detail {

bool segmentation_avx512_compiled() { return false; }
void smooth_image_avx512(SmoothImageArgs& args) { smooth_image_baseline(args); }
void ratio_pass_avx512(RatioArgs& args) { ratio_pass_baseline(args); }
void em_pass_avx512(EmArgs& args) { em_pass_baseline(args); }

}  // namespace sensorimotor::detail

#endif
