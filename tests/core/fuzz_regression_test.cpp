// Regression tests of what tests/fuzz found in the core module (docs/fuzzing.md).

#include <sensorimotor/core/image.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cstdint>

namespace sm = sensorimotor;

// fuzz_mean_gray: mean_gray(img, img) reallocated the output, which was the input, and then
// read the new 1-channel buffer as BGR (garbage, reads past its end).
TEST(FuzzRegression, MeanGrayInPlace) {
  cv::Mat image(5, 37, CV_8UC3);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<std::uint8_t>(7 * x + y), static_cast<std::uint8_t>(200 - x),
                                            static_cast<std::uint8_t>(31 * y + x));
    }
  }
  const cv::Mat original = image.clone();
  sm::mean_gray(image, image);
  ASSERT_EQ(image.type(), CV_8UC1);
  ASSERT_EQ(image.size(), original.size());
  for (int y = 0; y < original.rows; ++y) {
    for (int x = 0; x < original.cols; ++x) {
      const cv::Vec3b p = original.at<cv::Vec3b>(y, x);
      EXPECT_EQ(image.at<std::uint8_t>(y, x), (p[0] + p[1] + p[2] + 1) / 3) << x << ", " << y;
    }
  }
}
