// The row-parallel split compiled for the build's baseline instruction set.
#include "split_kernel_args.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <cstdint>

#include "split_kernel.inl"

namespace sensorimotor::detail {

void row_moments_baseline(const RowSplitArgs& a) { moments(a); }
void row_best_splits_baseline(const RowSplitArgs& a) { best_splits(a); }

}  // namespace sensorimotor::detail
