#pragma once
/// \file
/// Small image kernels shared by several modules.

#include <sensorimotor/core/validate.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace sensorimotor {

/// Unweighted gray level of a BGR image: I_g = round((b + g + r) / 3) per pixel.
///
/// This is the gray image of 000 eq. (1) ("averaging the RGB components") and the I
/// channel of 000 §III-A, not OpenCV's luma-weighted COLOR_BGR2GRAY.
/// \param bgr   CV_8UC3, any size, any row stride.
/// \param gray  output, CV_8UC1 of the same size (reallocated only when needed).
/// \throws InvalidArgument when `bgr` is empty or not CV_8UC3.
void mean_gray(const cv::Mat& bgr, cv::Mat& gray);

/// The half-kernel g_0 … g_R of a Gaussian of σ px sampled at the integers −R … R and
/// normalised over them: g_k = exp(−(k/σ)²/2) / Σ_{|j|≤R} exp(−(j/σ)²/2), computed in double and
/// stored as float; (k/σ)² rather than k²/σ², which is NaN at k = 0 once σ² underflows (σ below
/// 1e-154). σ = 0 with R = 0 gives {1}, the identity. The caller picks R (each module states its
/// rule: ⌈3σ⌉ for the segmentation, OpenCV's 8-bit kernel size for the navigation map image).
inline std::vector<float> gaussian_taps(double sigma, int radius) {
  std::vector<double> w(static_cast<std::size_t>(radius) + 1);
  double total = 0.0;
  for (int k = 0; k <= radius; ++k) {
    const double t = sigma > 0.0 ? k / sigma : 0.0;
    w[static_cast<std::size_t>(k)] = std::exp(-0.5 * t * t);
    total += k == 0 ? w[0] : 2.0 * w[static_cast<std::size_t>(k)];
  }
  std::vector<float> taps(w.size());
  for (std::size_t k = 0; k < w.size(); ++k) taps[k] = static_cast<float>(w[k] / total);
  return taps;
}

/// The four taps of a bilinear sample of a single-channel image at (x, y) px, pixel centres at
/// integer coordinates (as cv::remap and cv::warpAffine): with (x₀, y₀) = ⌊(x, y)⌋ and
/// (f_x, f_y) = (x − x₀, y − y₀),
///   I(x, y) = (1 − f_x)(1 − f_y) I(x₀, y₀) + f_x (1 − f_y) I(x₀ + 1, y₀)
///           + (1 − f_x) f_y I(x₀, y₀ + 1) + f_x f_y I(x₀ + 1, y₀ + 1),
/// a pixel outside the image reading 0 (OpenCV's BORDER_CONSTANT with 0). An outside tap keeps
/// weight 0 and a column or row clamped into the image, so sampling never reads outside it.
struct BilinearTaps {
  int x[2] = {0, 0};  ///< x₀, x₀ + 1, clamped to [0, width − 1]
  int y[2] = {0, 0};  ///< y₀, y₀ + 1, clamped to [0, height − 1]
  float weight[4] = {0.0f, 0.0f, 0.0f, 0.0f};  ///< (x₀, y₀), (x₀ + 1, y₀), (x₀, y₀ + 1), (x₀ + 1, y₀ + 1)
};

/// The taps of (x, y) in an image of `size`; all weights 0 when no tap lies inside the image
/// (NaN included).
inline BilinearTaps bilinear_taps(cv::Size size, double x, double y) {
  BilinearTaps t;
  if (!(x > -1.0 && x < size.width && y > -1.0 && y < size.height)) return t;
  // ⌊x⌋ by truncation (std::floor is a library call on baseline x86-64): x, y ∈ (−1, 4096].
  int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  x0 -= x < x0;
  y0 -= y < y0;
  const double fx = x - x0, fy = y - y0;
  const bool in_x[2] = {x0 >= 0, x0 + 1 < size.width};
  const bool in_y[2] = {y0 >= 0, y0 + 1 < size.height};
  const double wx[2] = {1.0 - fx, fx}, wy[2] = {1.0 - fy, fy};
  for (int k = 0; k < 2; ++k) {
    t.x[k] = std::clamp(x0 + k, 0, size.width - 1);
    t.y[k] = std::clamp(y0 + k, 0, size.height - 1);
  }
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) t.weight[2 * j + i] = in_x[i] && in_y[j] ? static_cast<float>(wx[i] * wy[j]) : 0.0f;
  }
  return t;
}

