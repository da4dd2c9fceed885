#pragma once
/// \file
/// The image distance of topological mapping and navigation (003 §4): the per-pixel normalised
/// sum of squared differences, optionally with the mean difference removed.

#include <sensorimotor/core/validate.hpp>

#include <opencv2/core.hpp>

#include <cstdint>

namespace sensorimotor::topomap {

/// Σ (a − b) and Σ (a − b)² of two CV_8UC1 images of equal size, exact (integers).
struct SsdSums {
  std::int64_t sum = 0;
  std::int64_t sum_sq = 0;
  std::int64_t pixels = 0;
};

/// The exact sums of the pixel differences of two CV_8UC1 images of equal size. Rows are summed
/// in 32-bit integers (at most 255² · 33 000 per row) so the inner loop vectorises.
/// \throws InvalidArgument when either image is empty or not CV_8UC1, the sizes differ, or a row
///         is wider than 33 000 px.
inline SsdSums ssd_sums(const cv::Mat& a, const cv::Mat& b) {
  constexpr const char* fn = "topomap::ssd";
  check::image_type(a, CV_8UC1, fn, "a");
  check::image_type_size(b, CV_8UC1, a.size(), fn, "b");
  if (a.cols > 33000) check::fail(fn, "a", "must be at most 33000 px wide", std::to_string(a.cols) + " px");
  SsdSums s;
  const int cols = a.cols;
  for (int y = 0; y < a.rows; ++y) {
    const std::uint8_t* pa = a.ptr<std::uint8_t>(y);
    const std::uint8_t* pb = b.ptr<std::uint8_t>(y);
    std::int32_t row_sum = 0, row_sq = 0;
    for (int x = 0; x < cols; ++x) {
      const std::int32_t d = static_cast<std::int32_t>(pa[x]) - static_cast<std::int32_t>(pb[x]);
      row_sum += d;
      row_sq += d * d;
    }
    s.sum += row_sum;
    s.sum_sq += row_sq;
  }
  s.pixels = static_cast<std::int64_t>(a.rows) * cols;
  return s;
}

/// The normalised SSD of two grey images: (1/N) Σ (a − b)² / 255² ∈ [0, 1]; with
/// `remove_mean`, (1/N) Σ ((a − b) − mean(a − b))² / 255², which ignores a uniform change of
/// brightness between the two (lighting). 0 for equal images.
/// \throws InvalidArgument as ssd_sums().
[[nodiscard]] inline double ssd(const cv::Mat& a, const cv::Mat& b, bool remove_mean = false) {
  const SsdSums s = ssd_sums(a, b);
  const double n = static_cast<double>(s.pixels);
  double sq = static_cast<double>(s.sum_sq);
  if (remove_mean) {
    const double m = static_cast<double>(s.sum);
    sq -= m * m / n;
    if (sq < 0.0) sq = 0.0;
  }
  return sq / (n * 255.0 * 255.0);
}

}  // namespace sensorimotor::topomap
