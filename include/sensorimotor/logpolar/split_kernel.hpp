#pragma once
/// \file
/// The row-parallel two-level split of LogPolarSegmenter (000 eq. 6–7), exposed for tests.

#include <cstdint>

namespace sensorimotor::detail {

/// Which compiled variant of the split runs: the build's baseline SIMD, or the same
/// universal-intrinsic code compiled for AVX2 or AVX-512 (x86-64, GCC or Clang), used when
/// the CPU supports it.
enum class RowSplitPath { baseline, avx2, avx512 };

/// True when `path` is compiled into this build and the running CPU supports it.
[[nodiscard]] bool row_split_available(RowSplitPath path);

/// The fastest available path (what LogPolarSegmenter uses).
[[nodiscard]] RowSplitPath fastest_row_split();

/// Rows of this many are processed together; `rows` and `stride` below are multiples of it.
inline constexpr int kRowSplitBlock = 32;

/// For rows j < rows of n values stored bin-major, v[i · stride + j] (i < n): the mean and
/// Σ (v − mean)². No argument is checked.
void row_moments(RowSplitPath path, const float* v, int n, int stride, int rows, float* mean, float* total);

/// For the same rows: the first k in [0, n − 2] maximising P_k² w_k with
/// P_k = Σ_{i≤k} v_i − (k + 1) mean (000 eq. 6–7, see two_level_split), and that maximum.
void row_best_splits(RowSplitPath path, const float* v, int n, int stride, int rows, const float* mean,
                     const float* weights, float* gain, std::int32_t* best_k);

}  // namespace sensorimotor::detail
