#include <sensorimotor/testbed.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

namespace tb = sensorimotor::testbed;

namespace {

constexpr double kPi = 3.141592653589793;

}  // namespace

TEST(MovingShapes, MasksHaveTheGeometricAreasAndCentres) {
  tb::Shape box;
  box.kind = tb::Shape::Kind::box;
  box.p0 = {60.0, 50.0};
  box.width = 20.0;
  box.height = 10.0;
  tb::Shape arm;
  arm.kind = tb::Shape::Kind::arm;
  arm.p0 = {150.0, 150.0};
  arm.length = 80.0;
  arm.width = 12.0;
  arm.hand_radius = 0.0;
  arm.angle0 = -0.5;
  const tb::MovingShapes scene({240, 200}, 1, {tb::Shape::disk({100.5, 80.25}, 20.0, cv::Scalar(0, 0, 255)), box, arm});
  // Pixel counts against the areas (a disk of radius 20: π r² within its perimeter).
  EXPECT_NEAR(cv::countNonZero(scene.mask(0, 0.0)), kPi * 400.0, 2 * kPi * 20.0 * 0.5);
  EXPECT_EQ(cv::countNonZero(scene.mask(1, 0.0)), 200);  // [50, 70) × [45, 55)
  EXPECT_EQ(scene.mask(1, 0.0).at<uchar>(45, 50), 255);
  EXPECT_EQ(scene.mask(1, 0.0).at<uchar>(55, 50), 0);
  EXPECT_NEAR(cv::countNonZero(scene.mask(2, 0.0)), 80.0 * 12.0, 2 * (80 + 12) * 0.6);
  // Centroids of the masks.
  const cv::Moments m = cv::moments(scene.mask(0, 0.0), true);
  EXPECT_NEAR(m.m10 / m.m00, 100.5, 0.1);
  EXPECT_NEAR(m.m01 / m.m00, 80.25, 0.1);
  const cv::Moments a = cv::moments(scene.mask(2, 0.0), true);
  const cv::Point2d mid = scene.position(2, 0.0) + 40.0 * cv::Point2d(std::cos(-0.5), std::sin(-0.5));
  EXPECT_NEAR(a.m10 / a.m00, mid.x, 0.3);
  EXPECT_NEAR(a.m01 / a.m00, mid.y, 0.3);
}

TEST(MovingShapes, RenderIsBackgroundOutsideAndShapeColourInside) {
  const tb::MovingShapes scene({160, 120}, 3, {tb::Shape::disk({50, 60}, 15, cv::Scalar(10, 20, 230)),
                                               tb::Shape::disk({62, 60}, 10, cv::Scalar(200, 40, 40))});
  const cv::Mat frame = scene.render(0.0);
  const cv::Mat first = scene.visible_mask(0, 0.0), second = scene.visible_mask(1, 0.0);
  int wrong = 0;
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols; ++x) {
      const cv::Vec3b p = frame.at<cv::Vec3b>(y, x);
      cv::Vec3b expected = scene.background().at<cv::Vec3b>(y, x);
      if (first.at<uchar>(y, x) != 0) expected = cv::Vec3b(10, 20, 230);
      if (second.at<uchar>(y, x) != 0) expected = cv::Vec3b(200, 40, 40);
      wrong += p != expected;
    }
  }
  EXPECT_EQ(wrong, 0);
  // The later shape occludes the earlier one.
  EXPECT_LT(cv::countNonZero(first), cv::countNonZero(scene.mask(0, 0.0)));
  EXPECT_EQ(cv::countNonZero(first & second), 0);
}

