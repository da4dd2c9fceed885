// ObjectWorld's proprioceptive arm mask with stereo: the pixels it gives back are the held
// object's and the hand's in front of the arm (ground-truth masks), never the arm's own; and
// fit_hand_model's object margin.
#include <sensorimotor/segmentation/smoothing.hpp>
#include <sensorimotor/testbed.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>

namespace tb = sensorimotor::testbed;

TEST(ObjectWorld, StereoArmMaskGivesBackWhatIsInFrontOfTheArm) {
  long object_under = 0, object_back = 0, hand_under = 0, hand_back = 0;
  for (int o = 0; o < tb::kHeldObjectCount; ++o) {
    tb::DeterministicClock clock;
    tb::ObjectWorld::Params p;
    p.object = static_cast<tb::HeldObject>(o);
    tb::ObjectWorld world(clock, p);
    // Placed, then turned two ways; the second puts every object over the forearm.
    const double views[2][3] = {{-0.35, 0.12, 2.5}, {0.35, -0.2, 5.0}};
    for (const auto& view : views) {
      const Eigen::VectorXd q = tb::placed_posture(world, 0.24, view[0], view[1], view[2]);
      tb::ObjectView v;
      world.render(q, 1.0, 7, true, v);
      cv::Mat capsules, stereo;
      world.arm_exclusion(q, 4.0, capsules);
      world.arm_exclusion(q, 4.0, v.disparity, 0.02, stereo);
      const cv::Mat valid = v.disparity > 0.0f;  // NaN compares false
      // Every visible arm pixel with a disparity stays excluded; nothing outside the capsules is added.
      EXPECT_EQ(cv::countNonZero(v.arm_mask & capsules & valid & ~stereo), 0) << tb::object_name(p.object) << " " << view[2];
      EXPECT_EQ(cv::countNonZero(stereo & ~capsules), 0);
      object_under += cv::countNonZero(v.object_mask & capsules & valid);
      object_back += cv::countNonZero(v.object_mask & capsules & valid & ~stereo);
      hand_under += cv::countNonZero(v.hand_mask & capsules & valid);
      hand_back += cv::countNonZero(v.hand_mask & capsules & valid & ~stereo);
    }
  }
  std::printf("under the capsule mask: object %ld px (%ld given back by stereo), hand %ld px (%ld given back)\n", object_under,
              object_back, hand_under, hand_back);
  // The views put the object and the hand over the arm's image.
  ASSERT_GT(object_under, 300);
  ASSERT_GT(hand_under, 300);
  // The held objects are well in front of the forearm: all but their pixels in the
  // disparity's noise at a touching edge come back. The palm reaches the wrist, whose pixels
  // within 2 cm of the sleeve's surface rightly stay excluded.
  EXPECT_GE(object_back, 0.98 * object_under);
  EXPECT_GE(hand_back, 0.6 * hand_under);
}

TEST(ObjectWorld, StereoArmMaskRejectsBadInput) {
  tb::DeterministicClock clock;
  tb::ObjectWorld world(clock, tb::ObjectWorld::Params{});
  const Eigen::VectorXd q = world.kinematics().home();
  cv::Mat mask;
  SM_EXPECT_INVALID(world.arm_exclusion(q, 4.0, cv::Mat(120, 160, CV_32FC1, cv::Scalar(10)), 0.02, mask), "ObjectWorld::arm_exclusion",
                    "disparity");
  SM_EXPECT_INVALID(world.arm_exclusion(q, 4.0, cv::Mat(240, 320, CV_8UC1, cv::Scalar(10)), 0.02, mask), "ObjectWorld::arm_exclusion",
                    "disparity");
  SM_EXPECT_INVALID(world.arm_exclusion(q, 4.0, cv::Mat(240, 320, CV_32FC1, cv::Scalar(10)), -0.01, mask), "ObjectWorld::arm_exclusion",
                    "in_front_m");
}

// fit_hand_model's object margin: the hand pixels next to the object, which the smoothing
// blends with the object's colours, are left out of the fit. On the ball of seed 5 (whose
// shaded rim the full model took for the hand) the margin's model gives the ball's pixels a
// lower hand likelihood and the hand's pixels away from the ball about the same one, on a
// view the fit did not see.
TEST(ObjectWorld, HandModelWithAnObjectMarginLeavesOutTheBlends) {
  tb::DeterministicClock clock;
  tb::ObjectWorld::Params p;
  p.seed = 5;
  p.object = tb::HeldObject::ball;
  tb::ObjectWorld world(clock, p);
  const sensorimotor::ColorGmm full = tb::fit_hand_model(world, 1.0);
  const sensorimotor::ColorGmm margin = tb::fit_hand_model(world, 1.0, 2);
  tb::ObjectView v;
  world.render(tb::placed_posture(world, 0.24, 0.2, -0.1, 2.5), 2.5, 77, true, v);
  cv::Mat smooth, near_object;
  sensorimotor::smooth_bgr(v.image, 1.0, smooth);
  cv::dilate(v.object_mask, near_object, cv::Mat::ones(7, 7, CV_8U));  // within 3 px of the ball
  double object_full = 0.0, object_margin = 0.0, hand_full = 0.0, hand_margin = 0.0;
  int objects = 0, hands = 0;
  for (int y = 0; y < smooth.rows; ++y) {
    for (int x = 0; x < smooth.cols; ++x) {
      const cv::Vec3f c = smooth.at<cv::Vec3f>(y, x);
      const Eigen::Vector3d bgr(c[0], c[1], c[2]);
      if (v.object_mask.at<std::uint8_t>(y, x) != 0) {
        object_full += full.log_likelihood(bgr);
        object_margin += margin.log_likelihood(bgr);
        ++objects;
      } else if (v.hand_mask.at<std::uint8_t>(y, x) != 0 && near_object.at<std::uint8_t>(y, x) == 0) {
        hand_full += full.log_likelihood(bgr);
        hand_margin += margin.log_likelihood(bgr);
        ++hands;
      }
    }
  }
  ASSERT_GT(objects, 1000);
  ASSERT_GT(hands, 500);
  std::printf("mean log-likelihood: ball %.2f (full) %.2f (margin); hand %.2f %.2f\n", object_full / objects,
              object_margin / objects, hand_full / hands, hand_margin / hands);
  EXPECT_LT(object_margin / objects, object_full / objects - 10.0);
  EXPECT_GT(hand_margin / hands, hand_full / hands - 0.5);
  SM_EXPECT_INVALID(static_cast<void>(tb::fit_hand_model(world, 1.0, -1)), "fit_hand_model", "object_margin_px");
  SM_EXPECT_INVALID(static_cast<void>(tb::fit_hand_model(world, 1.0, 65)), "fit_hand_model", "object_margin_px");
}
