// Regression tests of what tests/fuzz found in the logpolar module (docs/fuzzing.md).

#include <sensorimotor/logpolar.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>

namespace sm = sensorimotor;

namespace {

cv::Mat scene(int width, int height) {
  cv::Mat frame(height, width, CV_8UC3, cv::Scalar(40, 60, 50));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (((x / 5) + (y / 7)) % 2 == 0) frame.at<cv::Vec3b>(y, x) = cv::Vec3b(90, 110, 100);
    }
  }
  cv::circle(frame, cv::Point(width / 2, height / 2), std::min(width, height) / 4, cv::Scalar(20, 40, 230), cv::FILLED);
  return frame;
}

}  // namespace

// fuzz_logpolar_kernels: opponent_channels(channels[k], channels) reallocated channels[k],
// which was the input, and then read float memory as BGR.
TEST(FuzzRegression, OpponentChannelsInputIsOneOfTheOutputs) {
  std::array<cv::Mat, sm::kOpponentChannels> channels;
  channels[2] = scene(23, 9);
  const cv::Mat original = channels[2].clone();
  sm::opponent_channels(channels[2], channels);
  for (const cv::Mat& c : channels) {
    ASSERT_EQ(c.type(), CV_32FC1);
    ASSERT_EQ(c.size(), original.size());
  }
  for (int y = 0; y < original.rows; ++y) {
    for (int x = 0; x < original.cols; ++x) {
      const cv::Vec3b p = original.at<cv::Vec3b>(y, x);
      const sm::OpponentValues v = sm::opponent(p[2], p[1], p[0]);
      for (std::size_t c = 0; c < channels.size(); ++c) EXPECT_EQ(channels[c].at<float>(y, x), v[c]) << c;
    }
  }
}

// fuzz_logpolar_kernels: opponent() accepted finite values whose float sums overflow
// (FLT_MAX + FLT_MAX) and returned ±Inf channels.
TEST(FuzzRegression, OpponentRejectsValuesWhoseChannelsOverflow) {
  const float big = std::numeric_limits<float>::max();
  SM_EXPECT_INVALID((void)sm::opponent(big, big, 0.0f), "opponent", "r", "1e+30");
  SM_EXPECT_INVALID((void)sm::opponent(0.0f, -1e31f, 0.0f), "opponent", "g");
  const sm::OpponentValues v = sm::opponent(9e29f, 9e29f, -9e29f, false);
  for (float c : v) EXPECT_TRUE(std::isfinite(c));
}

// fuzz_logpolar_kernels: two_level_split() accepted values whose squared deviations
// overflow and returned an infinite total and a NaN error.
TEST(FuzzRegression, TwoLevelSplitRejectsValuesWhoseSquaresOverflow) {
  const double values[] = {0.0, 1e300, -1e300, 5.0};
  SM_EXPECT_INVALID((void)sm::two_level_split(values, 4), "two_level_split", "values[1]");
  const double fine[] = {0.0, 1e100, 1e100, 0.0};
  const sm::TwoLevelSplit s = sm::two_level_split(fine, 4);
  EXPECT_TRUE(std::isfinite(s.total) && std::isfinite(s.error));
}

// fuzz_log_polar_segmenter: segmenting the last blob's own images (its log-polar window or
// I_b) read the buffers segment() was overwriting: I_b was not the frame inside the box.
TEST(FuzzRegression, SegmentTheLastBlobsOwnImages) {
  sm::LogPolarSegmenter seg;
  const cv::Mat frame = scene(96, 80);
  (void)seg.segment(frame, cv::Point2d(48, 40));
  for (int which = 0; which < 2; ++which) {
    const cv::Mat input = which == 0 ? seg.blob().logpolar : seg.blob().image;
    ASSERT_FALSE(input.empty());
    const cv::Mat copy = input.clone();
    const cv::Point2d centre(copy.cols / 2, copy.rows / 2);
    sm::LogPolarSegmenter fresh;
    const sm::LogPolarBlob& expected = fresh.segment(copy, centre);
    const sm::LogPolarBlob& got = seg.segment(input, centre);
    EXPECT_EQ(got.area, expected.area) << which;
    EXPECT_EQ(got.bbox, expected.bbox) << which;
    EXPECT_EQ(cv::norm(got.mask, expected.mask, cv::NORM_INF), 0.0) << which;
    ASSERT_EQ(got.image.size(), expected.image.size());
    if (!got.image.empty()) {
      EXPECT_EQ(cv::norm(got.image, expected.image, cv::NORM_INF), 0.0) << which;
    }
    EXPECT_EQ(cv::norm(got.logpolar, expected.logpolar, cv::NORM_INF), 0.0) << which;
  }
}

// fuzz_log_polar_segmenter: a grid of 2^32 samples was accepted (then failed to allocate),
// and smoothing = INT_MAX overflowed 2 * smoothing in validate().
TEST(FuzzRegression, LogPolarParamsBoundTheGrid) {
  sm::LogPolarSegmenter::Params p;
  p.rho_bins = 1 << 12;
  p.theta_bins = 1 << 20;
  SM_EXPECT_INVALID(sm::LogPolarSegmenter{p}, "LogPolarSegmenter::Params", "rho_bins * theta_bins", "4294967296");
  p = {};
  p.smoothing = INT_MAX;
  SM_EXPECT_INVALID(sm::LogPolarSegmenter{p}, "LogPolarSegmenter::Params", "smoothing");
  p = {};
  p.rho_bins = 1024;
  p.theta_bins = 1024;
  EXPECT_NO_THROW(p.validate());
}
