// Fuzz target: sensorimotor::bilinear_taps, bilinear_sample and rotate_gray (core/image.hpp).
//
// Fuzzed sample points (any double, NaN and ±Inf included) in images of fuzzed sizes, then a
// fuzzed image (type, size, a view into a larger matrix), centre and angle for rotate_gray,
// into an output that is empty, preallocated right or wrong, or sharing the input's pixels.
// Contract: taps inside the image with weights in [0, 1] summing to at most 1, a sample in
// [0, 255] within 1e-3 of the bilinear formula evaluated in double (0 outside the image);
// rotate_gray throws InvalidArgument exactly for an empty or non-CV_8UC1 image, a centre or
// angle outside ±1e6 (NaN included) or an output sharing the input's pixels, and otherwise
// writes a CV_8UC1 image of the input's size whose every pixel is within one grey level of
// the rounded double-precision rotation.

#include "fuzz_support.hpp"

#include <sensorimotor/core/image.hpp>

#include <cmath>
#include <cstdint>

namespace fz = sensorimotor::fuzz;

namespace {

// I(x, y) bilinear in double, pixels outside reading 0; the image is CV_8UC1.
double reference_sample(const cv::Mat& gray, double x, double y) {
  if (!(x > -1.0 && x < gray.cols && y > -1.0 && y < gray.rows)) return 0.0;
  const double x0 = std::floor(x), y0 = std::floor(y);
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](double u, double v) {
    if (u < 0.0 || v < 0.0 || u >= gray.cols || v >= gray.rows) return 0.0;
    return static_cast<double>(gray.at<std::uint8_t>(static_cast<int>(v), static_cast<int>(u)));
  };
  return (1 - fx) * (1 - fy) * at(x0, y0) + fx * (1 - fy) * at(x0 + 1, y0) + (1 - fx) * fy * at(x0, y0 + 1) +
         fx * fy * at(x0 + 1, y0 + 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fz::Input in(data, size);
  {
    const cv::Size s(in.integer(1, 40), in.integer(1, 30));
    cv::Mat gray = in.image(CV_8UC1, s);
    for (int k = 0, n = in.integer(0, 16); k < n; ++k) {
      const double x = in.number(-2.0, s.width + 1.0), y = in.number(-2.0, s.height + 1.0);
      const sensorimotor::BilinearTaps t = sensorimotor::bilinear_taps(s, x, y);
      double total = 0.0;
      for (int i = 0; i < 4; ++i) {
        fz::require(t.weight[i] >= 0.0f && t.weight[i] <= 1.0f, "a tap weight lies in [0, 1]");
        total += t.weight[i];
      }
      fz::require(total <= 1.0 + 1e-6, "the tap weights sum to at most 1");
      for (int i = 0; i < 2; ++i) {
        fz::require(t.x[i] >= 0 && t.x[i] < s.width && t.y[i] >= 0 && t.y[i] < s.height, "every tap lies inside the image");
      }
      const float v = sensorimotor::bilinear_sample(gray, t);
      fz::require(v >= 0.0f && v <= 255.0f, "a sample lies in [0, 255]");
      const double expected = reference_sample(gray, x, y);
      fz::require(std::abs(v - expected) <= 1e-3 * (1.0 + expected), "the sample is the bilinear formula",
                  fz::text(v) + " vs " + fz::text(expected) + " at " + fz::text(x) + ", " + fz::text(y));
    }
  }

  const int type = in.image_type(CV_8UC1);
  const cv::Size image_size(in.integer(0, 48), in.integer(0, 40));
  cv::Mat gray = in.image(type, image_size);
  const cv::Point2d centre(in.number(-10.0, 60.0), in.number(-10.0, 50.0));
  const double angle = in.number(-7.0, 7.0);
  const int output = in.integer(0, 3);
  cv::Mat out;
  if (output == 1) out.create(image_size, CV_8UC1);
  if (output == 2) out.create(in.integer(1, 30), in.integer(1, 30), in.image_type(CV_8UC3));
  const bool shares = output == 3 && !gray.empty();
  if (shares) out = gray;
  const auto bounded = [](double v) { return v >= -1e6 && v <= 1e6; };
  const bool valid = !gray.empty() && gray.type() == CV_8UC1 && bounded(centre.x) && bounded(centre.y) && bounded(angle) && !shares;
  const bool ok = fz::attempt([&] { sensorimotor::rotate_gray(gray, centre, angle, out); }, {"rotate_gray"});
  fz::require(ok == valid, "rotate_gray throws exactly on a bad image, centre, angle or an output sharing the input");
  if (!ok) return 0;
  fz::require(out.type() == CV_8UC1 && out.size() == gray.size(), "out is CV_8UC1 of the input's size");
  const double ca = std::cos(angle), sa = std::sin(angle);
  for (int y = 0; y < gray.rows; ++y) {
    for (int x = 0; x < gray.cols; ++x) {
      const double dx = x - centre.x, dy = y - centre.y;
      const double expected = reference_sample(gray, centre.x + ca * dx - sa * dy, centre.y + sa * dx + ca * dy);
      const int got = out.at<std::uint8_t>(y, x);
      fz::require(std::abs(got - expected) <= 0.5 + 1e-3 * (1.0 + expected), "out is the rounded bilinear rotation",
                  std::to_string(got) + " vs " + fz::text(expected));
    }
  }
  return 0;
}
