// After the first frame, SnapshotSegmenter::segment() allocates nothing (both overloads, with
// disparity, an excluded mask, a prior, the recorded likelihood, the outline test and the
// grid of Params::em_subsample), by the heap-allocation counter of tests/support.
#include "allocation_counter.hpp"
#include "scene_support.hpp"

#include <sensorimotor/segmentation.hpp>

#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

namespace sm = sensorimotor;

TEST(Allocation, SegmentAllocatesNothingAfterTheFirstFrame) {
  const sm::test::SyntheticScene scene({160, 120}, 5);
  const cv::Mat background_disparity(scene.size, CV_32F, cv::Scalar(20));
  const sm::BackgroundModel model = sm::test::learn(scene, 5, {}, background_disparity);
  // Frames prepared outside the counted region, as a camera driver would hand them over.
  std::vector<cv::Mat> frames, disparities;
  for (int k = 0; k < 6; ++k) {
    cv::Mat f = scene.background.clone(), mask;
    sm::test::paint_object(f, mask, {60.0 + 4 * k, 55.0 + 2 * k}, 22, 13, 15.0 * k);
    sm::test::paint_hand(f, cv::Point(88 + 4 * k, 62 + 2 * k), 9);
    frames.push_back(scene.noisy(f, 2.0, 40 + k));
    cv::Mat d = background_disparity.clone();
    d.setTo(60, mask);
    disparities.push_back(d);
  }
  cv::Mat excluded(scene.size, CV_8UC1, cv::Scalar(0));
  excluded(cv::Rect(100, 90, 40, 30)).setTo(255);
  const sm::ObjectPrior prior{Eigen::Vector2d(70, 60), Eigen::Matrix2d::Identity() * 900.0};

  for (const bool record : {false, true}) {
    sm::SnapshotSegmenter::Params p;
    p.record_likelihood = record;
    p.refine_outline = record;  // the outline test's buffers too
    p.em_subsample = record ? 2 : 1;  // and the grid of the EM iterations
    sm::SnapshotSegmenter seg(model, sm::test::skin_model(), p);
    sm::Segmentation mine;
    (void)seg.segment(frames[0], disparities[0], excluded);                    // the first frame
    seg.segment(frames[0], disparities[0], excluded, std::nullopt, mine);     // sizes the caller's result
    const std::size_t before = sm::test::allocation_count();
    double checksum = 0.0;
    int iterations = 0;
    for (std::size_t k = 1; k < frames.size(); ++k) {
      const sm::Segmentation& s = seg.segment(frames[k], disparities[k], excluded);
      checksum += s.mean.x() + s.window.at<cv::Vec3b>(64, 64)[0];
      iterations += s.iterations;
      seg.segment(frames[k], cv::Mat(), excluded, prior, mine);
      checksum += mine.object_mass;
      (void)seg.segment(frames[k]);
    }
    EXPECT_EQ(sm::test::allocation_count() - before, 0U) << "record_likelihood " << record;
    EXPECT_TRUE(std::isfinite(checksum));
    EXPECT_GT(iterations, 5);
    if (record) {
      EXPECT_FALSE(mine.negative_log_likelihood.empty());
    }
  }
}
