// Fuzz target: sensorimotor::mean_gray (core/image.hpp).
//
// Any image (type, size, row stride), an output that is empty, preallocated with the right
// or a wrong type and size, or the input object itself. Contract: InvalidArgument exactly
// when the input is empty or not CV_8UC3; otherwise a CV_8UC1 image of the input's size whose
// every pixel is round((b + g + r) / 3) of the input as it was before the call, and a right
// preallocated output keeps its buffer.

#include "fuzz_support.hpp"

#include <sensorimotor/core/image.hpp>

#include <cstdint>

namespace fz = sensorimotor::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  const int type = in.image_type(CV_8UC3);
  const cv::Size frame_size(in.integer(0, 100), in.integer(0, 40));
  cv::Mat bgr = in.image(type, frame_size);
  const cv::Mat before = bgr.clone();
  const bool valid = !bgr.empty() && bgr.type() == CV_8UC3;

  const int output = in.integer(0, 4);
  cv::Mat gray;
  if (output == 1) gray.create(frame_size, CV_8UC1);                                 // right, reused
  if (output == 2) gray.create(in.integer(1, 30), in.integer(1, 30), in.image_type(CV_8UC1));  // wrong
  if (output == 3 && valid) gray = bgr(cv::Rect(0, 0, bgr.cols, bgr.rows));            // shares the input's pixels
  const bool aliased = output == 4;
  const std::uint8_t* reused = output == 1 ? gray.data : nullptr;

  cv::Mat& out = aliased ? bgr : gray;
  const bool ok = fz::attempt([&] { sensorimotor::mean_gray(bgr, out); }, {"mean_gray"});
  fz::require(ok == valid, "mean_gray throws exactly on an empty or non-CV_8UC3 image");
  if (!ok) return 0;

  fz::require(out.type() == CV_8UC1 && out.size() == before.size(), "gray is CV_8UC1 of the input's size");
  if (reused != nullptr) fz::require(out.data == reused, "a preallocated CV_8UC1 output of the right size is reused");
  for (int y = 0; y < before.rows; ++y) {
    const auto* p = before.ptr<cv::Vec3b>(y);
    const auto* g = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < before.cols; ++x) {
      const int sum = p[x][0] + p[x][1] + p[x][2];
      fz::require(g[x] == (sum + 1) / 3, "gray = round((b + g + r) / 3) per pixel (000 eq. 1)");
    }
  }
  return 0;
}