/// The bilinear sample of a CV_8UC1 image through taps from bilinear_taps() for its size, in
/// [0, 255] (the float weights' rounding may sum past 1: the sample is clamped).
inline float bilinear_sample(const cv::Mat& gray, const BilinearTaps& t) {
  const std::uint8_t* r0 = gray.ptr<std::uint8_t>(t.y[0]);
  const std::uint8_t* r1 = gray.ptr<std::uint8_t>(t.y[1]);
  return std::min(255.0f, t.weight[0] * r0[t.x[0]] + t.weight[1] * r0[t.x[1]] + t.weight[2] * r1[t.x[0]] + t.weight[3] * r1[t.x[1]]);
}

/// `gray` (CV_8UC1) turned by `angle` rad about `centre` (px), counter-clockwise as displayed
/// for angle > 0 (as cv::getRotationMatrix2D counts it), into `out` (CV_8UC1 of its size,
/// reallocated only when needed): out(p) = gray(c + R (p − c)), R = [cos a  −sin a; sin a  cos a]
/// in image axes (x right, y down), bilinear (bilinear_taps), rounded to the nearest grey
/// level, 0 where the source point falls outside. The result of cv::warpAffine with
/// getRotationMatrix2D(c, a in degrees, 1), INTER_LINEAR and a constant 0 border, without its
/// 1/32 px quantisation of the source point and without its per-call buffers. `out` must not
/// be `gray`.
/// \throws InvalidArgument when `gray` is empty or not CV_8UC1, `out` shares its pixels, or
///         centre or angle is not finite (|angle| and the centre's coordinates at most 1e6).
inline void rotate_gray(const cv::Mat& gray, const cv::Point2d& centre, double angle, cv::Mat& out) {
  constexpr const char* fn = "rotate_gray";
  check::image_type(gray, CV_8UC1, fn, "gray");
  check::in_range(centre.x, -1e6, 1e6, fn, "centre.x");
  check::in_range(centre.y, -1e6, 1e6, fn, "centre.y");
  check::in_range(angle, -1e6, 1e6, fn, "angle");
  if (&out == &gray || (out.u != nullptr && out.u == gray.u)) check::fail(fn, "out", "must not share pixels with gray", "the same buffer");
  out.create(gray.size(), CV_8UC1);
  const double ca = std::cos(angle), sa = std::sin(angle);
  const double last_x = gray.cols - 1.0, last_y = gray.rows - 1.0;
  const std::size_t step = gray.step[0];
  for (int y = 0; y < gray.rows; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    const double dy = y - centre.y;
    for (int x = 0; x < gray.cols; ++x) {
      const double dx = x - centre.x;
      const double sx = centre.x + ca * dx - sa * dy, sy = centre.y + sa * dx + ca * dy;
      float v;
      if (sx >= 0.0 && sy >= 0.0 && sx < last_x && sy < last_y) {
        // All four taps inside: bilinear_taps' weights without its border cases.
        const int x0 = static_cast<int>(sx), y0 = static_cast<int>(sy);
        const float fx = static_cast<float>(sx - x0), fy = static_cast<float>(sy - y0);
        const std::uint8_t* p = gray.ptr<std::uint8_t>(y0) + x0;
        const float top = p[0] + fx * (p[1] - p[0]), bottom = p[step] + fx * (p[step + 1] - p[step]);
        v = top + fy * (bottom - top);
      } else {
        v = bilinear_sample(gray, bilinear_taps(gray.size(), sx, sy));
      }
      row[x] = static_cast<std::uint8_t>(v + 0.5f);
    }
  }
}

}  // namespace sensorimotor
