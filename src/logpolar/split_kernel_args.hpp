#pragma once
// Interface between split_kernel.cpp and the per-ISA translation units.

#include <cstdint>

namespace sensorimotor::detail {

struct RowSplitArgs {
  const float* v;
  int n;
  int stride;
  int rows;
  const float* mean;     // in for best_splits
  const float* weights;  // in for best_splits
  float* mean_out;       // out for moments
  float* total;          // out for moments
  float* gain;           // out for best_splits
  std::int32_t* best_k;  // out for best_splits
};

void row_moments_baseline(const RowSplitArgs& a);
void row_best_splits_baseline(const RowSplitArgs& a);
bool row_split_avx2_compiled();
void row_moments_avx2(const RowSplitArgs& a);
void row_best_splits_avx2(const RowSplitArgs& a);
bool row_split_avx512_compiled();
void row_moments_avx512(const RowSplitArgs& a);
void row_best_splits_avx512(const RowSplitArgs& a);

}  // namespace sensorimotor::detail
