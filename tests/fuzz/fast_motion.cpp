// Fuzz target: sensorimotor::fast_motion_centre (body/fast_motion.hpp), BodyDefinition's cut
// point.
//
// Any image (type, size), any box (partly or wholly outside, empty, negative, up to INT_MAX), any threshold
// (NaN, ±Inf), band and min_pixels, two calls through one scratch with images of other sizes.
// Contract: InvalidArgument exactly on an empty or non-CV_8UC1 image, a band outside [1, 100],
// a non-finite threshold or min_pixels < 1; otherwise the answer of a brute-force opening
// (every window of side 2b + 1 clipped to the crop: erosion = all moving, dilation = any
// eroded) and centre of mass, or nothing when fewer than min_pixels pixels are left; the
// answer inside the clipped box.

#include "fuzz_support.hpp"

#include <sensorimotor/body/fast_motion.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace fz = sensorimotor::fuzz;

namespace {

cv::Rect clip(cv::Rect roi, cv::Size image) {
  const long long x0 = std::max(0LL, static_cast<long long>(roi.x)), y0 = std::max(0LL, static_cast<long long>(roi.y));
  const long long x1 = std::min(static_cast<long long>(image.width), static_cast<long long>(roi.x) + roi.width);
  const long long y1 = std::min(static_cast<long long>(image.height), static_cast<long long>(roi.y) + roi.height);
  if (x1 <= x0 || y1 <= y0) return {};
  return {static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0), static_cast<int>(y1 - y0)};
}

std::optional<cv::Point2d> brute_force(const cv::Mat& d, cv::Rect roi, double threshold, int band, int min_pixels) {
  const cv::Rect r = clip(roi, d.size());
  if (r.empty()) return std::nullopt;
  const int w = r.width, h = r.height;
  std::vector<int> moving(static_cast<std::size_t>(w) * h), eroded(moving.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) moving[static_cast<std::size_t>(y) * w + x] = d.at<std::uint8_t>(r.y + y, r.x + x) > threshold;
  const auto each_window = [&](int y, int x, auto&& visit) {
    for (int v = std::max(0, y - band); v <= std::min(h - 1, y + band); ++v)
      for (int u = std::max(0, x - band); u <= std::min(w - 1, x + band); ++u) visit(static_cast<std::size_t>(v) * w + u);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool all = true;
      each_window(y, x, [&](std::size_t i) { all = all && moving[i] != 0; });
      eroded[static_cast<std::size_t>(y) * w + x] = all;
    }
  double n = 0.0, sx = 0.0, sy = 0.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool any = false;
      each_window(y, x, [&](std::size_t i) { any = any || eroded[i] != 0; });
      if (any) {
        n += 1.0;
        sx += x;
        sy += y;
      }
    }
  if (n < min_pixels) return std::nullopt;
  return cv::Point2d(r.x + sx / n, r.y + sy / n);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  sensorimotor::FastMotionScratch scratch;
  for (int call = 0; call < 2; ++call) {
    const int type = in.image_type(CV_8UC1);
    const cv::Size image_size(in.integer(0, 48), in.integer(0, 40));
    const cv::Mat difference = in.image(type, image_size);
    const int big = std::numeric_limits<int>::max();
    const cv::Rect roi(in.integer(-big, big), in.integer(-big, big), in.integer(-big, big), in.integer(-big, big));
    const double threshold = in.number(-10.0, 300.0);
    const int band = in.integer(-2, 12);
    const int min_pixels = in.integer(-1, 60);
    const bool valid = !difference.empty() && difference.type() == CV_8UC1 && band >= 1 && band <= 100 &&
                       std::isfinite(threshold) && min_pixels >= 1;
    std::optional<cv::Point2d> ours;
    const bool ok = fz::attempt([&] { ours = sensorimotor::fast_motion_centre(difference, roi, threshold, band, scratch, min_pixels); },
                                {"fast_motion_centre"});
    fz::require(ok == valid, "fast_motion_centre throws exactly on a bad image, band, threshold or min_pixels");
    if (!ok) continue;
    const std::optional<cv::Point2d> theirs = brute_force(difference, roi, threshold, band, min_pixels);
    fz::require(ours.has_value() == theirs.has_value(), "an answer exactly when the brute-force opening leaves min_pixels");
    if (!ours) continue;
    fz::require(fz::near(ours->x, theirs->x, 1e-9) && fz::near(ours->y, theirs->y, 1e-9),
                "the centre equals the brute-force opening's centre of mass");
    const cv::Rect r = clip(roi, difference.size());
    fz::require(ours->x >= r.x && ours->y >= r.y && ours->x <= r.x + r.width - 1 && ours->y <= r.y + r.height - 1,
                "the centre lies inside the clipped box");
  }
  return 0;
}
