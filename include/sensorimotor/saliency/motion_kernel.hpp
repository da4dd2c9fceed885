#pragma once
/// \file
/// The fused per-pixel pass of MotionSaliency (000 eq. 1–2), exposed for tests and benchmarks.

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace sensorimotor::detail {

/// Which compiled variant of the fused pass runs. `baseline` is the build's own SIMD width
/// (SSE2 on x86-64, NEON on ARM, scalar elsewhere); `avx2` and `avx512` are the same
/// universal-intrinsic code compiled again for 256- and 512-bit registers (x86-64 with GCC or
/// Clang), used when the CPU supports them.
enum class SimdPath { baseline, avx2, avx512 };

/// True when `path` is compiled into this build and the running CPU supports it.
[[nodiscard]] bool simd_path_available(SimdPath path);

/// The fastest available path (what MotionSaliency uses).
[[nodiscard]] SimdPath fastest_simd_path();

/// First moments of I_f over a grid of 8×8-pixel cells, filled by motion_pass().
///
/// Cell (c, r) covers x in [8c, 8c + 8), y in [8r, 8r + 8) (clipped to the image). For each
/// cell: mass = Σ I_f, mx = Σ (x − 8c) I_f, my = Σ (y − 8r) I_f (pixel indices, exact
/// integers). Row r of each array starts at r * stride; cells with c ≥ cols are zero.
/// The totals are Σ I_f, Σ x I_f and Σ y I_f over the whole image.
struct MotionCells {
  static constexpr int kSize = 8;
  int cols = 0;
  int rows = 0;
  int stride = 0;
  std::vector<std::uint32_t> mass, mx, my;
  std::int64_t total_mass = 0;
  std::int64_t total_x = 0;
  std::int64_t total_y = 0;
};

/// Column accumulators reused from frame to frame.
struct MotionScratch {
  int width = 0;
  std::vector<std::uint16_t> sum, cum;
};

/// One pass over `bgr`: I_g = round((b + g + r) / 3) into `gray`, I_f = |I_g − gray_prev|
/// with values ≤ noise_floor set to 0 into `diff`, and the cell moments. `gray` and `diff`
/// are (re)allocated only when their size or type differs; `gray` must not alias `gray_prev`.
/// \throws InvalidArgument on an empty or non-CV_8UC3 `bgr`, a `gray_prev` that is not
/// CV_8UC1 of the same size, a noise_floor outside [0, 254], or an unavailable path.
void motion_pass(SimdPath path, const cv::Mat& bgr, const cv::Mat& gray_prev, cv::Mat& gray, cv::Mat& diff,
                 int noise_floor, MotionCells& cells, MotionScratch& scratch);

}  // namespace sensorimotor::detail
