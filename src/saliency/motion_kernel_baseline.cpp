// The fused pass compiled for the build's baseline instruction set.
#include "motion_pass_args.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <algorithm>
#include <cstdint>

#include "motion_pass.inl"

namespace sensorimotor::detail {

void motion_pass_baseline(MotionPassArgs& args) { motion_pass_dispatch(args); }

}  // namespace sensorimotor::detail
