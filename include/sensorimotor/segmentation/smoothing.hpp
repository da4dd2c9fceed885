#pragma once
/// \file
/// The Gaussian smoothing applied to every image before the background and hand models see it
/// (001 §III: "it is essential to smooth the images significantly").

#include <opencv2/core.hpp>

namespace sensorimotor {

/// Largest smoothing σ, px (a kernel of 2 · ceil(3σ) + 1 = 49 taps).
inline constexpr double kMaxSmoothingSigma = 8.0;

/// Smooths a BGR image with a separable Gaussian of standard deviation `sigma` px, truncated
/// at radius r = ceil(3σ) and normalised (taps w_k ∝ exp(−k² / 2σ²), |k| <= r), borders
/// replicated (OpenCV's BORDER_REPLICATE), horizontal pass first. The result keeps the
/// fraction: CV_32FC3, grey levels in [0, 255], the size of `bgr`. σ = 0 converts only.
///
/// This is the exact smoothing (same taps, same order of operations) that BackgroundModel and
/// SnapshotSegmenter apply, so hand colour samples for ColorGmm::fit should be taken from its
/// output. `out` is reallocated only when its size or type differs.
/// \throws InvalidArgument when bgr is empty or not CV_8UC3, sigma is outside
///         [0, kMaxSmoothingSigma], or out shares pixels with bgr.
void smooth_bgr(const cv::Mat& bgr, double sigma, cv::Mat& out);

namespace detail {

/// Which compiled variant of the segmentation's per-pixel passes runs: the build's baseline
/// (SSE2 on x86-64, NEON on ARM, scalar elsewhere), or the same universal-intrinsic code
/// compiled for 256-bit (AVX2 + FMA) or 512-bit (AVX-512 SKX) registers.
enum class SegmentationSimd { baseline, avx2, avx512 };

/// True when `path` is compiled into this build and the running CPU supports it.
[[nodiscard]] bool segmentation_simd_available(SegmentationSimd path);

/// The fastest available path (the default of SnapshotSegmenter and smooth_bgr).
[[nodiscard]] SegmentationSimd fastest_segmentation_simd();

/// smooth_bgr on a chosen path (tests compare the paths).
/// \throws InvalidArgument as smooth_bgr, or when the path is not available.
void smooth_bgr(SegmentationSimd path, const cv::Mat& bgr, double sigma, cv::Mat& out);

}  // namespace detail
}  // namespace sensorimotor
