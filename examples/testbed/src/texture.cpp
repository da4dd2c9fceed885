#include <sensorimotor/core/validate.hpp>
#include <sensorimotor/testbed/texture.hpp>

#include <opencv2/imgproc.hpp>

namespace sensorimotor::testbed {

cv::Mat textured_background(cv::Size size, std::uint64_t seed, double grain) {
  if (size.width <= 0 || size.height <= 0) check::fail("textured_background", "size", "must be non-empty", check::to_text(size));
  check::non_negative(grain, "textured_background", "grain");
  cv::RNG rng(seed);
  cv::Mat acc(size, CV_32FC3, cv::Scalar::all(110.0));
  // Two scales of smooth colour patches.
  for (const double sigma : {size.width / 12.0, size.width / 40.0}) {
    cv::Mat noise(size, CV_32FC3);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(noise, noise, cv::Size(), sigma);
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
  if (grain > 0.0) {
    cv::Mat g(size, CV_32FC3);
    rng.fill(g, cv::RNG::UNIFORM, -grain, grain);
    acc += g;
  }
  cv::Mat out;
  acc.convertTo(out, CV_8UC3);
  return out;
}

}  // namespace sensorimotor::testbed
