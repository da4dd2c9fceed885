// navigate: the map image (grey, resized, blurred) against closed forms (a uniform frame, a
// point spread by a Gaussian, the area mean of a block), against OpenCV's INTER_AREA resize and
// GaussianBlur (within one grey level), copies, bad input.
#include <sensorimotor/navigate/map_image.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace nav = sensorimotor::navigate;
namespace sm = sensorimotor;

TEST(MapImager, AUniformFrameGivesAUniformImageOfItsGreyAtTheMapSize) {
  nav::MapImager imager(nav::MapImageParams{cv::Size(41, 37), 4.0});
  // BGR (10, 200, 90): OpenCV's grey is 0.114 B + 0.587 G + 0.299 R = 145.4 -> 145.
  const cv::Mat frame(120, 90, CV_8UC3, cv::Scalar(10, 200, 90));
  const cv::Mat& out = imager.convert(frame);
  ASSERT_EQ(out.type(), CV_8UC1);
  ASSERT_EQ(out.size(), cv::Size(41, 37));
  double lo = 0, hi = 0;
  cv::minMaxLoc(out, &lo, &hi);
  EXPECT_EQ(lo, 145.0);
  EXPECT_EQ(hi, 145.0);
}

TEST(MapImager, WithoutBlurAGreyFrameOfTheMapSizeIsCopied) {
  nav::MapImager imager(nav::MapImageParams{cv::Size(16, 12), 0.0});
  cv::Mat frame(12, 16, CV_8UC1);
  cv::randu(frame, 0, 256);
  cv::Mat out;
  imager.convert(frame, out);
  EXPECT_EQ(cv::norm(out, frame, cv::NORM_INF), 0.0);
  EXPECT_NE(out.data, frame.data);
}

TEST(MapImager, BlurSpreadsAPointAsAGaussianOfSigma) {
  // A single bright pixel blurred by σ = 2: the ratio of the response one pixel off to the
  // centre is exp(−1/(2σ²)) = 0.8825 (separable, within 8-bit rounding).
  nav::MapImager imager(nav::MapImageParams{cv::Size(41, 41), 2.0});
  cv::Mat frame(41, 41, CV_8UC1, cv::Scalar(0));
  frame.at<unsigned char>(20, 20) = 255;
  const cv::Mat& out = imager.convert(frame);
  const double centre = out.at<unsigned char>(20, 20), side = out.at<unsigned char>(20, 21);
  ASSERT_GT(centre, 5.0);
  EXPECT_NEAR(side / centre, 0.8825, 0.12);
  EXPECT_EQ(out.at<unsigned char>(20, 21), out.at<unsigned char>(21, 20));
}

namespace {

cv::Mat random_gray(cv::Size size, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat out(size, CV_8UC1);
  rng.fill(out, cv::RNG::UNIFORM, 0, 256);
  return out;
}

// The largest grey-level difference of two CV_8UC1 images of one size.
double max_difference(const cv::Mat& a, const cv::Mat& b) {
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a.type(), b.type());
  return cv::norm(a, b, cv::NORM_INF);
}

}  // namespace

