#include <sensorimotor/testbed.hpp>

#include <sensorimotor_test.hpp>

#include <gtest/gtest.h>

#include <limits>

namespace tb = sensorimotor::testbed;
namespace robot = sensorimotor::robot;

namespace {

robot::Frame solid(double stamp, int value, cv::Size size = {8, 6}) {
  return {cv::Mat(size, CV_8UC3, cv::Scalar::all(value)), stamp};
}

using sensorimotor::test::vec;

}  // namespace

TEST(DeterministicClock, MovesOnlyForwardAndOnlyWhenTold) {
  tb::DeterministicClock clock(1.0);
  robot::Clock& c = clock;
  EXPECT_EQ(c.now(), 1.0);
  c.sleep_until(2.5);
  EXPECT_EQ(c.now(), 2.5);
  c.sleep_until(2.0);  // in the past: no change
  EXPECT_EQ(c.now(), 2.5);
  clock.advance(0.5);
  EXPECT_EQ(c.now(), 3.0);
  SM_EXPECT_INVALID(clock.advance(-0.1), "DeterministicClock::advance", "dt");
  SM_EXPECT_INVALID(c.sleep_until(std::numeric_limits<double>::quiet_NaN()), "sleep_until", "t");
  SM_EXPECT_INVALID((void)tb::DeterministicClock(std::numeric_limits<double>::infinity()), "DeterministicClock", "start");
}

TEST(RecordedCamera, ReplaysFramesInOrderThenEnds) {
  tb::RecordedCamera camera({solid(0.0, 10), solid(0.033, 20), solid(0.066, 30)});
  robot::Camera& cam = camera;
  EXPECT_EQ(cam.size(), cv::Size(8, 6));
  for (int i = 0; i < 3; ++i) {
    const auto frame = cam.grab();
    ASSERT_TRUE(frame.has_value());
    EXPECT_DOUBLE_EQ(frame->stamp, 0.033 * i);
    EXPECT_EQ(frame->image.at<cv::Vec3b>(0, 0)[0], 10 * (i + 1));
  }
  EXPECT_EQ(camera.remaining(), 0U);
  EXPECT_FALSE(cam.grab().has_value());
}

TEST(RecordedCamera, RejectsBadRecordings) {
  SM_EXPECT_INVALID((void)tb::RecordedCamera({}), "RecordedCamera", "frames");
  SM_EXPECT_INVALID((void)tb::RecordedCamera({solid(0.0, 1), solid(0.0, 2)}), "RecordedCamera", "frames[1].stamp");
  SM_EXPECT_INVALID((void)tb::RecordedCamera({solid(0.0, 1), solid(1.0, 2, {4, 4})}), "frames[1].image", "8x6");
  SM_EXPECT_INVALID((void)tb::RecordedCamera({robot::Frame{cv::Mat(6, 8, CV_8UC1), 0.0}}), "frames[0].image", "CV_8UC3");
  SM_EXPECT_INVALID((void)tb::RecordedCamera({solid(std::numeric_limits<double>::quiet_NaN(), 1)}), "frames[0].stamp");
}

TEST(RecordedJointGroup, InterpolatesPositionsAndDifferentiatesVelocities) {
  tb::DeterministicClock clock(0.0);
  // q(t) = (2 t, -t) on [0, 1], then constant-velocity (1, 0) on [1, 3].
  tb::RecordedJointGroup joints(clock, {{0.0, vec({0.0, 0.0})}, {1.0, vec({2.0, -1.0})}, {3.0, vec({4.0, -1.0})}},
                                vec({-5.0, -5.0}), vec({5.0, 5.0}));
  robot::JointGroup& g = joints;
  ASSERT_EQ(g.size(), 2);
  clock.sleep_until(0.25);
  EXPECT_NEAR(g.positions()[0], 0.5, 1e-15);
  EXPECT_NEAR(g.positions()[1], -0.25, 1e-15);
  EXPECT_NEAR(g.velocities()[0], 2.0, 1e-15);
  EXPECT_NEAR(g.velocities()[1], -1.0, 1e-15);
  clock.sleep_until(2.0);
  EXPECT_NEAR(g.positions()[0], 3.0, 1e-15);
  EXPECT_NEAR(g.velocities()[0], 1.0, 1e-15);
  EXPECT_NEAR(g.velocities()[1], 0.0, 1e-15);
  clock.sleep_until(10.0);  // after the recording: held, at rest
  EXPECT_NEAR(g.positions()[0], 4.0, 1e-15);
  EXPECT_EQ(g.velocities().norm(), 0.0);
  EXPECT_EQ(g.lower_limits(), vec({-5.0, -5.0}));
  EXPECT_EQ(g.upper_limits(), vec({5.0, 5.0}));
}

