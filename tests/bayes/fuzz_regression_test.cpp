// Regression tests of the fuzzers' findings (tests/fuzz/bayes_*.cpp).
//
// bayes_blob_features, crash-2149c3b6: a 14-pixel blob at offset (−3, 100000) had central
// moments 3e-6 off cv::moments' — they come from raw moments about the frame origin, whose
// rounding grows with the squared coordinate. The bound is now documented (BlobMoments) and
// pinned here; inside a camera frame the error stays negligible.
#include <sensorimotor/bayes/blob_features.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace sm = sensorimotor;

TEST(FuzzRegression, CentralMomentsFarFromTheOriginStayWithinTheRoundingBound) {
  cv::Mat mask(6, 9, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(1, 2, 7, 2), cv::Scalar(255), cv::FILLED);
  mask.at<std::uint8_t>(1, 3) = 255;
  mask.at<std::uint8_t>(4, 6) = 255;
  const cv::Moments ref = cv::moments(mask, true);
  for (const cv::Point offset : {cv::Point(-3, 100000), cv::Point(8000, 6000), cv::Point(0, 0)}) {
    SCOPED_TRACE(::testing::Message() << "offset " << offset);
    const sm::BlobFeatures f = sm::blob_features(mask, Eigen::Vector2d::Zero(), offset);
    const double R = std::max(std::abs(offset.x) + mask.cols, std::abs(offset.y) + mask.rows);
    const double bound = 1e-13 * f.area * R * R;
    EXPECT_NEAR(f.moments.mu20(), ref.mu20, bound + 1e-9 * ref.mu20);
    EXPECT_NEAR(f.moments.mu02(), ref.mu02, bound + 1e-9 * ref.mu02);
    EXPECT_NEAR(f.moments.mu11(), ref.mu11, bound + 1e-9 * (ref.mu20 + ref.mu02));
    if (R < 1e4) {  // in a camera frame: relative 1e-6
      EXPECT_NEAR(f.moments.mu02(), ref.mu02, 1e-6 * ref.mu02);
      EXPECT_NEAR(f.moments.orientation(), 0.5 * std::atan2(2 * ref.mu11, ref.mu20 - ref.mu02), 1e-6);
    }
  }
}
