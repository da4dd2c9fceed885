// Regression tests of what tests/fuzz found in the saliency module (docs/fuzzing.md).

#include <sensorimotor/saliency.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <climits>
#include <cmath>

namespace sm = sensorimotor;

namespace {

cv::Mat frame_with_box(int x) {
  cv::Mat frame(48, 64, CV_8UC3, cv::Scalar(30, 30, 30));
  cv::rectangle(frame, cv::Rect(x, 12, 16, 16), cv::Scalar(220, 220, 220), cv::FILLED);
  return frame;
}

}  // namespace

// fuzz_motion_saliency: stamps 1e-300 s apart were accepted and V_s = |dX_s| / dt was Inf
// (and a held region's velocity NaN).
TEST(FuzzRegression, SaliencyStampsCloserThanANanosecondAreRejected) {
  sm::MotionSaliency saliency;
  (void)saliency.update(frame_with_box(8), 0.0);
  SM_EXPECT_INVALID((void)saliency.update(frame_with_box(20), 1e-300), "MotionSaliency::update", "stamp", "1e-9 s");
  const sm::SaliencyResult& r = saliency.update(frame_with_box(20), 1e-9);
  EXPECT_TRUE(r.fresh);
  EXPECT_TRUE(std::isfinite(r.velocity));
  for (const sm::MotionRegion& m : r.regions) EXPECT_TRUE(std::isfinite(m.speed));
}

// fuzz_motion_saliency: region_cell_mean = 1e30 converted 1e30 · 64 to uint32 (undefined;
// on x86-64 it became 0, so every cell "moved").
TEST(FuzzRegression, SaliencyHugeCellMeanMovesNoCell) {
  sm::MotionSaliency::Params p;
  p.region_cell_mean = 1e30;
  sm::MotionSaliency saliency(p);
  (void)saliency.update(frame_with_box(8), 0.0);
  const sm::SaliencyResult& r = saliency.update(frame_with_box(20), 0.1);
  EXPECT_TRUE(r.fresh);
  EXPECT_TRUE(r.regions.empty());
}

// fuzz_motion_saliency: max_regions = INT_MAX reserved INT_MAX² pairs (std::length_error) and
// region_link = INT_MAX overflowed the grid padding 2 · link + 1.
TEST(FuzzRegression, SaliencyParamsBoundRegionsAndLink) {
  sm::MotionSaliency::Params p;
  p.max_regions = INT_MAX;
  SM_EXPECT_INVALID(sm::MotionSaliency{p}, "MotionSaliency::Params", "max_regions", "256");
  p = {};
  p.region_link = INT_MAX;
  SM_EXPECT_INVALID(sm::MotionSaliency{p}, "MotionSaliency::Params", "region_link", "100");
  p = {};
  p.max_regions = 256;
  p.region_link = 100;
  EXPECT_NO_THROW(sm::MotionSaliency{p});
}