// The grey image is cv::cvtColor's COLOR_BGR2GRAY bit for bit (random BGR, a view, no blur).
TEST(MapImager, GreyIsOpenCvsBgr2GrayExactly) {
  cv::Mat big(220, 260, CV_8UC3);
  cv::RNG(15).fill(big, cv::RNG::UNIFORM, 0, 256);
  const cv::Mat frame = big(cv::Rect(3, 5, 241, 197));
  nav::MapImager imager(nav::MapImageParams{frame.size(), 0.0});
  cv::Mat theirs;
  cv::cvtColor(frame, theirs, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(max_difference(imager.convert(frame), theirs), 0.0);
}

// Shrinking by pixel-area averaging: cv::resize's INTER_AREA on noise (the hardest case for
// rounding), integer and fractional factors, within one grey level.
TEST(MapImager, ShrinksAsOpenCvsAreaResize) {
  for (const cv::Size from : {cv::Size(320, 320), cv::Size(332, 166), cv::Size(500, 333), cv::Size(167, 200)}) {
    const cv::Mat frame = random_gray(from, 11);
    nav::MapImager imager(nav::MapImageParams{cv::Size(166, 166), 0.0});
    cv::Mat theirs;
    cv::resize(frame, theirs, cv::Size(166, 166), 0.0, 0.0, cv::INTER_AREA);
    EXPECT_LE(max_difference(imager.convert(frame), theirs), 1.0) << from;
  }
}

// Growing: each output pixel is the mean over its footprint [i s, (i + 1) s), s = 2/3: output
// pixel 1 covers [2/3, 4/3), half of input 0 and half of input 1 (closed form, not OpenCV's
// INTER_AREA, which interpolates when growing).
TEST(MapImager, GrowsByTheMeanOverEachOutputPixelsFootprint) {
  cv::Mat frame(2, 2, CV_8UC1);
  frame.at<std::uint8_t>(0, 0) = 0;
  frame.at<std::uint8_t>(0, 1) = 90;
  frame.at<std::uint8_t>(1, 0) = 30;
  frame.at<std::uint8_t>(1, 1) = 210;
  nav::MapImager imager(nav::MapImageParams{cv::Size(3, 3), 0.0});
  const cv::Mat& out = imager.convert(frame);
  EXPECT_EQ(out.at<std::uint8_t>(0, 0), 0);
  EXPECT_EQ(out.at<std::uint8_t>(0, 1), 45);   // (0 + 90) / 2
  EXPECT_EQ(out.at<std::uint8_t>(0, 2), 90);
  EXPECT_EQ(out.at<std::uint8_t>(1, 1), 83);   // (0 + 90 + 30 + 210) / 4 = 82.5, rounded up
  EXPECT_EQ(out.at<std::uint8_t>(2, 1), 120);  // (30 + 210) / 2
}

// The Gaussian blur in double: taps exp(−k²/2σ²) for |k| ≤ R, R = (round(6σ + 1) | 1) / 2
// (cv::GaussianBlur's kernel size for 8-bit images), normalised; borders replicated; unrounded.
cv::Mat reference_blur(const cv::Mat& in, double sigma) {
  const int r = (static_cast<int>(std::lround(6.0 * sigma + 1.0)) | 1) / 2;
  std::vector<double> g;
  double total = 0.0;
  for (int k = -r; k <= r; ++k) {
    g.push_back(std::exp(-0.5 * k * k / (sigma * sigma)));
    total += g.back();
  }
  for (double& v : g) v /= total;
  const auto at = [&](int y, int x) { return static_cast<double>(in.at<std::uint8_t>(std::clamp(y, 0, in.rows - 1), std::clamp(x, 0, in.cols - 1))); };
  cv::Mat h(in.size(), CV_64FC1), out(in.size(), CV_64FC1);
  for (int y = 0; y < in.rows; ++y)
    for (int x = 0; x < in.cols; ++x) {
      double acc = 0.0;
      for (int k = -r; k <= r; ++k) acc += g[static_cast<std::size_t>(k + r)] * at(y, x + k);
      h.at<double>(y, x) = acc;
    }
  for (int y = 0; y < in.rows; ++y)
    for (int x = 0; x < in.cols; ++x) {
      double acc = 0.0;
      for (int k = -r; k <= r; ++k) acc += g[static_cast<std::size_t>(k + r)] * h.at<double>(std::clamp(y + k, 0, in.rows - 1), x);
      out.at<double>(y, x) = acc;
    }
  return out;
}

// The blur on noise for several σ, radii beyond the image included: the exact blur rounded
// (every pixel within 0.5 + 1e-3 of it), and within one grey level of cv::GaussianBlur up to
// σ = 4 (for wider kernels OpenCV's 8-bit fixed-point taps put it up to 2 levels off the exact
// blur, and so off ours).
TEST(MapImager, BlursAsTheExactGaussianAndAsOpenCvsGaussianBlur) {
  for (const double sigma : {0.4, 1.0, 2.5, 4.0, 8.0, 30.0}) {
    const cv::Mat frame = random_gray({50, 40}, 12);
    nav::MapImager imager(nav::MapImageParams{cv::Size(50, 40), sigma});
    const cv::Mat& ours = imager.convert(frame);
    const cv::Mat exact = reference_blur(frame, sigma);
    double worst = 0.0;
    for (int y = 0; y < frame.rows; ++y)
      for (int x = 0; x < frame.cols; ++x) worst = std::max(worst, std::abs(ours.at<std::uint8_t>(y, x) - exact.at<double>(y, x)));
    EXPECT_LE(worst, 0.501) << "sigma " << sigma;
    if (sigma <= 4.0) {
      cv::Mat theirs;
      cv::GaussianBlur(frame, theirs, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
      EXPECT_LE(max_difference(ours, theirs), 1.0) << "sigma " << sigma;
    }
  }
}

// A copy converts into its own images: converting another frame with the copy leaves the
// original's last image as it was.
TEST(MapImager, ACopyKeepsItsOwnImages) {
  nav::MapImager imager(nav::MapImageParams{cv::Size(30, 30), 2.0});
  const cv::Mat a = random_gray({60, 60}, 13), b = random_gray({60, 60}, 14);
  const cv::Mat& kept = imager.convert(a);
  const cv::Mat before = kept.clone();
  nav::MapImager copy = imager;
  (void)copy.convert(b);
  EXPECT_EQ(cv::norm(kept, before, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(copy.convert(b), before, cv::NORM_INF), 0.0);
}

TEST(MapImager, BadInputThrowsNamingTheFunctionAndArgument) {
  nav::MapImager imager;
  sm::test::expect_invalid_argument([&] { (void)imager.convert(cv::Mat()); }, {"MapImager::convert", "frame"}, "empty");
  sm::test::expect_invalid_argument([&] { (void)imager.convert(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0))); }, {"MapImager::convert", "frame"},
                                    "type");
  sm::test::expect_invalid_argument([&] { nav::MapImager(nav::MapImageParams{cv::Size(0, 4), 1.0}); }, {"MapImageParams::validate", "size"},
                                    "size");
  sm::test::expect_invalid_argument([&] { nav::MapImager(nav::MapImageParams{cv::Size(4, 4), -1.0}); },
                                    {"MapImageParams::validate", "blur_sigma"}, "negative");
  sm::test::expect_invalid_argument([&] { nav::MapImager(nav::MapImageParams{cv::Size(4, 4), std::nan("")}); },
                                    {"MapImageParams::validate", "blur_sigma"}, "NaN");
}
