#include <sensorimotor/core.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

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

namespace {

// A smooth random image: uniform noise blurred by σ = 3 px, so that neighbouring pixels differ
// by a few grey levels and a sub-pixel quantisation of a sample point costs well under one.
cv::Mat smooth_gray(cv::Size size, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat noise(size, CV_8UC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat out;
  cv::GaussianBlur(noise, out, cv::Size(), 3.0, 3.0, cv::BORDER_REFLECT);
  cv::normalize(out, out, 0, 255, cv::NORM_MINMAX);
  return out;
}

}  // namespace

// Bilinear interpolation reproduces an affine image exactly inside the pixel grid; between the
// first column and the column before it (which reads 0) it is f_x I(0, y); beyond, and at NaN, 0.
TEST(Bilinear, ReproducesAnAffineImageAndReadsZeroOutside) {
  cv::Mat gray(30, 40, CV_8UC1);
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x) gray.at<uchar>(y, x) = static_cast<uchar>(2 * x + 3 * y + 10);
  cv::RNG rng(3);
  for (int k = 0; k < 2000; ++k) {
    const double x = rng.uniform(0.0, 39.0), y = rng.uniform(0.0, 29.0);
    EXPECT_NEAR(sm::bilinear_sample(gray, sm::bilinear_taps(gray.size(), x, y)), 2 * x + 3 * y + 10, 2e-4) << x << ", " << y;
  }
  for (const double x : {-0.25, -0.5, -0.9}) {
    const double fx = x + 1.0;  // the weight of column 0
    EXPECT_NEAR(sm::bilinear_sample(gray, sm::bilinear_taps(gray.size(), x, 7.0)), fx * (3 * 7 + 10), 2e-4) << x;
  }
  EXPECT_NEAR(sm::bilinear_sample(gray, sm::bilinear_taps(gray.size(), 39.5, 0.0)), 0.5 * (2 * 39 + 10), 2e-4);
  for (const double x : {-1.0, -5.0, 40.0, 1e300, std::nan("")}) {
    EXPECT_EQ(sm::bilinear_sample(gray, sm::bilinear_taps(gray.size(), x, 5.0)), 0.0f) << x;
    EXPECT_EQ(sm::bilinear_sample(gray, sm::bilinear_taps(gray.size(), 5.0, x)), 0.0f) << x;
  }
}

// Against cv::remap (INTER_LINEAR, constant 0 border), which quantises the sample point to
// 1/32 px and rounds to a grey level: within one grey level on a smooth image inside the grid
// (past the last pixel the image jumps to 0, where 1/32 px is up to 8 grey levels; the closed
// form above covers the border).
TEST(Bilinear, AgreesWithCvRemap) {
  const cv::Mat gray = smooth_gray({64, 48}, 5);
  cv::Mat map_x(1, 4000, CV_32FC1), map_y(1, 4000, CV_32FC1);
  cv::RNG rng(6);
  for (int k = 0; k < map_x.cols; ++k) {
    map_x.at<float>(k) = static_cast<float>(rng.uniform(0.0, 63.0));
    map_y.at<float>(k) = static_cast<float>(rng.uniform(0.0, 47.0));
  }
  cv::Mat theirs;
  cv::remap(gray, theirs, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  double worst = 0.0;
  for (int k = 0; k < map_x.cols; ++k) {
    const float ours = sm::bilinear_sample(gray, sm::bilinear_taps(gray.size(), map_x.at<float>(k), map_y.at<float>(k)));
    worst = std::max(worst, std::abs(static_cast<double>(ours) - theirs.at<uchar>(k)));
  }
  EXPECT_LE(worst, 1.0);
}

// A quarter turn about the centre of a square image moves every pixel onto another exactly:
// out(x, y) = gray(c + R (p − c)) with R = [0 −1; 1 0], so out(x, y) = gray(c_x − (y − c_y), c_y + (x − c_x)).
TEST(RotateGray, AQuarterTurnIsAnExactPermutation) {
  const cv::Mat gray = smooth_gray({33, 33}, 7);
  const cv::Point2d c(16.0, 16.0);
  cv::Mat out;
  sm::rotate_gray(gray, c, 0.5 * 3.14159265358979323846, out);
  ASSERT_EQ(out.type(), CV_8UC1);
  ASSERT_EQ(out.size(), gray.size());
  int differing = 0;
  for (int y = 0; y < 33; ++y)
    for (int x = 0; x < 33; ++x) differing += out.at<uchar>(y, x) != gray.at<uchar>(16 + (x - 16), 16 - (y - 16));
  EXPECT_EQ(differing, 0);
  sm::rotate_gray(gray, c, 0.0, out);
  EXPECT_EQ(cv::norm(out, gray, cv::NORM_INF), 0.0);
}

// Against cv::warpAffine with getRotationMatrix2D (which counts its angle counter-clockwise as
// displayed, in degrees): within one grey level wherever the source point lies a pixel inside
// the image (at the border, the 1/32 px quantisation meets the jump to 0).
TEST(RotateGray, AgreesWithCvWarpAffine) {
  const cv::Mat gray = smooth_gray({80, 60}, 8);
  for (const double angle : {0.3, -0.7, 2.5}) {
    const cv::Point2d c(37.3, 31.6);
    cv::Mat ours, theirs;
    sm::rotate_gray(gray, c, angle, ours);
    cv::warpAffine(gray, theirs, cv::getRotationMatrix2D(cv::Point2f(37.3f, 31.6f), angle * 180.0 / 3.14159265358979323846, 1.0),
                   gray.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    int compared = 0;
    double worst = 0.0;
    for (int y = 0; y < gray.rows; ++y) {
      for (int x = 0; x < gray.cols; ++x) {
        const double sx = c.x + std::cos(angle) * (x - c.x) - std::sin(angle) * (y - c.y);
        const double sy = c.y + std::sin(angle) * (x - c.x) + std::cos(angle) * (y - c.y);
        if (sx < 1.0 || sy < 1.0 || sx > gray.cols - 2.0 || sy > gray.rows - 2.0) continue;
        ++compared;
        worst = std::max(worst, std::abs(ours.at<uchar>(y, x) - theirs.at<uchar>(y, x)) * 1.0);
      }
    }
    EXPECT_GT(compared, 1500) << angle;
    EXPECT_LE(worst, 1.0) << angle;
  }
}

TEST(RotateGray, BadInputThrows) {
  const cv::Mat gray(8, 8, CV_8UC1, cv::Scalar(9));
  cv::Mat out;
  SM_EXPECT_INVALID(sm::rotate_gray(cv::Mat(), {4, 4}, 0.1, out), "rotate_gray", "gray", "non-empty");
  SM_EXPECT_INVALID(sm::rotate_gray(cv::Mat(8, 8, CV_8UC3), {4, 4}, 0.1, out), "rotate_gray", "gray", "CV_8UC1");
  SM_EXPECT_INVALID(sm::rotate_gray(gray, {std::nan(""), 4}, 0.1, out), "rotate_gray", "centre.x");
  SM_EXPECT_INVALID(sm::rotate_gray(gray, {4, 1e7}, 0.1, out), "rotate_gray", "centre.y");
  SM_EXPECT_INVALID(sm::rotate_gray(gray, {4, 4}, std::numeric_limits<double>::infinity(), out), "rotate_gray", "angle");
  cv::Mat same = gray;
  SM_EXPECT_INVALID(sm::rotate_gray(gray, {4, 4}, 0.1, same), "rotate_gray", "out");
}
