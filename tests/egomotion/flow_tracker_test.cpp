// FlowTracker: on a textured image shifted by a known sub-pixel amount the flows are that
// shift; points in a patch that changes between the frames fail the forward–backward check;
// every start and end lies in the ring; a kept result survives the next call; bad input.
#include <sensorimotor/egomotion/flow_tracker.hpp>
#include <sensorimotor/testbed/texture.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace ego = sensorimotor::egomotion;
namespace tb = sensorimotor::testbed;

namespace {

cv::Mat gray_texture(cv::Size size, std::uint64_t seed) {
  cv::Mat bgr = tb::textured_background(size, seed, 10.0), gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::GaussianBlur(gray, gray, cv::Size(0, 0), 1.0);
  cv::normalize(gray, gray, 0, 255, cv::NORM_MINMAX);
  return gray;
}

cv::Mat shifted(const cv::Mat& image, double dx, double dy) {
  cv::Mat out;
  const cv::Matx23d M(1, 0, dx, 0, 1, dy);
  cv::warpAffine(image, out, M, image.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

}  // namespace

TEST(FlowTracker, RecoversAKnownShiftInsideTheRing) {
  const ego::UnifiedCamera camera;
  const cv::Mat prev = gray_texture({320, 320}, 4);
  const double dx = 2.3, dy = -1.6;
  const cv::Mat next = shifted(prev, dx, dy);
  ego::FlowTracker tracker(camera);
  const ego::ImageFlow& flow = tracker.track(prev, next);
  ASSERT_GT(flow.size(), 700U);
  double sum = 0.0;
  for (std::size_t i = 0; i < flow.size(); ++i) {
    EXPECT_TRUE(camera.in_ring(flow.points[i].x, flow.points[i].y));
    EXPECT_TRUE(camera.in_ring(flow.points[i].x + flow.flows[i].x, flow.points[i].y + flow.flows[i].y));
    sum += std::hypot(flow.flows[i].x - dx, flow.flows[i].y - dy);
  }
  EXPECT_LE(sum / static_cast<double>(flow.size()), 0.1);
}

TEST(FlowTracker, ForwardBackwardCheckRejectsAChangedPatch) {
  const ego::UnifiedCamera camera;
  const cv::Mat prev = gray_texture({320, 320}, 5);
  cv::Mat next = shifted(prev, 1.0, 0.5);
  const cv::Rect patch(200, 120, 60, 60);
  gray_texture({60, 60}, 99).copyTo(next(patch));  // an unrelated texture: no true flow there
  ego::FlowTracker tracker(camera);
  const ego::ImageFlow flow = tracker.track(prev, next);
  int inside = 0, wrong = 0;
  for (std::size_t i = 0; i < flow.size(); ++i) {
    const cv::Point2f& p = flow.points[i];
    if (p.x >= 212 && p.x < 248 && p.y >= 132 && p.y < 168) ++inside;  // well inside the patch
    if (std::hypot(flow.flows[i].x - 1.0, flow.flows[i].y - 0.5) > 1.0) ++wrong;
  }
  EXPECT_LE(inside, 2);
  EXPECT_LE(wrong, 3);
  // Without the check (a huge threshold) the patch's points come through.
  ego::FlowTracker::Params loose;
  loose.fb_threshold = 1e6;
  const ego::ImageFlow all = ego::track_flow(prev, next, camera, loose);
  int inside_loose = 0;
  for (const auto& p : all.points) inside_loose += p.x >= 212 && p.x < 248 && p.y >= 132 && p.y < 168;
  EXPECT_GT(inside_loose, 10);
}

TEST(FlowTracker, GoodFeaturesStayInTheRing) {
  const ego::UnifiedCamera camera;
  const cv::Mat prev = gray_texture({320, 320}, 6);
  const cv::Mat next = shifted(prev, -1.2, 0.7);
  ego::FlowTracker::Params p;
  p.good_features = true;
  p.max_features = 400;
  ego::FlowTracker tracker(camera, p);
  const ego::ImageFlow& flow = tracker.track(prev, next);
  ASSERT_GT(flow.size(), 200U);
  EXPECT_LE(flow.size(), 400U);
  double sum = 0.0;
  for (std::size_t i = 0; i < flow.size(); ++i) {
    EXPECT_TRUE(camera.in_ring(flow.points[i].x, flow.points[i].y));
    sum += std::hypot(flow.flows[i].x + 1.2, flow.flows[i].y - 0.7);
  }
  EXPECT_LE(sum / static_cast<double>(flow.size()), 0.1);
}

TEST(FlowTracker, AKeptCopySurvivesTheNextCall) {
  const ego::UnifiedCamera camera;
  const cv::Mat prev = gray_texture({320, 320}, 7);
  ego::FlowTracker tracker(camera);
  const ego::ImageFlow kept = tracker.track(prev, shifted(prev, 1.5, 0.0));
  const ego::ImageFlow& next = tracker.track(prev, shifted(prev, 0.0, -1.5));
  ASSERT_GT(kept.size(), 100U);
  ASSERT_GT(next.size(), 100U);
  EXPECT_NEAR(kept.flows[kept.size() / 2].x, 1.5, 0.1);
  EXPECT_NEAR(next.flows[next.size() / 2].y, -1.5, 0.1);
  ego::ImageFlow mine;
  tracker.track(prev, shifted(prev, -1.0, 1.0), mine);
  EXPECT_NEAR(next.flows[next.size() / 2].y, -1.5, 0.1);
  EXPECT_NEAR(mine.flows[mine.size() / 2].x, -1.0, 0.1);
}

TEST(FlowTracker, BadInputThrows) {
  const ego::UnifiedCamera camera;
  ego::FlowTracker tracker(camera);
  const cv::Mat gray(320, 320, CV_8UC1, cv::Scalar(7));
  SM_EXPECT_INVALID((void)tracker.track(cv::Mat(), gray), "FlowTracker::track", "prev", "non-empty");
  SM_EXPECT_INVALID((void)tracker.track(gray, cv::Mat(320, 320, CV_8UC3)), "FlowTracker::track", "next", "CV_8UC1");
  SM_EXPECT_INVALID((void)tracker.track(gray, cv::Mat(300, 320, CV_8UC1)), "FlowTracker::track", "next", "size");
  SM_EXPECT_INVALID((void)tracker.track(cv::Mat(10, 10, CV_8UC1), cv::Mat(10, 10, CV_8UC1)), "FlowTracker::track", "prev");
  ego::FlowTracker::Params p;
  p.window = 20;
  SM_EXPECT_INVALID((ego::FlowTracker{camera, p}), "FlowTracker::Params::validate", "window", "odd");
  p = {};
  p.grid_step = 0;
  SM_EXPECT_INVALID((ego::FlowTracker{camera, p}), "FlowTracker::Params::validate", "grid_step");
  p = {};
  p.fb_threshold = -1;
  SM_EXPECT_INVALID((ego::FlowTracker{camera, p}), "FlowTracker::Params::validate", "fb_threshold");
  p = {};
  p.levels = 9;
  SM_EXPECT_INVALID((ego::FlowTracker{camera, p}), "FlowTracker::Params::validate", "levels");
  // A constant image has nothing to track: an empty flow, not an error.
  EXPECT_EQ(tracker.track(gray, gray).size(), 0U);
}
