#include <sensorimotor/body/fast_motion.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

namespace sm = sensorimotor;

namespace {

// The reference: OpenCV's opening (its default border) and moments of the crop.
std::optional<cv::Point2d> reference(const cv::Mat& difference, cv::Rect roi, double threshold, int band, int min_pixels) {
  const cv::Rect r = roi & cv::Rect(0, 0, difference.cols, difference.rows);
  if (r.empty()) return std::nullopt;
  const cv::Mat moving = difference(r) > threshold;
  cv::Mat opened;
  cv::morphologyEx(moving, opened, cv::MORPH_OPEN, cv::Mat::ones(2 * band + 1, 2 * band + 1, CV_8U));
  const cv::Moments m = cv::moments(opened, true);
  if (m.m00 < min_pixels) return std::nullopt;
  return cv::Point2d(r.x + m.m10 / m.m00, r.y + m.m01 / m.m00);
}

}  // namespace

// Random blobs of difference (rectangles and discs of random sizes) in random boxes, some
// partly or wholly outside the image: the same answer as morphologyEx + moments.
TEST(FastMotionCentre, EqualsOpenCvsOpeningAndMoments) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coord(-40, 360), size(1, 60), grey(0, 255), radius(1, 25), shapes(0, 24);
  sm::FastMotionScratch scratch;
  int answered = 0, empty = 0;
  for (int trial = 0; trial < 300; ++trial) {
    cv::Mat difference(240, 320, CV_8UC1);
    cv::randu(difference, 0, 30);  // noise, partly above the threshold
    for (int k = shapes(rng); k > 0; --k) {
      const cv::Scalar v(grey(rng));
      if (k % 2 == 0) {
        cv::rectangle(difference, cv::Rect(coord(rng), coord(rng), size(rng), size(rng)), v, cv::FILLED);
      } else {
        cv::circle(difference, cv::Point(coord(rng), coord(rng)), radius(rng), v, cv::FILLED);
      }
    }
    const cv::Rect roi(coord(rng), coord(rng), size(rng) * 4, size(rng) * 3);
    // Mostly the bands BodyDefinition uses; one trial in seven a band up to 45 px, wider than
    // many of the boxes; thresholds between levels and outside [0, 255] now and then.
    const int band = trial % 7 == 0 ? 6 + trial % 40 : 1 + trial % 5;
    constexpr double kThresholds[] = {20.0, 20.0, 19.5, 0.0, -3.0, 254.5, 300.0};
    const double threshold = kThresholds[(trial / 3) % 7];
    const auto ours = sm::fast_motion_centre(difference, roi, threshold, band, scratch);
    const auto theirs = reference(difference, roi, threshold, band, 20);
    ASSERT_EQ(ours.has_value(), theirs.has_value()) << "trial " << trial;
    if (!ours) {
      ++empty;
      continue;
    }
    ++answered;
    EXPECT_NEAR(ours->x, theirs->x, 1e-9) << "trial " << trial;
    EXPECT_NEAR(ours->y, theirs->y, 1e-9) << "trial " << trial;
  }
  EXPECT_GT(answered, 60);
  EXPECT_GT(empty, 10);
}

// A fast bar (a 12 px band of difference on each side) next to a slow one (2 px bands) in one
// box: the centre lies on the fast bar; the box's centre of mass of I_f would not.
TEST(FastMotionCentre, FindsTheFastPartOfAMergedRegion) {
  cv::Mat difference = cv::Mat::zeros(240, 320, CV_8UC1);
  difference(cv::Rect(100, 60, 12, 120)).setTo(200);  // the fast bar's leading and trailing bands
  difference(cv::Rect(140, 60, 12, 120)).setTo(200);
  for (int x = 160; x < 260; x += 10) difference(cv::Rect(x, 40, 2, 160)).setTo(255);  // a slow, wide thing
  sm::FastMotionScratch scratch;
  const auto centre = sm::fast_motion_centre(difference, cv::Rect(90, 30, 180, 180), 20.0, 3, scratch);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x, 125.5, 1e-9);
  EXPECT_NEAR(centre->y, 119.5, 1e-9);
  const cv::Moments all = cv::moments(difference(cv::Rect(90, 30, 180, 180)), false);
  EXPECT_GT(90 + all.m10 / all.m00, 160.0);  // the plain centre of mass: off the fast bar
  // Nothing fast: no answer.
  EXPECT_FALSE(sm::fast_motion_centre(difference, cv::Rect(158, 30, 110, 180), 20.0, 3, scratch).has_value());
  EXPECT_FALSE(sm::fast_motion_centre(difference, cv::Rect(400, 300, 10, 10), 20.0, 3, scratch).has_value());
}

TEST(FastMotionCentre, RejectsBadInput) {
  sm::FastMotionScratch scratch;
  const cv::Mat ok = cv::Mat::zeros(10, 10, CV_8UC1);
  SM_EXPECT_INVALID((void)sm::fast_motion_centre(cv::Mat(), cv::Rect(0, 0, 5, 5), 20.0, 3, scratch), "fast_motion_centre",
                    "difference");
  SM_EXPECT_INVALID((void)sm::fast_motion_centre(cv::Mat::zeros(10, 10, CV_8UC3), cv::Rect(0, 0, 5, 5), 20.0, 3, scratch),
                    "fast_motion_centre", "difference");
  SM_EXPECT_INVALID((void)sm::fast_motion_centre(ok, cv::Rect(0, 0, 5, 5), 20.0, 0, scratch), "fast_motion_centre", "band");
  SM_EXPECT_INVALID((void)sm::fast_motion_centre(ok, cv::Rect(0, 0, 5, 5), NAN, 3, scratch), "fast_motion_centre", "threshold");
  SM_EXPECT_INVALID((void)sm::fast_motion_centre(ok, cv::Rect(0, 0, 5, 5), 20.0, 3, scratch, 0), "fast_motion_centre",
                    "min_pixels");
}