TEST(RecordedJointGroup, LogsCommandsWithTheirTime) {
  tb::DeterministicClock clock(0.0);
  tb::RecordedJointGroup joints(clock, {{0.0, vec({0.0})}}, vec({-1.0}), vec({1.0}));
  clock.sleep_until(0.1);
  joints.command_positions(vec({0.5}));
  clock.sleep_until(0.2);
  joints.command_velocities(vec({-0.25}));
  ASSERT_EQ(joints.commands().size(), 2U);
  EXPECT_EQ(joints.commands()[0].kind, tb::JointCommand::Kind::position);
  EXPECT_DOUBLE_EQ(joints.commands()[0].t, 0.1);
  EXPECT_EQ(joints.commands()[0].values[0], 0.5);
  EXPECT_EQ(joints.commands()[1].kind, tb::JointCommand::Kind::velocity);
  EXPECT_DOUBLE_EQ(joints.commands()[1].t, 0.2);
  EXPECT_EQ(joints.commands()[1].values[0], -0.25);
  // The recording, not the command, drives the encoders.
  EXPECT_EQ(joints.positions()[0], 0.0);
}

TEST(RecordedJointGroup, RejectsBadInput) {
  tb::DeterministicClock clock;
  const auto lo = vec({-1.0, -1.0});
  const auto hi = vec({1.0, 1.0});
  SM_EXPECT_INVALID((void)tb::RecordedJointGroup(clock, {}, lo, hi), "RecordedJointGroup", "samples");
  SM_EXPECT_INVALID((void)tb::RecordedJointGroup(clock, {{0.0, vec({0.0})}}, lo, hi), "samples[0].q", "2 elements");
  SM_EXPECT_INVALID((void)tb::RecordedJointGroup(clock, {{0.0, vec({0.0, 0.0})}, {0.0, vec({0.0, 0.0})}}, lo, hi),
                    "samples[1].t");
  SM_EXPECT_INVALID((void)tb::RecordedJointGroup(clock, {{0.0, vec({0.0, 0.0})}}, vec({1.0, -1.0}), hi), "lower[0]");
  SM_EXPECT_INVALID((void)tb::RecordedJointGroup(clock, {{0.0, vec({0.0, 0.0})}}, lo, vec({1.0})), "upper", "2 elements");
  SM_EXPECT_INVALID(
      tb::RecordedJointGroup(clock, {{0.0, vec({0.0, std::numeric_limits<double>::quiet_NaN()})}}, lo, hi),
      "samples[0].q", "finite");
  tb::RecordedJointGroup joints(clock, {{0.0, vec({0.0, 0.0})}}, lo, hi);
  SM_EXPECT_INVALID(joints.command_positions(vec({0.0})), "command_positions", "q");
  SM_EXPECT_INVALID(joints.command_velocities(vec({0.0, std::numeric_limits<double>::infinity()})),
                    "command_velocities", "dq");
}

TEST(TexturedBackground, DeterministicTexturedAndDistinctPerSeed) {
  const cv::Mat a = tb::textured_background({320, 240}, 5);
  const cv::Mat b = tb::textured_background({320, 240}, 5);
  const cv::Mat c = tb::textured_background({320, 240}, 6);
  ASSERT_EQ(a.type(), CV_8UC3);
  ASSERT_EQ(a.size(), cv::Size(320, 240));
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1) / static_cast<double>(a.total()), 5.0);
  // Textured: neighbouring pixels differ, and the image is not flat at large scale.
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  EXPECT_GT(stddev[0], 8.0);
  cv::Mat dx;
  cv::absdiff(a.colRange(1, a.cols), a.colRange(0, a.cols - 1), dx);
  EXPECT_GT(cv::mean(dx)[0], 1.0);
  SM_EXPECT_INVALID(tb::textured_background({0, 10}, 1), "textured_background", "size");
  SM_EXPECT_INVALID(tb::textured_background({10, 10}, 1, -1.0), "textured_background", "grain");
}
