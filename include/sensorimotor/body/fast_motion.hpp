#pragma once
/// \file
/// The centre of the fast-moving part of a motion region: where BodyDefinition cuts its blob.

#include <sensorimotor/core/validate.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>

namespace sensorimotor {

/// Buffers of fast_motion_centre(), reused from call to call (frame-sized once created).
struct FastMotionScratch {
  cv::Mat mask, eroded;  // CV_8UC1, 0/1
  cv::Mat sum;           // CV_32SC1, (rows + 1) × (cols + 1) box sums
};

/// The centre of mass of the fast-moving pixels of `roi` (beyond 000 §III-A).
///
/// A pixel moves when its frame difference I_f (eq. 1) exceeds `threshold`; the moving mask
/// M of the region is opened by the square S of side 2b + 1, b = `band`:
///   O = (M ⊖ S) ⊕ S,   x_c = Σ_{x ∈ O} x / |O|   (px, x right, y down, whole-image coordinates)
/// so that only bands of difference at least 2b + 1 px wide are left: the edges of something
/// that moved at least 2b + 1 px since the previous frame. An arm moving at 1 rad/s leaves
/// bands of 5–15 px at 30 Hz, a person walking behind it 1–4 px; a region that merges the two
/// has its centre of mass between them, its fast part on the arm. Outside `roi` (clipped to the
/// image) counts as moving for the erosion and as still for the dilation (OpenCV's default
/// border of morphologyEx), so the result equals cv::morphologyEx(MORPH_OPEN) + cv::moments
/// on the crop.
/// \returns x_c, or nothing when fewer than `min_pixels` pixels are left (or `roi` misses the
/// image).
/// \throws InvalidArgument on an empty or non-CV_8UC1 `difference`, a band outside [1, 100],
/// a non-finite threshold or min_pixels < 1.
/// Allocates nothing once `scratch` has held a difference image of this size.
inline std::optional<cv::Point2d> fast_motion_centre(const cv::Mat& difference, cv::Rect roi, double threshold, int band,
                                                     FastMotionScratch& scratch, int min_pixels = 20) {
  constexpr const char* f = "fast_motion_centre";
  check::image_type(difference, CV_8UC1, f, "difference");
  if (band < 1 || band > 100) check::fail(f, "band", "must be in [1, 100]", std::to_string(band));
  check::finite(threshold, f, "threshold");
  check::at_least(min_pixels, 1, f, "min_pixels");
  // roi ∩ image in 64 bits (roi.x + roi.width may leave int).
  const long long left = std::max<long long>(0, roi.x), top = std::max<long long>(0, roi.y);
  const long long right = std::min<long long>(difference.cols, static_cast<long long>(roi.x) + roi.width);
  const long long bottom = std::min<long long>(difference.rows, static_cast<long long>(roi.y) + roi.height);
  if (right <= left || bottom <= top) return std::nullopt;
  const cv::Rect r(static_cast<int>(left), static_cast<int>(top), static_cast<int>(right - left), static_cast<int>(bottom - top));
  scratch.mask.create(difference.size(), CV_8UC1);
  scratch.eroded.create(difference.size(), CV_8UC1);
  scratch.sum.create(difference.rows + 1, difference.cols + 1, CV_32SC1);
  const int w = r.width, h = r.height;
  const auto sum_at = [&scratch](int y, int x) -> std::int32_t& { return scratch.sum.ptr<std::int32_t>(y)[x]; };
  // Box sums of a 0/1 crop (src(y, x) for y < h, x < w) into sum(0..h, 0..w).
  const auto integrate = [&](const cv::Mat& src) {
    for (int x = 0; x <= w; ++x) sum_at(0, x) = 0;
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* s = src.ptr<std::uint8_t>(y);
      std::int32_t* above = scratch.sum.ptr<std::int32_t>(y);
      std::int32_t* row = scratch.sum.ptr<std::int32_t>(y + 1);
      std::int32_t run = 0;
      row[0] = 0;
      for (int x = 0; x < w; ++x) {
        run += s[x];
        row[x + 1] = above[x + 1] + run;
      }
    }
  };
  // Count of the window of radius b about (y, x), clipped to the crop, and the clipped area.
  const auto window = [&](int y, int x, int& area) {
    const int y0 = y - band < 0 ? 0 : y - band, y1 = y + band + 1 > h ? h : y + band + 1;
    const int x0 = x - band < 0 ? 0 : x - band, x1 = x + band + 1 > w ? w : x + band + 1;
    area = (y1 - y0) * (x1 - x0);
    return sum_at(y1, x1) - sum_at(y0, x1) - sum_at(y1, x0) + sum_at(y0, x0);
  };

  cv::Mat mask = scratch.mask(cv::Rect(0, 0, w, h)), eroded = scratch.eroded(cv::Rect(0, 0, w, h));
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* d = difference.ptr<std::uint8_t>(r.y + y) + r.x;
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) m[x] = d[x] > threshold ? 1 : 0;
  }
  integrate(mask);  // erosion: every pixel of the clipped window moves
  for (int y = 0; y < h; ++y) {
    std::uint8_t* e = eroded.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      int area = 0;
      e[x] = window(y, x, area) == area ? 1 : 0;
    }
  }
  integrate(eroded);  // dilation: some pixel of the clipped window survived the erosion
  double count = 0.0, sx = 0.0, sy = 0.0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int area = 0;
      if (window(y, x, area) > 0) {
        count += 1.0;
        sx += x;
        sy += y;
      }
    }
  }
  if (count < min_pixels) return std::nullopt;
  return cv::Point2d(r.x + sx / count, r.y + sy / count);
}

}  // namespace sensorimotor
