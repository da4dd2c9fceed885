#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/testbed/texture.hpp>

#include <opencv2/imgproc.hpp>

namespace sensorimotor::testbed {

cv::Mat textured_background(cv::Size size, std::uint64_t seed, double grain) {
  if (size.width <= 0 || size.height <= 0) check::fail("textured_background", "size", "must be non-empty", check::to_text(size));
  check::non_negative(grain, "textured_background", "grain");
  cv::RNG rng(seed);
  // The smooth part is built on a quarter-resolution grid and upsampled: it has no detail
  // finer than that, and this keeps a wall image to a few milliseconds.
  const cv::Size quarter(std::max(2, size.width / 4), std::max(2, size.height / 4));
  cv::Mat acc(quarter, CV_32FC3, cv::Scalar::all(110.0));
  // Two scales of smooth colour patches (sigma = width / 12 and width / 40 px): white noise
  // on a coarse grid (one node per sigma / 2 px), lightly blurred, upsampled bicubically.
  for (const double sigma : {size.width / 12.0, size.width / 40.0}) {
    const double node = std::max(1.0, sigma / 2.0);
    const cv::Size coarse(std::max(2, static_cast<int>(size.width / node) + 1),
                          std::max(2, static_cast<int>(size.height / node) + 1));
    cv::Mat noise(coarse, CV_32FC3);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(noise, noise, cv::Size(), 1.0);
    cv::resize(noise, noise, quarter, 0.0, 0.0, cv::INTER_CUBIC);
    cv::Scalar mean, stddev;
    cv::meanStdDev(noise, mean, stddev);
    const double scale = 28.0 / std::max(1e-6, (stddev[0] + stddev[1] + stddev[2]) / 3.0);
    acc += noise * scale;
  }
  // Desaturate: pull each pixel 75 % toward its own gray.
  std::vector<cv::Mat> ch;
  cv::split(acc, ch);
  const cv::Mat gray = (ch[0] + ch[1] + ch[2]) / 3.0;
  for (cv::Mat& c : ch) c = 0.25 * c + 0.75 * gray;
  cv::merge(ch, acc);
  cv::Mat small, out;
  acc.convertTo(small, CV_8UC3);
  cv::resize(small, out, size, 0.0, 0.0, cv::INTER_CUBIC);
  // Per-pixel grain, uniform in [-grain, grain] grey levels (saturating).
  if (grain > 0.0) {
    const int g = static_cast<int>(std::lround(grain));
    cv::Mat noise(size, CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 2 * g + 1);
    cv::add(out, noise, out);
    cv::subtract(out, cv::Scalar::all(g), out);
  }
  return out;
}

}  // namespace sensorimotor::testbed
