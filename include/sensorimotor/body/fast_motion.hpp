#pragma once
/// \file
/// The centre of the fast-moving part of a motion region: where BodyDefinition cuts its blob.

#include <sensorimotor/core/validate.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace sensorimotor {

/// Buffers of fast_motion_centre(), reused from call to call.
struct FastMotionScratch {
  std::vector<std::uint8_t> padded;  // (h + 2b) × (w + 2b) bytes, 0/1: the crop with its border
  std::vector<std::uint8_t> eroded;  // h × w bytes, 0/1
};

namespace detail {

/// out[i] = op(v[i], …, v[i + width − 1]) for i < n, op = min or max (an erosion or dilation
/// of a 0/1 run), by doubling: v is overwritten with op over spans of 1, 2, 4, … ≤ width, then
/// two spans that overlap cover each window. An element is `step` contiguous bytes (1: a
/// row's pixels; a row's pitch: whole rows, i.e. down the columns); each pass is one loop over
/// contiguous bytes that reads ahead of what it writes. v holds n + width − 1 elements; out
/// may be v.
template <bool Max>
inline void window_filter(std::uint8_t* v, std::ptrdiff_t step, int n, int width, std::uint8_t* out) {
  // o[k] = op(a[k], b[k]) for k < count.
  const auto pass = [](const std::uint8_t* a, const std::uint8_t* b, std::ptrdiff_t count, std::uint8_t* o) {
    for (std::ptrdiff_t k = 0; k < count; ++k) o[k] = Max ? std::max(a[k], b[k]) : std::min(a[k], b[k]);
  };
  const int len = n + width - 1;
  int span = 1;
  for (; 2 * span <= width; span *= 2) pass(v, v + span * step, (len - span) * step, v);
  pass(v, v + (width - span) * step, n * step, out);
}

}  // namespace detail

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
/// Cost: O(log b) byte operations a pixel of the crop (separable min and max filters).
/// Allocates nothing once `scratch` has held a difference image of this size and band.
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
  const int w = r.width, h = r.height, pw = w + 2 * band, ph = h + 2 * band;
  // Room for the whole image's crop at once: later calls on this image size allocate nothing.
  scratch.padded.reserve(static_cast<std::size_t>(difference.cols + 2 * band) * static_cast<std::size_t>(difference.rows + 2 * band));
  scratch.eroded.reserve(static_cast<std::size_t>(difference.cols) * static_cast<std::size_t>(difference.rows));
  scratch.padded.resize(static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph));
  scratch.eroded.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  std::uint8_t* pad = scratch.padded.data();
  std::uint8_t* eroded = scratch.eroded.data();
  // The crop at (b, b) of the padded buffer, its border `outside` (1 for the erosion, 0 for the
  // dilation); then the separable filter: down the columns (whole rows at a time), leaving row
  // y of the result in padded row y, then along each of the first h rows, into `out` (h × w).
  const auto filter = [&](auto max, std::uint8_t outside, const auto& crop_row, std::uint8_t* out) {
    constexpr bool kMax = decltype(max)::value;
    std::fill(pad, pad + static_cast<std::ptrdiff_t>(pw) * band, outside);
    for (int y = 0; y < h; ++y) {
      std::uint8_t* row = pad + static_cast<std::ptrdiff_t>(y + band) * pw;
      std::fill(row, row + band, outside);
      crop_row(y, row + band);
      std::fill(row + band + w, row + pw, outside);
    }
    std::fill(pad + static_cast<std::ptrdiff_t>(h + band) * pw, pad + static_cast<std::ptrdiff_t>(ph) * pw, outside);
    detail::window_filter<kMax>(pad, pw, h, 2 * band + 1, pad);
    for (int y = 0; y < h; ++y) {
      std::uint8_t* row = pad + static_cast<std::ptrdiff_t>(y) * pw;
      detail::window_filter<kMax>(row, 1, w, 2 * band + 1, row);
      std::copy(row, row + w, out + static_cast<std::ptrdiff_t>(y) * w);
    }
  };
  // d > threshold ⇔ d > ⌊threshold⌋ for whole d; thresholds outside [−1, 255] clamp.
  const int t = static_cast<int>(std::clamp(std::floor(threshold), -1.0, 255.0));
  // Erosion: every pixel of the clipped window moves (outside counts as moving).
  filter(std::false_type{}, 1,
         [&](int y, std::uint8_t* to) {
           const std::uint8_t* d = difference.ptr<std::uint8_t>(r.y + y) + r.x;
           for (int x = 0; x < w; ++x) to[x] = static_cast<std::uint8_t>(d[x] > t ? 1 : 0);
         },
         eroded);
  // Dilation: some pixel of the clipped window survived the erosion (outside counts as still);
  // the opening O overwrites the eroded bytes.
  filter(std::true_type{}, 0,
         [&](int y, std::uint8_t* to) { std::copy(eroded + static_cast<std::ptrdiff_t>(y) * w, eroded + static_cast<std::ptrdiff_t>(y + 1) * w, to); },
         eroded);
  // Whole-number sums (exact, so x_c is what summing in double gives).
  std::int64_t count = 0, sx = 0, sy = 0;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* o = eroded + static_cast<std::ptrdiff_t>(y) * w;
    std::int32_t row_count = 0;
    std::int64_t row_x = 0;
    // In chunks of 46 340 px, so that Σ (x − x₀) of a chunk stays below 2³¹: 32-bit lanes.
    constexpr int kChunk = 46340;
    for (int x0 = 0; x0 < w; x0 += kChunk) {
      const int x1 = w - x0 < kChunk ? w : x0 + kChunk;
      std::int32_t chunk_count = 0, chunk_x = 0;
      for (int x = x0; x < x1; ++x) {
        chunk_count += o[x];
        chunk_x += o[x] != 0 ? x - x0 : 0;
      }
      row_count += chunk_count;
      row_x += chunk_x + static_cast<std::int64_t>(x0) * chunk_count;
    }
    count += row_count;
    sx += row_x;
    sy += static_cast<std::int64_t>(row_count) * y;
  }
  if (count < min_pixels) return std::nullopt;
  return cv::Point2d(r.x + static_cast<double>(sx) / static_cast<double>(count),
                     r.y + static_cast<double>(sy) / static_cast<double>(count));
}

}  // namespace sensorimotor
