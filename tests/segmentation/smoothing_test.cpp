// smooth_bgr against cv::sepFilter2D with an independently built Gaussian kernel, on every
// compiled SIMD path, odd sizes and views; and its bad input.
#include <sensorimotor/segmentation/smoothing.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

namespace sm = sensorimotor;
using sm::detail::SegmentationSimd;

namespace {

std::vector<SegmentationSimd> available_paths() {
  std::vector<SegmentationSimd> paths;
  for (SegmentationSimd p : {SegmentationSimd::baseline, SegmentationSimd::avx2, SegmentationSimd::avx512}) {
    if (sm::detail::segmentation_simd_available(p)) paths.push_back(p);
  }
  return paths;
}

// The reference: a double-precision Gaussian truncated at ceil(3σ), normalised, applied by
// OpenCV in float with replicated borders.
cv::Mat reference(const cv::Mat& bgr, double sigma) {
  cv::Mat f;
  bgr.convertTo(f, CV_32FC3);
  if (sigma == 0.0) return f;
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  cv::Mat k(2 * r + 1, 1, CV_64F);
  double total = 0.0;
  for (int i = -r; i <= r; ++i) total += k.at<double>(i + r) = std::exp(-0.5 * i * i / (sigma * sigma));
  k /= total;
  cv::Mat out;
  cv::sepFilter2D(f, out, CV_32F, k, k, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
  return out;
}

cv::Mat random_bgr(cv::Size size, int seed) {
  cv::Mat m(size, CV_8UC3);
  cv::RNG(seed).fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

}  // namespace

TEST(Smoothing, MatchesSeparableGaussianOnEveryPath) {
  for (const SegmentationSimd path : available_paths()) {
    for (const cv::Size size : {cv::Size(37, 23), cv::Size(64, 48), cv::Size(5, 3), cv::Size(129, 17)}) {
      for (const double sigma : {0.0, 0.7, 2.0, 4.5}) {
        const cv::Mat bgr = random_bgr(size, size.width * 31 + static_cast<int>(10 * sigma));
        cv::Mat ours;
        sm::detail::smooth_bgr(path, bgr, sigma, ours);
        ASSERT_EQ(ours.type(), CV_32FC3);
        ASSERT_EQ(ours.size(), size);
        const double error = cv::norm(ours, reference(bgr, sigma), cv::NORM_INF);
        EXPECT_LT(error, 2e-3) << "path " << static_cast<int>(path) << " size " << size << " sigma " << sigma;
      }
    }
  }
}

TEST(Smoothing, ViewsAndRadiusLargerThanTheImage) {
  const cv::Mat big = random_bgr({90, 70}, 5);
  const cv::Mat view = big(cv::Rect(7, 5, 41, 33));
  cv::Mat ours;
  sm::smooth_bgr(view, 1.5, ours);
  EXPECT_LT(cv::norm(ours, reference(view.clone(), 1.5), cv::NORM_INF), 2e-3);
  const cv::Mat tiny = random_bgr({4, 3}, 9);  // radius 24 > both sides: every border replicated
  sm::smooth_bgr(tiny, 8.0, ours);
  EXPECT_LT(cv::norm(ours, reference(tiny, 8.0), cv::NORM_INF), 2e-3);
}

TEST(Smoothing, TinySigmaIsTheIdentity) {
  // σ = 1e-300 has radius 1 and σ² underflows to 0 (fuzz: the centre tap was exp(0/0) = NaN).
  const cv::Mat bgr = random_bgr({19, 14}, 3);
  cv::Mat exact;
  bgr.convertTo(exact, CV_32FC3);
  for (const double sigma : {1e-300, 1e-160, 1e-20}) {
    for (const SegmentationSimd path : available_paths()) {
      cv::Mat ours;
      sm::detail::smooth_bgr(path, bgr, sigma, ours);
      ASSERT_EQ(ours.size(), exact.size());
      int differing = 0;  // counted by hand: cv::norm's maximum skips NaN
      for (int y = 0; y < ours.rows; ++y) {
        for (int x = 0; x < 3 * ours.cols; ++x) differing += !(ours.ptr<float>(y)[x] == exact.ptr<float>(y)[x]);
      }
      EXPECT_EQ(differing, 0) << "sigma " << sigma;
    }
  }
}

TEST(Smoothing, ConstantImagesStayConstant) {
  const cv::Mat flat(31, 45, CV_8UC3, cv::Scalar(10, 128, 250));
  cv::Mat ours;
  sm::smooth_bgr(flat, 3.0, ours);
  for (int c = 0; c < 3; ++c) {
    double lo, hi;
    cv::Mat channel;
    cv::extractChannel(ours, channel, c);
    cv::minMaxLoc(channel, &lo, &hi);
    const double expected = c == 0 ? 10 : (c == 1 ? 128 : 250);
    EXPECT_NEAR(lo, expected, 1e-3);
    EXPECT_NEAR(hi, expected, 1e-3);
  }
}

TEST(Smoothing, ReusesTheOutputBuffer) {
  const cv::Mat bgr = random_bgr({40, 30}, 2);
  cv::Mat out;
  sm::smooth_bgr(bgr, 1.0, out);
  const uchar* data = out.data;
  sm::smooth_bgr(bgr, 1.0, out);
  EXPECT_EQ(out.data, data);
}

TEST(Smoothing, BadInput) {
  cv::Mat out;
  SM_EXPECT_INVALID(sm::smooth_bgr(cv::Mat(), 1.0, out), "smooth_bgr", "bgr", "non-empty");
  SM_EXPECT_INVALID(sm::smooth_bgr(cv::Mat(4, 4, CV_8UC1), 1.0, out), "smooth_bgr", "bgr", "CV_8UC3");
  SM_EXPECT_INVALID(sm::smooth_bgr(cv::Mat(4, 4, CV_32FC3), 1.0, out), "smooth_bgr", "bgr", "CV_8UC3");
  const cv::Mat bgr(4, 4, CV_8UC3, cv::Scalar::all(1));
  SM_EXPECT_INVALID(sm::smooth_bgr(bgr, -0.1, out), "smooth_bgr", "sigma");
  SM_EXPECT_INVALID(sm::smooth_bgr(bgr, 8.5, out), "smooth_bgr", "sigma");
  SM_EXPECT_INVALID(sm::smooth_bgr(bgr, std::nan(""), out), "smooth_bgr", "sigma");
  cv::Mat same = bgr.clone();
  SM_EXPECT_INVALID(sm::smooth_bgr(same, 1.0, same), "smooth_bgr", "out");
  cv::Mat alias = same;
  SM_EXPECT_INVALID(sm::smooth_bgr(same, 1.0, alias), "smooth_bgr", "out");
}
