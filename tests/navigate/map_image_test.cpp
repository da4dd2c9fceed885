// navigate: the map image (grey, resized, blurred) against closed forms (a uniform frame, a
// point spread by a Gaussian), bad input.
#include <sensorimotor/navigate/map_image.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <string>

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