TEST(MovingShapes, VelocitiesAreTheDerivativesOfThePositions) {
  const tb::MovingShapes scene = tb::MovingShapes::arm_and_ball();
  ASSERT_EQ(scene.shapes().size(), 2U);
  EXPECT_EQ(scene.shapes()[0].kind, tb::Shape::Kind::arm);
  const double h = 1e-5;
  for (const double t : {0.0, 0.37, 1.2}) {
    for (std::size_t i = 0; i < 2; ++i) {
      const cv::Point2d fd = (scene.centre(i, t + h) - scene.centre(i, t - h)) / (2 * h);
      EXPECT_NEAR(scene.centre_velocity(i, t).x, fd.x, 1e-4) << i << " t " << t;
      EXPECT_NEAR(scene.centre_velocity(i, t).y, fd.y, 1e-4) << i << " t " << t;
      const cv::Point2d pd = (scene.position(i, t + h) - scene.position(i, t - h)) / (2 * h);
      EXPECT_NEAR(scene.velocity(i, t).x, pd.x, 1e-4);
      EXPECT_NEAR(scene.velocity(i, t).y, pd.y, 1e-4);
    }
    const double ad = (scene.angle(0, t + h) - scene.angle(0, t - h)) / (2 * h);
    EXPECT_NEAR(scene.angular_velocity(0, t), ad, 1e-6);
  }
  // The hand is at the link tip, and the ball centre is its position.
  const cv::Point2d tip = scene.position(0, 0.3) + scene.shapes()[0].length *
                                                       cv::Point2d(std::cos(scene.angle(0, 0.3)), std::sin(scene.angle(0, 0.3)));
  EXPECT_NEAR(cv::norm(scene.centre(0, 0.3) - tip), 0.0, 1e-9);
  EXPECT_EQ(scene.centre(1, 0.3), scene.position(1, 0.3));
  // Both move, both stay in the view.
  for (double t = 0.0; t < 4.0; t += 0.25) {
    for (std::size_t i = 0; i < 2; ++i) {
      const cv::Point2d c = scene.centre(i, t);
      EXPECT_TRUE(c.x > 0 && c.y > 0 && c.x < 320 && c.y < 240) << i << " t " << t;
    }
  }
  EXPECT_GT(cv::norm(scene.centre(0, 0.5) - scene.centre(0, 0.0)), 10.0);
}

TEST(MovingShapes, DeterministicRecordingAndScaling) {
  const tb::MovingShapes a = tb::MovingShapes::arm_and_ball({320, 240}, 4);
  const tb::MovingShapes b = tb::MovingShapes::arm_and_ball({320, 240}, 4);
  EXPECT_EQ(cv::norm(a.render(0.7), b.render(0.7), cv::NORM_INF), 0.0);
  const auto frames = a.record(0.1, 30.0, 3);
  ASSERT_EQ(frames.size(), 3U);
  EXPECT_DOUBLE_EQ(frames[2].stamp, 0.1 + 2 / 30.0);
  EXPECT_EQ(cv::norm(frames[1].image, a.render(0.1 + 1 / 30.0), cv::NORM_INF), 0.0);
  tb::RecordedCamera camera(frames);
  EXPECT_EQ(camera.size(), cv::Size(320, 240));
  const tb::MovingShapes big = tb::MovingShapes::arm_and_ball({640, 480}, 4);
  EXPECT_NEAR(cv::countNonZero(big.mask(1, 0.0)), 4.0 * cv::countNonZero(a.mask(1, 0.0)), 0.05 * 4 * cv::countNonZero(a.mask(1, 0.0)));
  EXPECT_NEAR(big.centre(0, 0.5).x, 2 * a.centre(0, 0.5).x, 1e-9);
}

TEST(MovingShapes, RejectsBadInput) {
  SM_EXPECT_INVALID((void)tb::MovingShapes({0, 10}, 1, {}), "MovingShapes", "size");
  SM_EXPECT_INVALID((void)tb::MovingShapes({10, 10}, 1, {}, -1.0), "MovingShapes", "grain");
  SM_EXPECT_INVALID((void)tb::MovingShapes({10, 10}, 1, {tb::Shape::disk({1, 1}, 0.0, cv::Scalar())}), "MovingShapes",
                    "shapes[0].radius");
  tb::Shape bad = tb::Shape::disk({1, 1}, 2, cv::Scalar());
  bad.v.x = std::numeric_limits<double>::quiet_NaN();
  SM_EXPECT_INVALID((void)tb::MovingShapes({10, 10}, 1, {bad}), "MovingShapes", "shapes[0].v.x", "finite");
  const tb::MovingShapes scene({10, 10}, 1, {tb::Shape::disk({5, 5}, 2, cv::Scalar())});
  SM_EXPECT_INVALID((void)scene.mask(1, 0.0), "MovingShapes::mask", "i", "< 1");
  SM_EXPECT_INVALID((void)scene.render(std::numeric_limits<double>::infinity()), "MovingShapes::render", "t");
  SM_EXPECT_INVALID((void)scene.record(0.0, 0.0, 2), "MovingShapes::record", "fps");
  SM_EXPECT_INVALID((void)scene.record(0.0, 30.0, 0), "MovingShapes::record", "count");
  SM_EXPECT_INVALID((void)tb::MovingShapes::arm_and_ball({0, 0}), "arm_and_ball", "size");
}
