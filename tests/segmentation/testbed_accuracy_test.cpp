// On the testbed (ObjectWorld: Arm7 holding each of the six objects before a textured
// background, per-frame noise, lighting drift, disparity with holes): the object's IoU against
// the ground-truth mask is at least 0.9 with and without disparity, in two views per object;
// no arm pixel and no hand pixel off the hand's outline is labelled object.
#include "scene_support.hpp"

#include <sensorimotor/segmentation.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cstdio>

namespace sm = sensorimotor;
namespace tb = sensorimotor::testbed;

namespace {

class TestbedAccuracy : public ::testing::TestWithParam<int> {};

}  // namespace

TEST_P(TestbedAccuracy, ObjectIsSegmentedAndHandAndArmAreNot) {
  const auto object = static_cast<tb::HeldObject>(GetParam());
  sm::test::TestbedScene scene(object, 1);
  struct View {
    double s_u, s_v, seconds;
  };
  for (const View view : {View{0.0, 0.0, 0.0}, View{-0.35, 0.12, 2.5}}) {
    const Eigen::VectorXd q = sm::testbed::placed_posture(scene.world, 0.22, view.s_u, view.s_v, view.seconds);
    tb::ObjectView v;
    scene.world.render(q, 3.0 + view.seconds, 500 + static_cast<std::uint64_t>(view.seconds * 10), true, v);
    cv::Mat excluded;
    scene.world.arm_exclusion(q, 4.0, excluded);
    ASSERT_GT(cv::countNonZero(v.object_mask), 2000);
    ASSERT_GT(cv::countNonZero(v.hand_mask), 1000);
    for (const bool disparity : {false, true}) {
      sm::SnapshotSegmenter seg(disparity ? scene.with_disparity : scene.colour, scene.hand);
      const sm::Segmentation& s = seg.segment(v.image, disparity ? v.disparity : cv::Mat(), excluded);
      const cv::Mat label = s.probability > 0.5f;
      const double iou = sm::test::iou(label, v.object_mask);
      const int hand_as_object = cv::countNonZero(label & v.hand_mask);
      const int arm_as_object = cv::countNonZero(label & v.arm_mask);
      std::printf("%-6s view %.1f s disparity %d: iou %.3f, hand as object %d of %d px, arm as object %d of %d px, %d iterations\n",
                  tb::object_name(object), view.seconds, disparity ? 1 : 0, iou, hand_as_object, cv::countNonZero(v.hand_mask),
                  arm_as_object, cv::countNonZero(v.arm_mask), s.iterations);
      EXPECT_TRUE(s.found);
      EXPECT_GE(iou, 0.9) << tb::object_name(object) << " disparity " << disparity;
      // Only pixels on the hand's outline may be taken (after the optics blur and the 1 px
      // smoothing they blend skin with what is behind or in front of them): none 2 px or more
      // inside the hand, and at most 2.5 % of the hand.
      cv::Mat hand_inside, arm_inside;
      cv::erode(v.hand_mask, hand_inside, cv::Mat(), cv::Point(-1, -1), 2);
      EXPECT_EQ(cv::countNonZero(label & hand_inside), 0);
      EXPECT_LE(hand_as_object, 0.025 * cv::countNonZero(v.hand_mask));
      cv::erode(v.arm_mask, arm_inside, cv::Mat());
      EXPECT_EQ(cv::countNonZero(label & arm_inside), 0);
      EXPECT_LE(arm_as_object, 0.01 * std::max(1, cv::countNonZero(v.arm_mask)));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryObject, TestbedAccuracy, ::testing::Range(0, tb::kHeldObjectCount),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return std::string(tb::object_name(static_cast<tb::HeldObject>(p.param)));
                         });
