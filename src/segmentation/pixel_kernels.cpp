// Run-time choice of the segmentation's compiled passes, the smoothing taps and smooth_bgr.
#include "kernels.hpp"

#include <sensorimotor/core/image.hpp>
#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/segmentation/smoothing.hpp>

#include <opencv2/core/utility.hpp>

#include <cmath>
#include <string>

namespace sensorimotor {
namespace detail {

bool segmentation_simd_available(SegmentationSimd path) {
  switch (path) {
    case SegmentationSimd::baseline:
      return true;
    case SegmentationSimd::avx2:
      return segmentation_avx2_compiled() && cv::checkHardwareSupport(CV_CPU_AVX2) && cv::checkHardwareSupport(CV_CPU_FMA3);
    case SegmentationSimd::avx512:
      return segmentation_avx512_compiled() && cv::checkHardwareSupport(CV_CPU_AVX512_SKX);
  }
  return false;
}

SegmentationSimd fastest_segmentation_simd() {
  for (const SegmentationSimd path : {SegmentationSimd::avx512, SegmentationSimd::avx2}) {
    if (segmentation_simd_available(path)) return path;
  }
  return SegmentationSimd::baseline;
}

std::vector<float> gaussian_taps(double sigma) {
  return sensorimotor::gaussian_taps(sigma, sigma > 0.0 ? static_cast<int>(std::ceil(3.0 * sigma)) : 0);
}

int plane_stride(int width) { return (width + kPlaneAlign - 1) / kPlaneAlign * kPlaneAlign; }

std::size_t smoothing_scratch_floats(int stride, int radius) {
  const std::size_t s = static_cast<std::size_t>(stride);
  const std::size_t r = static_cast<std::size_t>(radius);
  return (2 * r + 1) * 3 * s + 3 * (s + 2 * r + kPlaneAlign) + 3 * s;
}

void bind_smoothing_scratch(SmoothArgs& s, float* scratch) {
  const std::size_t stride = static_cast<std::size_t>(s.stride);
  const std::size_t r = static_cast<std::size_t>(s.radius);
  s.ring = scratch;
  s.padded = s.ring + (2 * r + 1) * 3 * stride;
  s.out_row = s.padded + 3 * (stride + 2 * r + kPlaneAlign);
}

void check_smoothing(SegmentationSimd path, double sigma, const char* function) {
  check::in_range(sigma, 0.0, kMaxSmoothingSigma, function, "sigma");
  if (!segmentation_simd_available(path)) {
    check::fail(function, "path", "must be available on this CPU", path == SegmentationSimd::avx2 ? "avx2" : "avx512");
  }
}

void run_smooth_image(SegmentationSimd path, SmoothImageArgs& args) {
  switch (path) {
    case SegmentationSimd::avx512:
      smooth_image_avx512(args);
      return;
    case SegmentationSimd::avx2:
      smooth_image_avx2(args);
      return;
    case SegmentationSimd::baseline:
      smooth_image_baseline(args);
      return;
  }
}

void run_ratio_pass(SegmentationSimd path, RatioArgs& args) {
  switch (path) {
    case SegmentationSimd::avx512:
      ratio_pass_avx512(args);
      return;
    case SegmentationSimd::avx2:
      ratio_pass_avx2(args);
      return;
    case SegmentationSimd::baseline:
      ratio_pass_baseline(args);
      return;
  }
}

void run_em_pass(SegmentationSimd path, EmArgs& args) {
  switch (path) {
    case SegmentationSimd::avx512:
      em_pass_avx512(args);
      return;
    case SegmentationSimd::avx2:
      em_pass_avx2(args);
      return;
    case SegmentationSimd::baseline:
      em_pass_baseline(args);
      return;
  }
}

void smooth_into(SegmentationSimd path, const cv::Mat& bgr, const std::vector<float>& taps, cv::Mat& scratch,
                 cv::Mat& out) {
  SmoothImageArgs args;
  args.smooth.bgr = bgr.data;
  args.smooth.bgr_step = bgr.step[0];
  args.smooth.width = bgr.cols;
  args.smooth.height = bgr.rows;
  args.smooth.stride = plane_stride(bgr.cols);
  args.smooth.taps = taps.data();
  args.smooth.radius = static_cast<int>(taps.size()) - 1;
  const std::size_t floats = smoothing_scratch_floats(args.smooth.stride, args.smooth.radius);
  if (scratch.type() != CV_32F || scratch.total() < floats || !scratch.isContinuous()) {
    scratch.create(1, static_cast<int>(floats), CV_32F);
  }
  bind_smoothing_scratch(args.smooth, scratch.ptr<float>());
  out.create(bgr.size(), CV_32FC3);
  args.out = out.ptr<float>();
  args.out_step = out.step[0];
  run_smooth_image(path, args);
}

void smooth_bgr(SegmentationSimd path, const cv::Mat& bgr, double sigma, cv::Mat& out) {
  constexpr const char* fn = "smooth_bgr";
  check::image_type(bgr, CV_8UC3, fn, "bgr");
  check_smoothing(path, sigma, fn);
  if (&out == &bgr || (out.u != nullptr && out.u == bgr.u)) {
    check::fail(fn, "out", "must not share pixels with bgr", "the same buffer");
  }
  cv::Mat scratch;
  smooth_into(path, bgr, gaussian_taps(sigma), scratch, out);
}

}  // namespace detail

void smooth_bgr(const cv::Mat& bgr, double sigma, cv::Mat& out) {
  detail::smooth_bgr(detail::fastest_segmentation_simd(), bgr, sigma, out);
}

}  // namespace sensorimotor
