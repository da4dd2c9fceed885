#include "split_kernel_args.hpp"

#include <sensorimotor/logpolar/split_kernel.hpp>

#include <opencv2/core/utility.hpp>

namespace sensorimotor::detail {

bool row_split_available(RowSplitPath path) {
  switch (path) {
    case RowSplitPath::baseline:
      return true;
    case RowSplitPath::avx2:
      return row_split_avx2_compiled() && cv::checkHardwareSupport(CV_CPU_AVX2);
    case RowSplitPath::avx512:
      return row_split_avx512_compiled() && cv::checkHardwareSupport(CV_CPU_AVX512_SKX);
  }
  return false;
}

RowSplitPath fastest_row_split() {
  for (const RowSplitPath path : {RowSplitPath::avx512, RowSplitPath::avx2}) {
    if (row_split_available(path)) return path;
  }
  return RowSplitPath::baseline;
}

void row_moments(RowSplitPath path, const float* v, int n, int stride, int rows, float* mean, float* total) {
  RowSplitArgs a{v, n, stride, rows, nullptr, nullptr, mean, total, nullptr, nullptr};
  switch (path) {
    case RowSplitPath::avx512:
      row_moments_avx512(a);
      break;
    case RowSplitPath::avx2:
      row_moments_avx2(a);
      break;
    case RowSplitPath::baseline:
      row_moments_baseline(a);
      break;
  }
}

void row_best_splits(RowSplitPath path, const float* v, int n, int stride, int rows, const float* mean,
                     const float* weights, float* gain, std::int32_t* best_k) {
  RowSplitArgs a{v, n, stride, rows, mean, weights, nullptr, nullptr, gain, best_k};
  switch (path) {
    case RowSplitPath::avx512:
      row_best_splits_avx512(a);
      break;
    case RowSplitPath::avx2:
      row_best_splits_avx2(a);
      break;
    case RowSplitPath::baseline:
      row_best_splits_baseline(a);
      break;
  }
}

}  // namespace sensorimotor::detail
