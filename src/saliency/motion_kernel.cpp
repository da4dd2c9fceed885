#include "motion_pass_args.hpp"

#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/saliency/motion_kernel.hpp>

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cstddef>
#include <string>

namespace sensorimotor::detail {

bool simd_path_available(SimdPath path) {
  switch (path) {
    case SimdPath::baseline:
      return true;
    case SimdPath::avx2:
      return motion_pass_avx2_compiled() && cv::checkHardwareSupport(CV_CPU_AVX2);
    case SimdPath::avx512:
      return motion_pass_avx512_compiled() && cv::checkHardwareSupport(CV_CPU_AVX512_SKX);
  }
  return false;
}

SimdPath fastest_simd_path() {
  for (const SimdPath path : {SimdPath::avx512, SimdPath::avx2}) {
    if (simd_path_available(path)) return path;
  }
  return SimdPath::baseline;
}

void motion_pass(SimdPath path, const cv::Mat& bgr, const cv::Mat& gray_prev, cv::Mat& gray, cv::Mat& diff,
                 int noise_floor, MotionCells& cells, MotionScratch& scratch) {
  constexpr const char* fn = "motion_pass";
  check::image_type(bgr, CV_8UC3, fn, "bgr");
  check::image_type_size(gray_prev, CV_8UC1, bgr.size(), fn, "gray_prev");
  if (noise_floor < 0 || noise_floor > 254) {
    check::fail(fn, "noise_floor", "must be in [0, 254]", std::to_string(noise_floor));
  }
  if (!simd_path_available(path)) {
    check::fail(fn, "path", "must be available on this CPU", path == SimdPath::avx2 ? "avx2" : "avx512");
  }
  gray.create(bgr.size(), CV_8UC1);
  if (gray.data == gray_prev.data) check::fail(fn, "gray", "must not share pixels with gray_prev", "the same buffer");
  diff.create(bgr.size(), CV_8UC1);

  const int width = bgr.cols;
  const int height = bgr.rows;
  const int padded = (width + kPassBlock - 1) / kPassBlock * kPassBlock;
  if (scratch.width != width || scratch.sum.size() != static_cast<std::size_t>(padded)) {
    scratch.width = width;
    scratch.sum.assign(static_cast<std::size_t>(padded), 0);
    scratch.cum.assign(static_cast<std::size_t>(padded), 0);
  }
  cells.cols = (width + MotionCells::kSize - 1) / MotionCells::kSize;
  cells.rows = (height + MotionCells::kSize - 1) / MotionCells::kSize;
  cells.stride = padded / MotionCells::kSize;
  const std::size_t n_cells = static_cast<std::size_t>(cells.rows) * static_cast<std::size_t>(cells.stride);
  if (cells.mass.size() != n_cells) {
    cells.mass.assign(n_cells, 0);
    cells.mx.assign(n_cells, 0);
    cells.my.assign(n_cells, 0);
  }

  MotionPassArgs args{};
  args.bgr = bgr.data;
  args.bgr_step = bgr.step[0];
  args.prev = gray_prev.data;
  args.prev_step = gray_prev.step[0];
  args.gray = gray.data;
  args.gray_step = gray.step[0];
  args.diff = diff.data;
  args.diff_step = diff.step[0];
  args.width = width;
  args.height = height;
  args.noise_floor = noise_floor;
  args.sum = scratch.sum.data();
  args.cum = scratch.cum.data();
  args.padded_cols = padded;
  args.mass = cells.mass.data();
  args.mx = cells.mx.data();
  args.my = cells.my.data();
  args.cell_cols = cells.cols;
  args.cell_stride = cells.stride;
  switch (path) {
    case SimdPath::avx512:
      motion_pass_avx512(args);
      break;
    case SimdPath::avx2:
      motion_pass_avx2(args);
      break;
    case SimdPath::baseline:
      motion_pass_baseline(args);
      break;
  }
  cells.total_mass = args.total_mass;
  cells.total_x = args.total_x;
  cells.total_y = args.total_y;
}

}  // namespace sensorimotor::detail
