#include <sensorimotor/core.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace sm = sensorimotor;

namespace {

// Independent reference: the rounded mean in double precision.
int reference_mean(int b, int g, int r) { return static_cast<int>(std::lround((b + g + r) / 3.0)); }

}  // namespace

TEST(MeanGray, EveryChannelSumRoundsLikeTheExactMean) {
  // One pixel per channel sum s in [0, 765], in a row long enough for the SIMD path and a
  // scalar tail.
  cv::Mat bgr(1, 766 + 5, CV_8UC3, cv::Scalar::all(0));
  for (int s = 0; s <= 765; ++s) {
    const int b = std::min(s, 255);
    const int g = std::min(s - b, 255);
    const int r = s - b - g;
    bgr.at<cv::Vec3b>(0, s) = cv::Vec3b(static_cast<uchar>(b), static_cast<uchar>(g), static_cast<uchar>(r));
  }
  cv::Mat gray;
  sm::mean_gray(bgr, gray);
  ASSERT_EQ(gray.type(), CV_8UC1);
  ASSERT_EQ(gray.size(), bgr.size());
  for (int x = 0; x < bgr.cols; ++x) {
    const cv::Vec3b p = bgr.at<cv::Vec3b>(0, x);
    EXPECT_EQ(gray.at<uchar>(0, x), reference_mean(p[0], p[1], p[2])) << "x=" << x;
  }
}

TEST(MeanGray, RandomImageAndNonContinuousRoi) {
  cv::Mat big(131, 257, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(big, cv::RNG::UNIFORM, 0, 256);
  const cv::Mat roi = big(cv::Rect(3, 5, 97, 61));
  ASSERT_FALSE(roi.isContinuous());
  cv::Mat gray;
  sm::mean_gray(roi, gray);
  ASSERT_EQ(gray.size(), roi.size());
  int mismatches = 0;
  for (int y = 0; y < roi.rows; ++y) {
    for (int x = 0; x < roi.cols; ++x) {
      const cv::Vec3b p = roi.at<cv::Vec3b>(y, x);
      mismatches += gray.at<uchar>(y, x) != reference_mean(p[0], p[1], p[2]);
    }
  }
  EXPECT_EQ(mismatches, 0);
  // Not OpenCV's weighted luma: pure blue maps to 85, not 29.
  cv::Mat blue(1, 1, CV_8UC3, cv::Scalar(255, 0, 0));
  sm::mean_gray(blue, gray);
  EXPECT_EQ(gray.at<uchar>(0, 0), 85);
}

TEST(MeanGray, ReusesTheOutputBuffer) {
  cv::Mat bgr(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat gray(48, 64, CV_8UC1);
  const uchar* before = gray.data;
  sm::mean_gray(bgr, gray);
  EXPECT_EQ(gray.data, before);
  EXPECT_EQ(gray.at<uchar>(47, 63), 20);
}

TEST(MeanGray, BadInputThrows) {
  cv::Mat gray;
  SM_EXPECT_INVALID(sm::mean_gray(cv::Mat(), gray), "mean_gray", "bgr", "empty");
  SM_EXPECT_INVALID(sm::mean_gray(cv::Mat(4, 4, CV_8UC1), gray), "mean_gray: bgr must have type CV_8UC3, got CV_8UC1");
  SM_EXPECT_INVALID(sm::mean_gray(cv::Mat(4, 4, CV_32FC3), gray), "mean_gray", "CV_32FC3");
}
