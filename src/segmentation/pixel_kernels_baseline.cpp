// The segmentation's per-pixel passes compiled for the build's baseline instruction set.
#include "pixel_pass_args.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <cstddef>
#include <cstdint>

#include "pixel_pass.inl"

namespace sensorimotor::detail {

void smooth_image_baseline(SmoothImageArgs& args) { smooth_image_dispatch(args); }
void ratio_pass_baseline(RatioArgs& args) { ratio_pass_dispatch(args); }
void em_pass_baseline(EmArgs& args) { em_pass_dispatch(args); }

}  // namespace sensorimotor::detail
